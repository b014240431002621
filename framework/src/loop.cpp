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

namespace mca {

static_assert(sizeof(std::atomic<int>) == sizeof(int), "the futex word is an atomic<int>");

Loop::Loop(std::string name, LoopConfig config) : name_(std::move(name)), config_(std::move(config)) {
  ctx_.period = config_.period;
  ctx_.fault_reports = &fault_reports_;
}

Loop::~Loop() {
  request_stop();
  join();
}

// ---- the compiled schedule ----------------------------------------------------------------

namespace {
const Group& plain_group() {
  static const Group g;
  return g;
}
// A group whose phase is Group's own (run the children in order) is unfolded into the
// schedule; a Group subclass with a hook of its own stays one opaque step.
bool unfoldable(const Module* m, bool sense) { return m->is_group() && m->same_hook_as(plain_group(), sense); }
}  // namespace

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

void Loop::unfold(Module* m, bool sense, std::vector<Step>& steps) {
  const VectorKind in = sense ? VectorKind::kSI : VectorKind::kCI;
  const VectorKind out = sense ? VectorKind::kSO : VectorKind::kCO;
  auto add_copies = [&](VectorKind from) {
    for (EdgeCopy* e : m->attached_edges(from)) {
      Copy c{};
      c.src_changed = e->source()->changed_flag();
      c.dst_changed = e->target()->changed_flag();
      c.n = uint32_t(e->size());
      if (e->cross_loop()) {
        slow_.push_back(SlowCopy{nullptr, nullptr, e});
        c.slow = uint32_t(slow_.size());
      } else if (e->contiguous()) {
        c.src = e->source()->data() + e->source_offset();
        c.dst = e->target()->mutable_data() + e->target_offset();
      } else {
        c.src = e->source()->data();
        c.dst = e->target()->mutable_data();
        slow_.push_back(SlowCopy{e->source_index(), e->target_index(), nullptr});
        c.slow = uint32_t(slow_.size());
      }
      copies_.push_back(c);
    }
    return uint32_t(copies_.size());
  };
  Step st{m, uint32_t(copies_.size()), 0, 0, kHook};
  if (unfoldable(m, sense)) {
    // A group without an interface in this phase (no vectors, no edges of its own) needs no
    // entry or exit step: there is no flag to take or clear and nothing to copy.
    const bool bare = m->vec(in).empty() && m->vec(out).empty();
    st.kind = kEnter;
    st.post = st.end = add_copies(in);
    if (!bare || st.end != st.pre) steps.push_back(st);
    const Group* g = static_cast<const Group*>(m);
    for (Module* c : sense ? g->sense_run() : g->control_run()) unfold(c, sense, steps);
    Step ex{m, uint32_t(copies_.size()), uint32_t(copies_.size()), 0, kExit};
    ex.end = add_copies(out);
    if (!bare || ex.end != ex.post) steps.push_back(ex);
    return;
  }
  st.post = add_copies(in);
  st.end = add_copies(out);
  const bool hook = m->is_group() || (m->hooks_ & (sense ? 1u : 2u));
  st.kind = hook ? kHook : kEdges;
  steps.push_back(st);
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
  sense_steps_.clear();
  control_steps_.clear();
  copies_.clear();
  slow_.clear();
  for (Group* g : sense_groups_) unfold(g, true, sense_steps_);
  for (Group* g : control_groups_) unfold(g, false, control_steps_);
}

Loop::ScheduleInfo Loop::schedule_info() const {
  return ScheduleInfo{sense_steps_.size(), control_steps_.size(), copies_.size(), arena_doubles_};
}

namespace {
// Contiguous copies of source and target that do not overlap each other, without a call or a
// loop for the common small sizes: two fixed-size moves that overlap in the middle cover any
// n in [k, 2k] (the overlap is written twice, with the same values).
template <size_t k>
inline void copy_pair(double* d, const double* s, uint32_t n) {
  std::memcpy(d, s, k * sizeof(double));
  std::memcpy(d + n - k, s + n - k, k * sizeof(double));
}
inline void copy_doubles(double* d, const double* s, uint32_t n) {
  if (n >= 8) {
    if (n <= 16) return copy_pair<8>(d, s, n);
    std::memcpy(d, s, size_t(n) * sizeof(double));
  } else if (n >= 4) {
    copy_pair<4>(d, s, n);
  } else if (n >= 2) {
    copy_pair<2>(d, s, n);
  } else if (n == 1) {
    *d = *s;
  }
}
}  // namespace

// Mapped and cross-loop copies: out of line, so that the common contiguous copy keeps the
// step loop's registers.
[[gnu::noinline]] void Loop::run_slow_copy(const Copy& c, const SlowCopy& x) {
  if (x.edge) {
    x.edge->run();  // cross-loop: into its mailbox
    return;
  }
  for (uint32_t k = 0; k < c.n; ++k) c.dst[x.dst_idx[k]] = c.src[x.src_idx[k]];
  *c.dst_changed = true;
}

template <bool kSense, bool kTimed>
void Loop::run_steps(const std::vector<Step>& steps) {
  constexpr int kIn = kSense ? int(VectorKind::kSI) : int(VectorKind::kCI);
  constexpr int kOut = kSense ? int(VectorKind::kSO) : int(VectorKind::kCO);
  const Copy* copies = copies_.data();
  const SlowCopy* slow = slow_.data();
  auto run_copies = [copies, slow](uint32_t b, uint32_t e) {
    for (; b != e; ++b) {
      const Copy& c = copies[b];
      if (!*c.src_changed) continue;
      if (c.slow == 0) {
        copy_doubles(c.dst, c.src, c.n);
        *c.dst_changed = true;
      } else {
        run_slow_copy(c, slow[c.slow - 1]);
      }
    }
  };
  for (const Step& st : steps) {
    Module* m = st.module;
    DataVector& in = m->vec_[kIn];
    switch (st.kind) {
      case kEnter:
        (kSense ? m->si_changed_ : m->ci_changed_) = in.changed();
        run_copies(st.pre, st.post);
        break;
      case kExit:
        in.clear_changed();
        run_copies(st.post, st.end);
        m->vec_[kOut].clear_changed();
        break;
      case kEdges:
        (kSense ? m->si_changed_ : m->ci_changed_) = in.changed();
        run_copies(st.pre, st.post);
        in.clear_changed();
        run_copies(st.post, st.end);
        m->vec_[kOut].clear_changed();
        break;
      case kHook: {
        (kSense ? m->si_changed_ : m->ci_changed_) = in.changed();
        run_copies(st.pre, st.post);
        bool ok = true;
        try {
          if constexpr (kSense) m->sense();
          else m->control();
        } catch (...) {
          m->record_current_fault(kSense);  // zero cost unless thrown
          ok = false;
        }
        if constexpr (kTimed) {
          if (!m->is_group()) {  // (an opaque group's children time themselves)
            const uint64_t t = hook_ticks();  // one clock read: the start was the previous hook's end
            (kSense ? m->stats_.sense : m->stats_.control).add(int64_t(t - ctx_.mark));
            ctx_.mark = t;
          }
        }
        in.clear_changed();
        if (ok) run_copies(st.post, st.end);
        m->vec_[kOut].clear_changed();
        break;
      }
    }
  }
}

void Loop::run_cycle(TimePoint t) {
  ctx_.now = t;
  ctx_.cycle = stats_.cycles;
  ctx_.time_hooks = config_.timing == HookTiming::kAll ||
                    (config_.timing == HookTiming::kSampled && (stats_.cycles & 15u) == 0);
  stats_.commands += commands_.drain();
  for (EdgeCopy* e : incoming_) e->receive();
  if (ctx_.time_hooks) {
    ctx_.mark = hook_ticks();
    run_steps<true, true>(sense_steps_);
    run_steps<false, true>(control_steps_);
  } else {
    run_steps<true, false>(sense_steps_);
    run_steps<false, false>(control_steps_);
  }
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
  std::string problem;
  thread_ = start_named_thread(o, [this] { thread_main(); }, &problem);
  if (!problem.empty()) return Status::error(problem);
  return {};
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
