// Time as the framework sees it: nanoseconds on a monotonic time line, either the real
// steady clock or the virtual time of a simulated run.
#pragma once
#include <chrono>
#include <cstdint>
#include <string>

namespace mca {

using Duration = std::chrono::nanoseconds;
using TimePoint = std::chrono::nanoseconds;  // since the clock's epoch (CLOCK_MONOTONIC or t=0 in simulation)

// Current CLOCK_MONOTONIC time.
TimePoint monotonic_now();
// CLOCK_REALTIME minus CLOCK_MONOTONIC now, in ns: what turns a monotonic time stamp into
// wall-clock time (the log times of recordings and of the live view).
int64_t realtime_minus_monotonic_ns();

// The clock that times module hooks: as cheap as the machine allows, since a timed cycle reads
// it once per hook. The time-stamp counter where the CPU has an invariant one (x86 with
// constant and non-stop TSC, CPUID 0x80000007 EDX bit 8; about 3x cheaper than the vDSO's
// CLOCK_MONOTONIC under a hypervisor's kvm-clock), else CLOCK_MONOTONIC in ns. Ticks are
// turned into ns off the loop, against CLOCK_MONOTONIC over the life of the process.
namespace detail {
extern const bool g_hook_clock_tsc;
}
inline uint64_t hook_ticks() {
#if defined(__x86_64__) || defined(__i386__)
  if (detail::g_hook_clock_tsc) return __builtin_ia32_rdtsc();
#endif
  return uint64_t(monotonic_now().count());
}
// Nanoseconds in `ticks` of hook_ticks(); any thread, not the loop's (it may wait up to 20 ms
// once, to calibrate). "tsc" or "CLOCK_MONOTONIC": which clock hook_ticks() reads.
int64_t hook_ticks_to_ns(int64_t ticks);
const char* hook_clock_name();

// Parses "5ms", "33 ms", "1.5s", "200us", "100ns", "2min". A bare number is rejected:
// periods without units are a classic source of factor-1000 bugs. Throws std::invalid_argument.
Duration parse_duration(const std::string& text);

// "5 ms", "1.25 s", "830 us": a short human form.
std::string format_duration(Duration d);

inline double to_seconds(Duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace mca
