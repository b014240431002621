// Running: start/stop with each module's hooks, real-time setup (mlockall, the loop
// threads, blocked SIGINT/SIGTERM), the simulated-clock scheduler and waiting for a signal.
#include <pthread.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <thread>

#include "mca/part.h"
#include "part_internal.h"

namespace mca {

using detail::describe;
using detail::visit;

void Part::start() {
  if (running_) return;
  build();
  visit(root_, [&](Module& m) {
    for (int k = 0; k < kVectorKinds; ++k) m.vec(VectorKind(k)).mark_changed();  // first cycle propagates all
  });
  visit(root_, [&](Module& m) {
    if (&m == &root_) return;
    try {
      m.start();
    } catch (const std::exception& e) {
      throw std::runtime_error(describe(m) + ": start() failed: " + e.what());
    }
  });
  running_ = true;
  for (auto& l : loops_) l->set_simulated(sim_clock_);
  if (sim_clock_) {
    sim_next_.assign(loops_.size(), sim_now_);
    return;
  }
  if (realtime_ && mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    rt_warning_ = std::string("mlockall not permitted (") + std::strerror(errno) + "); memory may be paged. ";
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  mask_saved_ = pthread_sigmask(SIG_BLOCK, &set, &saved_mask_) == 0;
  for (auto& l : loops_) {
    std::string w;
    l->start_thread(realtime_, &w);
    rt_warning_ += w;
  }
}

void Part::stop() {
  if (!running_) return;
  for (auto& l : loops_) l->request_stop();
  for (auto& l : loops_) l->join();
  running_ = false;
  std::vector<Module*> all;
  visit(root_, [&](Module& m) {
    if (&m != &root_) all.push_back(&m);
  });
  std::string failures;
  for (auto it = all.rbegin(); it != all.rend(); ++it) {
    try {
      (*it)->stop();
    } catch (const std::exception& e) {
      failures += describe(**it) + ": stop() failed: " + e.what() + "\n";
    }
  }
  if (mask_saved_) {
    pthread_sigmask(SIG_SETMASK, &saved_mask_, nullptr);
    mask_saved_ = false;
  }
  if (!failures.empty()) throw std::runtime_error(failures);
}

void Part::run_for(Duration d) {
  if (!running_) start();
  if (!sim_clock_) {
    TimePoint end = monotonic_now() + d;
    while (monotonic_now() < end && !any_loop_faulted())
      std::this_thread::sleep_for(std::min<Duration>(end - monotonic_now(), std::chrono::milliseconds(20)));
    return;
  }
  const TimePoint end = sim_now_ + d;
  for (;;) {
    int best = -1;
    for (size_t i = 0; i < loops_.size(); ++i) {
      if (sim_next_[i] >= end) continue;
      if (best < 0 || sim_next_[i] < sim_next_[size_t(best)] ||
          (sim_next_[i] == sim_next_[size_t(best)] && loops_[i]->config().priority > loops_[size_t(best)]->config().priority))
        best = int(i);
    }
    if (best < 0) break;
    sim_now_ = sim_next_[size_t(best)];
    loops_[size_t(best)]->run_cycle(sim_now_);
    sim_next_[size_t(best)] += loops_[size_t(best)]->config().period;
  }
  sim_now_ = end;
}

bool Part::any_loop_faulted() const {
  for (const auto& l : loops_)
    if (l->faulted()) return true;
  return false;
}

bool Part::run_until_signal(Duration limit) {
  if (!running_) start();
  if (sim_clock_) {
    run_for(limit);
    return true;
  }
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  const TimePoint deadline = limit > Duration(0) ? monotonic_now() + limit : TimePoint::max();
  for (;;) {
    if (any_loop_faulted()) return false;
    TimePoint now = monotonic_now();
    if (now >= deadline) return true;
    Duration wait = std::min<Duration>(deadline - now, std::chrono::milliseconds(50));
    timespec ts{time_t(wait.count() / 1000000000LL), long(wait.count() % 1000000000LL)};
    if (sigtimedwait(&set, nullptr, &ts) > 0) return true;
  }
}

}  // namespace mca
