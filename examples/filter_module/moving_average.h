// example.MovingAverage: the mean of the last `window` samples of SI `in`, on SO `out`.
// A complete module: two elements, one runtime parameter, a buffer and an end-of-run report.
#pragma once
#include <algorithm>
#include <ostream>
#include <vector>

#include "mca/module.h"

namespace example {

class MovingAverage : public mca::Module {
 public:
  // The largest window; the ring buffer holds this many samples.
  static constexpr int kMaxWindow = 100;

  // Each element is declared once, as a member: name, unit, default, description.
  // Edges write the input; the module reads it with in() and writes out.set(v).
  mca::SiElement in{this, "in", "", 0.0, "raw signal"};
  mca::SoElement out{this, "out", "", 0.0, "mean of the last `window` samples"};

  // A runtime parameter may change while the part runs (--set before, Part::set_parameter
  // during); the loop applies a change between two cycles, never in the middle of sense().
  mca::Parameter<int> window{this, "window", 10,
                             mca::ParamInfo().range(1, kMaxWindow).describe("samples averaged").runtime()};

  // configure() runs once before the part starts and may allocate: the ring is sized for
  // the largest window, so that changing `window` later needs no new memory.
  void configure() override { ring_.assign(kMaxWindow, 0.0); }

  // start() runs before the first cycle: forget the samples of an earlier run.
  void start() override { next_ = filled_ = 0; }

  // sense() runs every cycle (SI -> SO: sensor data flows up). It must not allocate, lock
  // or block. Summing the window each time is simpler than a running sum that would have
  // to be repaired whenever `window` changes, and it costs at most kMaxWindow additions.
  void sense() override {
    ring_[next_] = in();
    next_ = (next_ + 1) % ring_.size();
    filled_ = std::min(filled_ + 1, ring_.size());
    const size_t n = std::min(filled_, size_t(window()));
    double sum = 0.0;
    for (size_t k = 1; k <= n; ++k) sum += ring_[(next_ + ring_.size() - k) % ring_.size()];
    out.set(sum / double(n));
  }

  // Printed after the part's summary.
  void report(std::ostream& os) const override {
    os << path() << ": in = " << in() << ", out = " << out() << " (window " << window() << ")\n";
  }

 private:
  std::vector<double> ring_;  // the last kMaxWindow samples; next_ is where the next one goes
  size_t next_ = 0, filled_ = 0;
};

}  // namespace example
