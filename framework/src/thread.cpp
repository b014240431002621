#include "mca/thread.h"

#include <pthread.h>
#include <sched.h>

#include <cstring>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace mca {

namespace {
void check_name(const std::string& name) {
  if (name.empty()) throw std::invalid_argument("a thread needs a name");
  if (name.size() > kThreadNameMax)
    throw std::invalid_argument("thread name '" + name + "' is " + std::to_string(name.size()) +
                                " characters; the kernel keeps at most " + std::to_string(kThreadNameMax));
}

// On the new thread: name, CPU, priority. An error names what was not permitted.
Status apply(const ThreadOptions& o) {
  const std::string what = o.what.empty() ? "thread '" + o.name + "'" : o.what;
  std::string problem;
  auto say = [&](const std::string& sentence) { problem += (problem.empty() ? "" : " ") + sentence; };
  if (int rc = pthread_setname_np(pthread_self(), o.name.c_str()))
    say("cannot name thread '" + o.name + "': " + std::strerror(rc) + ".");
  if (o.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(o.cpu, &set);
    if (int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set))
      say("cannot pin " + what + " to CPU " + std::to_string(o.cpu) + ": " + std::strerror(rc) + ".");
  }
  if (o.priority > 0) {
    sched_param sp{};
    sp.sched_priority = o.priority;
    if (int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp))
      say("SCHED_FIFO priority " + std::to_string(o.priority) + " for " + what + " not permitted (" +
          std::strerror(rc) + "); running with normal scheduling.");
  }
  return problem.empty() ? Status() : Status::error(problem);
}
}  // namespace

std::string thread_name(const std::string& prefix, const std::string& name) {
  return (prefix + name).substr(0, kThreadNameMax);
}

StartedThread start_named_thread(const ThreadOptions& options, std::function<void()> fn) {
  check_name(options.name);
  // Shared by both threads, so that neither outlives what the other still touches.
  struct Ready {
    std::mutex m;
    std::condition_variable cv;
    bool done = false;
    Status status;
  };
  auto ready = std::make_shared<Ready>();
  std::thread t([options, ready, fn = std::move(fn)] {
    Status applied = apply(options);
    {
      std::lock_guard<std::mutex> lock(ready->m);
      ready->status = std::move(applied);
      ready->done = true;
      ready->cv.notify_one();
    }
    fn();
  });
  std::unique_lock<std::mutex> lock(ready->m);
  ready->cv.wait(lock, [&] { return ready->done; });
  return StartedThread{std::move(t), std::move(ready->status)};
}

std::thread start_named_thread(const std::string& name, std::function<void()> fn) {
  ThreadOptions o;
  o.name = name;
  return start_named_thread(o, std::move(fn)).thread;
}

void set_current_thread_name(const std::string& name) {
  check_name(name);
  if (int rc = pthread_setname_np(pthread_self(), name.c_str()))
    throw std::runtime_error("cannot name thread '" + name + "': " + std::strerror(rc));
}

std::string current_thread_name() {
  char buf[kThreadNameMax + 1] = {};
  if (pthread_getname_np(pthread_self(), buf, sizeof buf) != 0) return "";
  return buf;
}

}  // namespace mca
