#include "mca/time.h"

#include <time.h>

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace mca {

TimePoint monotonic_now() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return TimePoint(int64_t(ts.tv_sec) * 1000000000LL + ts.tv_nsec);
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
