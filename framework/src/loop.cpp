#include "mca/loop.h"

#include <sys/prctl.h>
#include <linux/futex.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "mca/edge.h"
#include "mca/group.h"
#include "mca/thread.h"
#include "schedule.h"

namespace mca {

static_assert(sizeof(std::atomic<int>) == sizeof(int), "the futex word is an atomic<int>");

Loop::Loop(std::string name, LoopConfig config)
    : name_(std::move(name)), config_(std::move(config)), schedule_(std::make_unique<detail::Schedule>()) {
  ctx_.period = config_.period;
  ctx_.fault_reports = &fault_reports_;
}

Loop::~Loop() {
  request_stop();
  join();
}

// ---- the compiled schedule ----------------------------------------------------------------

void Loop::place(Module* m, bool sense, size_t& at, bool count_only) {
  const VectorKind kinds[2] = {sense ? VectorKind::kSI : VectorKind::kCI, sense ? VectorKind::kSO : VectorKind::kCO};
  for (VectorKind k : kinds) {
    DataVector& v = m->vec(k);
    if (v.empty() || v.relocated()) continue;
    if (!count_only) v.relocate(arena_[0].v + at);
    at += v.size();
  }
  if (!m->is_group()) return;
  const Group* g = static_cast<const Group*>(m);
  for (Module* c : sense ? g->sense_order() : g->control_order()) place(c, sense, at, count_only);
}

void Loop::compile(std::vector<Group*> sense_order, std::vector<Group*> control_order) {
  sense_groups_ = std::move(sense_order);
  control_groups_ = std::move(control_order);
  // 1. the arena: every vector of the loop's groups, sense vectors in sense order, then the
  //    control vectors in control order (groups without work in a phase included).
  std::vector<Group*> all = sense_groups_;
  for (Group* g : control_groups_)
    if (std::find(all.begin(), all.end(), g) == all.end()) all.push_back(g);
  size_t n = 0;
  for (Group* g : all) place(g, true, n, true);
  for (Group* g : all) place(g, false, n, true);
  arena_doubles_ = n;
  arena_.reset(new ArenaLine[(n + 7) / 8 + 1]);
  n = 0;
  for (Group* g : all) place(g, true, n, false);
  for (Group* g : all) place(g, false, n, false);
  // 2. the steps and their copies, with the values' final addresses
  schedule_->clear(true);
  schedule_->clear(false);
  for (Group* g : sense_groups_) schedule_->add(*g, true, &ctx_);
  for (Group* g : control_groups_) schedule_->add(*g, false, &ctx_);
}

Loop::ScheduleInfo Loop::schedule_info() const {
  return ScheduleInfo{schedule_->steps(true), schedule_->steps(false), schedule_->copies(true) + schedule_->copies(false),
                      arena_doubles_};
}

void Loop::run_cycle(TimePoint t) {
  ctx_.now = t;
  ctx_.cycle = stats_.cycles;
  ctx_.time_hooks = config_.timing == HookTiming::kAll ||
                    (config_.timing == HookTiming::kSampled && (stats_.cycles & 15u) == 0);
  stats_.commands += commands_.drain();
  for (EdgeCopy* e : incoming_) e->receive();
  if (ctx_.time_hooks) ctx_.mark = hook_ticks();
  schedule_->run(true);
  schedule_->run(false);
  for (Tap* o : observers_) o->capture(ctx_);
  ++stats_.cycles;
}

static timespec to_timespec(TimePoint t) {
  timespec ts;
  ts.tv_sec = time_t(t.count() / 1000000000LL);
  ts.tv_nsec = long(t.count() % 1000000000LL);
  return ts;
}

Status Loop::start_thread(bool realtime) {
  stop_.store(false);
  wake_.store(0);
  ThreadOptions o;
  o.name = thread_name("mca:loop:", name_);
  o.priority = realtime ? config_.priority : 0;
  o.cpu = config_.cpu;
  o.what = "loop '" + name_ + "'";
  StartedThread started = start_named_thread(o, [this] { thread_main(); });
  thread_ = std::move(started.thread);
  return started.status;
}

// The wait for the next period: FUTEX_WAIT_BITSET with an absolute CLOCK_MONOTONIC timeout
// is the same hrtimer sleep as clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) (timer slack
// included), but request_stop() can end it at once: it sets the futex word and wakes it.
// A stop that comes between the check of the flag and the wait is not lost: the kernel
// compares the word before sleeping. Returns false when a stop was requested.
bool Loop::wait_until(TimePoint t) {
  const timespec ts = to_timespec(t);
  for (;;) {
    if (wake_.load(std::memory_order_acquire) != 0) return false;
    long rc = syscall(SYS_futex, reinterpret_cast<int*>(&wake_), FUTEX_WAIT_BITSET | FUTEX_PRIVATE_FLAG, 0, &ts,
                      nullptr, FUTEX_BITSET_MATCH_ANY);
    if (rc == 0 || errno == EINTR) continue;  // woken (spuriously, or by request_stop: the check above) or a signal
    if (errno == ETIMEDOUT) return true;
    if (errno == EAGAIN) return false;         // the word changed: a stop
    // (ENOSYS and the like: fall back to the plain sleep)
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    return true;
  }
}

void Loop::request_stop() {
  stop_.store(true);
  wake_.store(1, std::memory_order_release);
  syscall(SYS_futex, reinterpret_cast<int*>(&wake_), FUTEX_WAKE | FUTEX_PRIVATE_FLAG, 1, nullptr, nullptr, 0);
}

void Loop::join() {
  if (thread_.joinable()) thread_.join();
}

void Loop::thread_main() {
  // Timer slack defaults to 50 us for normal threads; a periodic loop wants its wake-ups on time.
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);

  const int64_t period = config_.period.count();
  TimePoint next = monotonic_now() + Duration(period);
  while (!stop_.load(std::memory_order_relaxed)) {
    if (!wait_until(next)) break;  // stopped while waiting: at once, not after the period
    TimePoint woke = monotonic_now();
    stats_.wakeup.record((woke - next).count());
    run_cycle(next);
    TimePoint end = monotonic_now();
    stats_.cycle_time.record((end - woke).count());
    next += Duration(period);
    if (end > next) {
      int64_t late = (end - next).count();
      ++stats_.overruns;
      ++stats_.consecutive_overruns;
      if (late > stats_.max_lateness_ns) stats_.max_lateness_ns = late;
      int64_t skip = late / period + 1;  // periods whose start already passed: skipped, not caught up
      stats_.missed_periods += uint64_t(skip);
      next += Duration(skip * period);
      if (config_.max_consecutive_overruns > 0 &&
          stats_.consecutive_overruns >= uint64_t(config_.max_consecutive_overruns)) {
        faulted_.store(true);
        break;
      }
    } else {
      stats_.consecutive_overruns = 0;
    }
  }
}

}  // namespace mca
