// Running: start/stop with each module's hooks, real-time setup (mlockall, the loop
// threads, blocked SIGINT/SIGTERM/SIGHUP), the simulated-clock scheduler, waiting for a
// signal, and printing module faults off the loop threads.
#include <pthread.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <thread>

#include "mca/error.h"
#include "mca/part.h"
#include "module_state.h"
#include "part_internal.h"

namespace mca {

using detail::describe;
using detail::visit;

sigset_t Part::stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  return set;
}

void Part::print_fault_reports() {
  uint64_t gen = 0;
  for (const auto& l : loops_) gen += l->fault_reports();
  if (gen == fault_reports_seen_) return;
  fault_reports_seen_ = gen;
  for (Module* m : modules_) detail::print_fault_report(*m);
}

void Part::start() {
  if (running_) return;
  build();
  rt_warning_.clear();
  modules_.clear();
  std::string io_modules;
  visit(root_, [&](Module& m) {
    // The first cycle propagates all. An empty vector receives nothing, ever: its flag stays
    // clear, so a group without an input in a phase reads "nothing new" whether its loop
    // unfolds it or it runs as one opaque step.
    for (int k = 0; k < kVectorKinds; ++k)
      if (!m.vec(VectorKind(k)).empty()) m.vec(VectorKind(k)).mark_changed();
    if (&m == &root_) return;
    modules_.push_back(&m);
    if (sim_clock_ && m.needs_real_time_io()) io_modules += (io_modules.empty() ? "" : ", ") + describe(m);
  });
  if (!io_modules.empty())
    rt_warning_ += io_modules + (io_modules.find(", ") == std::string::npos ? " does" : " do") +
                   " real-time I/O: under the simulated clock it sees only what its device delivers in real time "
                   "while the part runs (possibly nothing). ";
  fault_reports_seen_ = ~uint64_t(0);
  if (!sim_clock_) {
    // Before any module starts a thread: every thread made from here on (loops, module I/O)
    // inherits the blocked stop signals, and only the thread that waits for them takes them.
    sigset_t set = stop_signals();
    mask_saved_ = pthread_sigmask(SIG_BLOCK, &set, &saved_mask_) == 0;
  }
  visit(root_, [&](Module& m) {
    if (&m == &root_) return;
    try {
      m.start();
    } catch (const std::exception& e) {
      if (mask_saved_) {
        pthread_sigmask(SIG_SETMASK, &saved_mask_, nullptr);
        mask_saved_ = false;
      }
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
    rt_warning_ += std::string("mlockall not permitted (") + std::strerror(errno) + "); memory may be paged. ";
  for (auto& l : loops_)
    if (Status started = l->start_thread(realtime_); !started) rt_warning_ += started.message() + " ";
}

std::string Part::keep_thread_off_loop_cpus() const {
  cpu_set_t allowed;
  if (pthread_getaffinity_np(pthread_self(), sizeof allowed, &allowed) != 0) return "";
  cpu_set_t left = allowed;
  bool any = false;
  for (const auto& l : loops_) {
    const int cpu = l->config().cpu;
    if (cpu >= 0 && cpu < CPU_SETSIZE && CPU_ISSET(cpu, &left)) CPU_CLR(cpu, &left), any = true;
  }
  if (!any || CPU_COUNT(&left) == 0) return "";
  if (pthread_setaffinity_np(pthread_self(), sizeof left, &left) != 0) return "";
  std::string cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &left)) cpus += (cpus.empty() ? "" : ",") + std::to_string(c);
  return cpus;
}

void Part::stop() {
  if (!running_) return;
  for (auto& l : loops_) l->request_stop();
  for (auto& l : loops_) l->join();
  running_ = false;
  print_fault_reports();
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
    while (monotonic_now() < end && !any_loop_faulted()) {
      std::this_thread::sleep_for(std::min<Duration>(end - monotonic_now(), std::chrono::milliseconds(20)));
      print_fault_reports();
    }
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
    for (auto& fn : sim_consumers_) fn();
    print_fault_reports();  // one atomic load per loop unless a module faulted
  }
  sim_now_ = end;
}

void Part::run_cycles(uint64_t k, const std::string& loop_name) {
  if (!sim_clock_) throw std::logic_error("run_cycles() steps the simulated clock; on the real clock use run_for()");
  if (!running_) start();
  if (k == 0 || loops_.empty()) return;
  size_t target = 0;
  if (loop_name.empty()) {
    for (size_t i = 1; i < loops_.size(); ++i)
      if (loops_[i]->config().period < loops_[target]->config().period) target = i;
  } else {
    target = loops_.size();
    std::string names;
    for (size_t i = 0; i < loops_.size(); ++i) {
      if (loops_[i]->name() == loop_name) target = i;
      names += (names.empty() ? "" : ", ") + loops_[i]->name();
    }
    if (target == loops_.size()) throw ConfigError(unknown_message("loop", loop_name, " for run_cycles()", names, "(none)"));
  }
  // the k-th cycle from now starts at next + (k - 1) period: run everything due up to it
  const TimePoint last = sim_next_[target] + loops_[target]->config().period * int64_t(k - 1);
  run_for(last - sim_now_ + Duration(1));
  sim_now_ = last;
}

bool Part::any_loop_faulted() const {
  for (const auto& l : loops_)
    if (l->faulted()) return true;
  return false;
}

bool Part::run_until_signal(Duration limit, int* signal) {
  if (signal) *signal = 0;
  if (!running_) start();
  if (sim_clock_) {
    run_for(limit);
    return true;
  }
  const sigset_t set = stop_signals();
  const TimePoint deadline = limit > Duration(0) ? monotonic_now() + limit : TimePoint::max();
  for (;;) {
    print_fault_reports();
    if (any_loop_faulted()) return false;
    TimePoint now = monotonic_now();
    if (now >= deadline) return true;
    Duration wait = std::min<Duration>(deadline - now, std::chrono::milliseconds(50));
    timespec ts{time_t(wait.count() / 1000000000LL), long(wait.count() % 1000000000LL)};
    int sig = sigtimedwait(&set, nullptr, &ts);
    if (sig > 0) {
      if (signal) *signal = sig;
      return true;
    }
  }
}

}  // namespace mca
