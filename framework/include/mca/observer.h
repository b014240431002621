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

struct Probe {
  std::string name;  // "group.module.so.element"
  const double* value;
};

class Observer {
 public:
  Observer(std::vector<Probe> probes, size_t capacity);
  // Loop side (real-time): copies the probed values, or counts a drop when full.
  void capture(const CycleContext& ctx);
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
