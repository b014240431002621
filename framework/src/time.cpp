#include "mca/time.h"

#include <time.h>

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <thread>
#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#endif

namespace mca {

namespace {
bool invariant_tsc() {
#if defined(__x86_64__) || defined(__i386__)
  if (std::getenv("MCA_HOOK_CLOCK") && std::string(std::getenv("MCA_HOOK_CLOCK")) == "monotonic") return false;
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (__get_cpuid_max(0x80000000u, nullptr) < 0x80000007u) return false;
  __cpuid(0x80000007u, a, b, c, d);
  return (d & (1u << 8)) != 0;
#else
  return false;
#endif
}

// The calibration: a pair (ticks, CLOCK_MONOTONIC) taken when the library loads, and the rate
// measured against it when ticks are first converted; refined until the span is 1 s.
struct TickCalibration {
  std::mutex mutex;
  uint64_t tick0 = 0;
  int64_t ns0 = 0;
  double ns_per_tick = 0;  // 0: not measured yet
  bool final = false;
};
TickCalibration& calibration() {
  static TickCalibration c;
  return c;
}
}  // namespace

namespace detail {
const bool g_hook_clock_tsc = invariant_tsc();
}

namespace {
// Takes the first pair at load time (after g_hook_clock_tsc, defined above in this file).
const bool g_calibration_started = [] {
  TickCalibration& c = calibration();
  c.ns0 = monotonic_now().count();
  c.tick0 = hook_ticks();
  return true;
}();
}  // namespace

const char* hook_clock_name() { return detail::g_hook_clock_tsc ? "tsc" : "CLOCK_MONOTONIC"; }

int64_t hook_ticks_to_ns(int64_t ticks) {
  if (!detail::g_hook_clock_tsc) return ticks;
  TickCalibration& c = calibration();
  std::lock_guard<std::mutex> lock(c.mutex);
  if (!c.final) {
    (void)g_calibration_started;
    int64_t ns = monotonic_now().count();
    if (ns - c.ns0 < 20000000) {  // too short a span for a good rate: wait for 20 ms
      std::this_thread::sleep_for(std::chrono::nanoseconds(20000000 - (ns - c.ns0)));
      ns = monotonic_now().count();
    }
    const uint64_t t = hook_ticks();
    if (t > c.tick0) c.ns_per_tick = double(ns - c.ns0) / double(t - c.tick0);
    c.final = ns - c.ns0 >= 1000000000;
  }
  return int64_t(double(ticks) * c.ns_per_tick + 0.5);
}

TimePoint monotonic_now() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return TimePoint(int64_t(ts.tv_sec) * 1000000000LL + ts.tv_nsec);
}
int64_t realtime_minus_monotonic_ns() {
  timespec rt, mono;
  clock_gettime(CLOCK_REALTIME, &rt);
  clock_gettime(CLOCK_MONOTONIC, &mono);
  return (int64_t(rt.tv_sec) - int64_t(mono.tv_sec)) * 1000000000LL + (rt.tv_nsec - mono.tv_nsec);
}

Duration parse_duration(const std::string& text) {
  size_t i = 0;
  while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  size_t num_start = i;
  while (i < text.size() && (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '.' ||
                             text[i] == 'e' || text[i] == 'E' || text[i] == '+' || text[i] == '-')) {
    // stop at an 'e' that is not an exponent (none of our units start with e)
    ++i;
  }
  std::string num = text.substr(num_start, i - num_start);
  while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  std::string unit = text.substr(i);
  while (!unit.empty() && std::isspace(static_cast<unsigned char>(unit.back()))) unit.pop_back();
  if (num.empty()) throw std::invalid_argument("expected a duration such as '5ms', got '" + text + "'");
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(num.c_str(), &end);
  if (end != num.c_str() + num.size())
    throw std::invalid_argument("expected a duration such as '5ms', got '" + text + "'");
  if (errno == ERANGE && std::fabs(value) > 1.0)
    throw std::invalid_argument("duration '" + text + "' is too large");
  double scale;
  if (unit == "s") scale = 1e9;
  else if (unit == "ms") scale = 1e6;
  else if (unit == "us") scale = 1e3;
  else if (unit == "ns") scale = 1.0;
  else if (unit == "min") scale = 60e9;
  else if (unit.empty())
    throw std::invalid_argument("duration '" + text + "' has no unit; write e.g. '" + num + "ms' or '" + num + "s'");
  else
    throw std::invalid_argument("unknown duration unit '" + unit + "' in '" + text + "'; known: s, ms, us, ns, min");
  if (!(value >= 0) || !std::isfinite(value))
    throw std::invalid_argument("duration '" + text + "' must be a finite value >= 0");
  // int64 nanoseconds hold about 292 years; beyond that the conversion would wrap.
  const double ns = value * scale;
  if (!(ns < 9.2e18)) throw std::invalid_argument("duration '" + text + "' is too large (at most about 292 years)");
  return Duration(int64_t(std::llround(ns)));
}

std::string format_duration(Duration d) {
  double ns = double(d.count());
  char buf[64];
  double a = std::fabs(ns);
  if (a >= 1e9) std::snprintf(buf, sizeof buf, "%.3g s", ns / 1e9);
  else if (a >= 1e6) std::snprintf(buf, sizeof buf, "%.3g ms", ns / 1e6);
  else if (a >= 1e3) std::snprintf(buf, sizeof buf, "%.3g us", ns / 1e3);
  else std::snprintf(buf, sizeof buf, "%.0f ns", ns);
  return buf;
}

}  // namespace mca
