// Loop: a periodic thread that runs a list of top-level groups. Each cycle:
//   1. apply queued parameter and value writes (a cycle boundary),
//   2. take the newest values of incoming cross-loop mailboxes,
//   3. sense phase of every group, 4. control phase of every group,
//   5. hand a snapshot to observers (lossy, lock-free), 6. update statistics.
// Real clock: absolute waits on CLOCK_MONOTONIC (a futex wait with an absolute timeout: the
// same timer as clock_nanosleep(TIMER_ABSTIME), but request_stop() ends it at once). A cycle
// that ends after the next period began is an overrun: counted, its lateness recorded, and
// the missed periods skipped (no burst catch-up). Optionally the loop faults after N
// consecutive overruns. Simulated clock: the part calls run_cycle() in virtual time.
#pragma once
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "mca/command_queue.h"
#include "mca/error.h"
#include "mca/module.h"
#include "mca/observer.h"
#include "mca/stats.h"
#include "mca/status.h"
#include "mca/time.h"

namespace mca {

class Group;
class EdgeCopy;
namespace detail {
class Schedule;  // the phase runner (internal to the library)
}

// Measuring sense()/control() durations: never, every 16th cycle (default), every cycle.
enum class HookTiming { kOff, kSampled, kAll };

// A loop as configured (`loops:` in a config).
struct LoopConfig {
  LoopConfig() = default;
  explicit LoopConfig(Duration period_, int priority_ = 0) : period(period_), priority(priority_) {}
  Duration period{std::chrono::milliseconds(10)};
  int priority = 0;   // SCHED_FIFO priority (1..99) when real time is requested; 0 = normal
  int cpu = -1;       // pin to this CPU; -1 = any
  int max_consecutive_overruns = 0;  // fault the loop after this many in a row; 0 = never
  HookTiming timing = HookTiming::kSampled;
  SourceLocation where;  // where the config declared it
};

// Written by the loop's thread; read after the run (or racily while it runs).
struct LoopStats {
  uint64_t cycles = 0;          // cycles run
  uint64_t overruns = 0;        // cycles that ended after the next period began
  uint64_t missed_periods = 0;  // periods skipped after overruns (no catch-up)
  int64_t max_lateness_ns = 0;  // how far past the next period start the worst cycle ended
  uint64_t consecutive_overruns = 0;  // the current run of overruns (faults at the limit)
  LatencyHistogram wakeup;      // actual wake-up minus scheduled time (real clock only)
  LatencyHistogram cycle_time;  // duration of the cycle's work (real clock only)
  uint64_t commands = 0;        // queued parameter/value writes applied
};

class Loop {
 public:
  Loop(std::string name, LoopConfig config);
  ~Loop();
  Loop(const Loop&) = delete;
  Loop& operator=(const Loop&) = delete;

  const std::string& name() const { return name_; }
  const LoopConfig& config() const { return config_; }
  const CycleContext& context() const { return ctx_; }   // what its modules see (now(), cycle())
  const LoopStats& stats() const { return stats_; }
  bool faulted() const { return faulted_.load(); }       // too many consecutive overruns (any thread)
  // How often one of this loop's modules filled its fault report slot (any thread): the
  // part's cheap "anything to print?" check, counted per loop so parts do not see each other.
  uint64_t fault_reports() const { return fault_reports_.load(std::memory_order_acquire); }
  const std::vector<Group*>& groups() const { return sense_groups_; }  // in sense order

  // Configuration (by the Part, before start). compile() takes the loop's top-level groups
  // in phase order (only those with work in the phase) and builds the flat cycle schedule:
  // every (module hook, edge copies) step of a phase, groups unfolded, in one contiguous
  // array, the edge copies as (source, target, count) records in the order they run, and the
  // values of every vector of the loop's modules moved into one arena laid out in execution
  // order, so that a cycle walks memory forward. An opaque group (a Group subclass with a
  // hook of its own) is one step; its children get a schedule of their own, run by its hook.
  void compile(std::vector<Group*> sense_order, std::vector<Group*> control_order);
  struct ScheduleInfo {
    size_t sense_steps = 0, control_steps = 0;  // steps per phase (hooks, group entries/exits)
    size_t copies = 0;                          // edge copy records
    size_t arena_doubles = 0;                   // values in the arena
  };
  ScheduleInfo schedule_info() const;
  void add_incoming(EdgeCopy* e) { incoming_.push_back(e); }
  void add_observer(Tap* o) { observers_.push_back(o); }
  CommandQueue& commands() { return commands_; }  // any thread: writes for the next cycle boundary
  void set_simulated(bool on) { ctx_.simulated = on; }

  // One full cycle at scheduled time `t` (real-time safe).
  void run_cycle(TimePoint t);

  // Real clock. start_thread() returns once the thread runs; the thread runs either way, and
  // an error says what was requested but not permitted (SCHED_FIFO, the CPU), in one line.
  Status start_thread(bool realtime);
  // Any thread; the loop ends after its current cycle, or at once while it waits for the next
  // period (however long the period is).
  void request_stop();
  void join();                                 // waits for the thread after request_stop()
  bool running() const { return thread_.joinable(); }

 private:
  void thread_main();
  bool wait_until(TimePoint t);  // false: a stop was requested

  struct alignas(64) ArenaLine {
    double v[8];
  };
  void place(Module* m, bool sense, size_t& at, bool count_only);

  std::string name_;
  LoopConfig config_;
  CycleContext ctx_;
  LoopStats stats_;
  std::unique_ptr<detail::Schedule> schedule_;  // the phase runner's steps (schedule.h)
  std::unique_ptr<ArenaLine[]> arena_;
  size_t arena_doubles_ = 0;
  std::vector<Group*> sense_groups_, control_groups_;
  std::vector<EdgeCopy*> incoming_;
  std::vector<Tap*> observers_;
  CommandQueue commands_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int> wake_{0};  // the futex word of the wait: 1 after request_stop()
  std::atomic<bool> faulted_{false};
  std::atomic<uint64_t> fault_reports_{0};
};

}  // namespace mca
