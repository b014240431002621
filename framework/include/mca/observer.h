// Observers receive a snapshot of chosen values after every cycle of a loop through a
// lossy single-producer/single-consumer ring: a slow tool loses snapshots (counted), it
// never slows the loop down.
#pragma once
#include <atomic>
#include <cstdint>
#include <optional>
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

// The values of one snapshot, in probe order: a view into the observer.
class SampleValues {
 public:
  SampleValues(const double* data, size_t n) : data_(data), n_(n) {}
  size_t size() const { return n_; }
  double operator[](size_t i) const { return data_[i]; }
  const double* begin() const { return data_; }
  const double* end() const { return data_ + n_; }
  std::vector<double> to_vector() const { return std::vector<double>(begin(), end()); }

 private:
  const double* data_;
  size_t n_;
};

// One cycle's snapshot as pop() returns it.
struct Sample {
  uint64_t cycle;      // the loop's cycle number
  TimePoint time;      // its scheduled time
  SampleValues values; // valid until the next pop() on the same observer
};

class Observer : public Tap {
 public:
  Observer(std::vector<Probe> probes, size_t capacity);
  // Loop side (real-time): copies the probed values, or counts a drop when full.
  void capture(const CycleContext& ctx) override;
  // Consumer side (one thread): takes the oldest snapshot, or nullopt when none is waiting.
  // Allocates nothing: the values are copied into the observer's own buffer, so the slot
  // goes back to the loop at once.
  std::optional<Sample> pop();
  const std::vector<Probe>& probes() const { return probes_; }
  uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::vector<Probe> probes_;
  size_t capacity_;
  std::vector<double> values_;
  std::vector<uint64_t> cycles_;
  std::vector<TimePoint> times_;
  std::vector<double> popped_;  // the consumer's copy of the last popped snapshot
  alignas(64) std::atomic<size_t> head_{0};
  alignas(64) std::atomic<size_t> tail_{0};
  std::atomic<uint64_t> dropped_{0};
};

}  // namespace mca
