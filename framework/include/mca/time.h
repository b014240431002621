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

// Parses "5ms", "33 ms", "1.5s", "200us", "100ns", "2min". A bare number is rejected:
// periods without units are a classic source of factor-1000 bugs. Throws std::invalid_argument.
Duration parse_duration(const std::string& text);

// "5 ms", "1.25 s", "830 us": a short human form.
std::string format_duration(Duration d);

inline double to_seconds(Duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace mca
