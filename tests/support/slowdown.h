// How much slower and larger the code under test is in this build: 1 normally, more under a
// sanitizer (tests/CMakeLists.txt sets MCA_SANITIZER_SLOWDOWN). Deadlines that wait for an
// event, timeouts that kill a child and children's memory limits scale by it; what a test
// asserts (counts, values, rates relative to each other) does not.
#pragma once
#include <chrono>

#ifndef MCA_SANITIZER_SLOWDOWN
#define MCA_SANITIZER_SLOWDOWN 1
#endif

namespace mca::test {

constexpr int kSlowdown = MCA_SANITIZER_SLOWDOWN;

template <class Rep, class Period>
constexpr std::chrono::duration<Rep, Period> scaled(std::chrono::duration<Rep, Period> d) {
  return d * kSlowdown;
}
constexpr long scaled(long n) { return n * kSlowdown; }

}  // namespace mca::test
