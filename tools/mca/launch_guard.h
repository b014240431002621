// The launcher's guard: a small process of its own that outlives a launcher killed with
// SIGKILL and then ends the parts' process groups (the parent-death signal reaches only a
// part's first process, not what it started). The launcher tells it each group that starts
// and each that ended; an orderly end tells it so, and it goes without killing anything.
#pragma once
#include <sys/types.h>

namespace mca::tool {

class LaunchGuard {
 public:
  LaunchGuard();   // forks the guard (std::runtime_error when it cannot)
  ~LaunchGuard();  // closes the pipe without "done": the guard ends the groups still known
  LaunchGuard(const LaunchGuard&) = delete;
  LaunchGuard& operator=(const LaunchGuard&) = delete;

  void started(pid_t pgid);
  void ended(pid_t pgid);
  // Every part has ended: the guard goes, ending nothing; waits for it.
  void done();
  pid_t pid() const { return pid_; }

 private:
  void send(int32_t v);
  pid_t pid_ = -1;
  int fd_ = -1;
};

}  // namespace mca::tool
