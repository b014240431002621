// The launcher's guard (launch_guard.h).
#include "launch_guard.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <set>
#include <stdexcept>
#include <string>

namespace mca::tool {
namespace {

bool any_alive(const std::set<pid_t>& groups) {
  for (pid_t g : groups)
    if (::kill(-g, 0) == 0) return true;
  return false;
}

// The guard's life: records until "done" (0) or the end of the pipe; then, unless done,
// SIGTERM to every group still known and SIGKILL to what is left after 2 s.
[[noreturn]] void guard_main(int fd) {
  prctl(PR_SET_NAME, "mca:launchguard");
  sigset_t all;
  sigfillset(&all);
  sigprocmask(SIG_SETMASK, &all, nullptr);  // only SIGKILL ends it early
  const int devnull = open("/dev/null", O_RDWR);
  for (int i = 0; i < 3; ++i) dup2(devnull, i);  // holds none of the launcher's outputs open
  std::set<pid_t> groups;
  for (;;) {
    int32_t v = 0;
    const ssize_t n = read(fd, &v, sizeof v);
    if (n < 0 && errno == EINTR) continue;
    if (n != ssize_t(sizeof v)) break;  // the launcher is gone
    if (v == 0) _exit(0);
    if (v > 0) groups.insert(pid_t(v));
    else groups.erase(pid_t(-v));
  }
  for (pid_t g : groups) ::kill(-g, SIGTERM);
  for (int i = 0; i < 40 && any_alive(groups); ++i) poll(nullptr, 0, 50);
  for (pid_t g : groups) ::kill(-g, SIGKILL);
  _exit(0);
}

}  // namespace

LaunchGuard::LaunchGuard() {
  int p[2];
  if (pipe2(p, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + strerror(errno));
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error(std::string("fork: ") + strerror(errno));
  if (pid_ == 0) {
    close(p[1]);
    setpgid(0, 0);  // the terminal's Ctrl-C to the launcher's group does not reach it
    guard_main(p[0]);
  }
  close(p[0]);
  fd_ = p[1];
}

LaunchGuard::~LaunchGuard() {
  if (fd_ >= 0) close(fd_);
}

void LaunchGuard::send(int32_t v) {
  if (fd_ < 0) return;
  while (write(fd_, &v, sizeof v) < 0 && errno == EINTR) {
  }
}
void LaunchGuard::started(pid_t pgid) { send(int32_t(pgid)); }
void LaunchGuard::ended(pid_t pgid) { send(-int32_t(pgid)); }
void LaunchGuard::done() {
  send(0);
  close(fd_);
  fd_ = -1;
  if (pid_ > 0) waitpid(pid_, nullptr, 0);
  pid_ = -1;
}

}  // namespace mca::tool
