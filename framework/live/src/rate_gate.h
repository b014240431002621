// The per-channel rate limit of the live server: a due time with half a period of slack (a
// token bucket one message deep). A message passes when it comes later than half a period
// before its due time; the due time then moves a period on from the later of itself and the
// message's time less the slack. So a loop at the limit passes every cycle however its
// phases jitter, a faster loop is thinned to the limit evenly (never halved), and in the long
// run no more than one message per period passes.
#pragma once
#include <algorithm>
#include <cstdint>

namespace mca::live {

// A loop up to this much faster than live.rate_hz passes at its own rate: a 33 ms loop (30.3 Hz)
// under the default 30 is not thinned.
inline constexpr double kRateTolerance = 0.02;

class RateGate {
 public:
  // Whether a message at t (ns) passes with `period` ns between messages; if so, noted.
  bool pass(int64_t t, int64_t period) {
    const int64_t slack = period / 2;
    if (t <= next_due_ - slack) return false;
    next_due_ = std::max(next_due_, t - slack) + period;
    return true;
  }
  // The earliest time (ns) at which a message would pass.
  int64_t open_from(int64_t period) const { return next_due_ - period / 2 + 1; }

 private:
  int64_t next_due_ = INT64_MIN / 4;  // nothing sent yet: anything passes
};

}  // namespace mca::live
