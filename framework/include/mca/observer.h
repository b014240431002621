// Observers receive a snapshot of chosen values after every cycle of a loop through a
// lossy single-producer/single-consumer ring: a slow tool loses snapshots (counted), it
// never slows the loop down.
#pragma once
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "mca/module.h"

namespace mca {

// Anything a loop hands its cycle's values to, after the control phase: observers, channel
// taps of recorders and live servers. capture() runs on the loop's thread and must not
// allocate, lock or block; what its consumer cannot take it drops and counts.
class Tap {
 public:
  virtual ~Tap() = default;
  virtual void capture(const CycleContext& ctx) = 0;
};

struct Probe {
  std::string name;  // "group.module.so.element"
  const DataVector* vector;  // read at capture time: the part moves values into its loops' arenas at build
  size_t index;
};

class Observer : public Tap {
 public:
  Observer(std::vector<Probe> probes, size_t capacity);
  // Loop side (real-time): copies the probed values, or counts a drop when full.
  void capture(const CycleContext& ctx) override;
  // Consumer side, without copying: the oldest snapshot's values (probes().size() of them),
  // or nullptr when none is waiting; release() hands the slot back to the loop.
  const double* peek(uint64_t& cycle, TimePoint& time) const;
  void release();
  // Consumer side: takes the oldest snapshot; false when none is waiting.
  bool pop(uint64_t& cycle, TimePoint& time, std::vector<double>& values);
  const std::vector<Probe>& probes() const { return probes_; }
  uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::vector<Probe> probes_;
  size_t capacity_;
  std::vector<double> values_;
  std::vector<uint64_t> cycles_;
  std::vector<TimePoint> times_;
  alignas(64) std::atomic<size_t> head_{0};
  alignas(64) std::atomic<size_t> tail_{0};
  std::atomic<uint64_t> dropped_{0};
};

}  // namespace mca
