// Named threads: every thread mcakit starts carries a name that says what it is, so that
// `ps -L`, `top -H`, gdb and /proc/<pid>/task/*/comm show "mca:loop:hand", "mca:rec", ...
// instead of the program's name. A thread may also ask for SCHED_FIFO and a CPU; what the
// system does not permit is returned as a Status for the caller to report once, and the
// thread runs anyway (normal scheduling, any CPU).
#pragma once
#include <functional>
#include <string>
#include <thread>

#include "mca/status.h"

namespace mca {

// The kernel keeps at most 15 characters of a thread's name (16 with the terminator).
constexpr size_t kThreadNameMax = 15;

struct ThreadOptions {
  std::string name;   // 1..kThreadNameMax characters; start_named_thread() checks
  int priority = 0;   // SCHED_FIFO priority 1..99; 0 = normal scheduling
  int cpu = -1;       // pin to this CPU; -1 = any
  std::string what;   // how problems name the thread, e.g. "loop 'hand'"; "" = "thread '<name>'"
};

// prefix + name, cut to kThreadNameMax characters: thread_name("mca:loop:", "vision").
std::string thread_name(const std::string& prefix, const std::string& name);

// A started thread, and what of its options the system did not permit (the thread runs anyway).
struct [[nodiscard]] StartedThread {
  std::thread thread;
  // ok when name, CPU and priority were all applied; otherwise e.g. "SCHED_FIFO priority 80
  // for loop 'hand' not permitted (Operation not permitted); running with normal scheduling."
  Status status;
};

// Starts fn on a new thread that is named, pinned and given its priority before fn runs;
// returns once that is done. Throws std::invalid_argument for an empty or too long name.
StartedThread start_named_thread(const ThreadOptions& options, std::function<void()> fn);

// The same with a name only (normal scheduling, any CPU: nothing to refuse once the name is
// checked).
std::thread start_named_thread(const std::string& name, std::function<void()> fn);

// Names the calling thread (checked like start_named_thread()).
void set_current_thread_name(const std::string& name);
// The calling thread's name as the kernel has it.
std::string current_thread_name();

}  // namespace mca
