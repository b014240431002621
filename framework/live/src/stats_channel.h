// The statistics channel /mcakit/stats: once a second, per loop its cycles, overruns and
// wake-up latency, per module its hook times and faults, and the live server's own counters.
// A StatsTap per loop copies them on the loop's thread (where they are written) into a small
// single-producer/single-consumer ring; the server's thread reads the rings and writes the JSON.
#pragma once
#include <atomic>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "live_limits.h"
#include "mca/channels.h"
#include "mca/part.h"

namespace mca::live {

// Once a second of its loop's time, a snapshot of the statistics. No allocation, lock or
// wait; a full ring skips that second.
struct StatsTap : Tap {
  static constexpr size_t kSlots = kStatsSlots;
  static constexpr size_t kLoopValues = 7, kModuleValues = 5;
  static constexpr size_t kModuleTickValues = 4;  // the first module values: hook clock ticks
  const Loop* loop = nullptr;
  std::vector<const Module*> modules;
  size_t stride = 0;
  std::vector<double> values;
  TimePoint next{std::numeric_limits<int64_t>::min()};
  std::atomic<int64_t> now_ns{std::numeric_limits<int64_t>::min()};  // the newest cycle's time
  alignas(64) std::atomic<size_t> head{0};
  alignas(64) std::atomic<size_t> tail{0};

  void capture(const CycleContext& ctx) override;
};

class StatsChannel {
 public:
  // Adds a StatsTap to every loop of the part (built, not started; the part owns the taps) and
  // returns the channel that describes their messages.
  Channel attach(Part& part, uint16_t id);
  // Server thread: takes the newest snapshot of every tap.
  void collect();
  // The newest cycle time of any loop (the part's clock); int64 min before the first cycle.
  int64_t latest_cycle_ns() const;
  // The message, from the newest snapshots and the live server's counters.
  std::string message(size_t clients, uint64_t sent, uint64_t dropped, uint64_t tap_dropped) const;

 private:
  std::vector<StatsTap*> taps_;
  std::vector<std::vector<double>> latest_;  // per tap, the newest snapshot
};

}  // namespace mca::live
