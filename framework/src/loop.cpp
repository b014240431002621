#include "mca/loop.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <linux/futex.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "mca/edge.h"
#include "mca/group.h"

namespace mca {

static_assert(sizeof(std::atomic<int>) == sizeof(int), "the futex word is an atomic<int>");

Loop::Loop(std::string name, LoopConfig config) : name_(std::move(name)), config_(std::move(config)) {
  ctx_.period = config_.period;
}

Loop::~Loop() {
  request_stop();
  join();
}

void Loop::run_cycle(TimePoint t) {
  ctx_.now = t;
  ctx_.cycle = stats_.cycles;
  ctx_.time_hooks = config_.timing == HookTiming::kAll ||
                    (config_.timing == HookTiming::kSampled && (stats_.cycles & 15u) == 0);
  stats_.commands += commands_.drain();
  for (EdgeCopy* e : incoming_) e->receive();
  if (ctx_.time_hooks) ctx_.mark = monotonic_now();
  for (Group* g : sense_groups_) g->run_sense();
  for (Group* g : control_groups_) g->run_control();
  for (Tap* o : observers_) o->capture(ctx_);
  ++stats_.cycles;
}

static timespec to_timespec(TimePoint t) {
  timespec ts;
  ts.tv_sec = time_t(t.count() / 1000000000LL);
  ts.tv_nsec = long(t.count() % 1000000000LL);
  return ts;
}

void Loop::start_thread(bool realtime, std::string* rt_warning) {
  stop_.store(false);
  wake_.store(0);
  started_.store(0);
  thread_ = std::thread([this, realtime] { thread_main(realtime); });
  while (started_.load() == 0) std::this_thread::yield();
  if (rt_warning && !rt_problem_.empty()) *rt_warning = rt_problem_;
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

void Loop::thread_main(bool realtime) {
  std::string problem;
  if (config_.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(config_.cpu, &set);
    int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    if (rc != 0) problem += "cannot pin loop '" + name_ + "' to CPU " + std::to_string(config_.cpu) + ": " + std::strerror(rc) + ". ";
  }
  if (realtime && config_.priority > 0) {
    sched_param sp{};
    sp.sched_priority = config_.priority;
    int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc != 0)
      problem += "SCHED_FIFO priority " + std::to_string(config_.priority) + " for loop '" + name_ +
                 "' not permitted (" + std::strerror(rc) + "); running with normal scheduling. ";
  }
  // Timer slack defaults to 50 us for normal threads; a periodic loop wants its wake-ups on time.
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  rt_problem_ = problem;
  started_.store(1);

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
