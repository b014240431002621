// A child process for the two-process tests: its own process group (stopped as a group),
// stdout and stderr read line by line with deadlines, so that a test waits for a signal (a
// line) and never sleeps for a fixed time.
#pragma once
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

namespace mca::test {

class Child {
 public:
  // Starts argv[0] with `env` ("K=V") added to the environment, in the source folder.
  Child(const std::vector<std::string>& argv, const std::vector<std::string>& env = {}) {
    int out[2], err[2];
    if (pipe(out) != 0 || pipe(err) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      setpgid(0, 0);
      dup2(out[1], 1);
      dup2(err[1], 2);
      close(out[0]), close(out[1]), close(err[0]), close(err[1]);
      if (chdir(MCA_SOURCE_DIR) != 0) _exit(126);
      for (const auto& e : env) putenv(strdup(e.c_str()));
      // stop signals unblocked (the test runner's mask is inherited)
      sigset_t none;
      sigemptyset(&none);
      sigprocmask(SIG_SETMASK, &none, nullptr);
      std::vector<char*> a;
      for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
      a.push_back(nullptr);
      execv(a[0], a.data());
      _exit(127);
    }
    setpgid(pid_, pid_);  // also from here: no race with the first kill
    close(out[1]);
    close(err[1]);
    out_fd_ = out[0];
    err_fd_ = err[0];
  }
  ~Child() {
    kill_group(SIGKILL);
    wait();
    if (out_fd_ >= 0) close(out_fd_);
    if (err_fd_ >= 0) close(err_fd_);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  void kill_group(int sig) {
    if (pid_ > 0 && !exited_) ::kill(-pid_, sig);
  }
  // Waits for the exit (reading the pipes meanwhile); the exit code, 128 + signal when killed.
  int wait(std::chrono::milliseconds timeout = std::chrono::milliseconds(20000)) {
    if (pid_ <= 0) return -1;
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!exited_) {
      int st = 0;
      pid_t r = waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        exited_ = true;
        code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        break;
      }
      if (std::chrono::steady_clock::now() > end) {
        kill_group(SIGKILL);
        end_kill_ = true;
      }
      pump(20);
    }
    while (pump(0)) {
    }
    return code_;
  }
  // Reads until a line of stderr (or stdout) contains `text`; false at the timeout or EOF.
  // Each wait looks after the previous match; `from_start`: anywhere (lines of two writers
  // come in any order).
  bool wait_for(const std::string& text, std::chrono::milliseconds timeout, bool on_stdout = false, bool from_start = false) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    const std::string& buf = on_stdout ? out_ : err_;
    size_t anywhere = 0;
    size_t& from = from_start ? anywhere : on_stdout ? out_seen_ : err_seen_;
    for (;;) {
      size_t at = buf.find(text, from);
      if (at != std::string::npos) {
        from = at + text.size();
        return true;
      }
      auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now()).count();
      if (left <= 0) return false;
      if (!pump(int(std::min<long long>(left, 50))) && exited_now()) return buf.find(text, from) != std::string::npos;
    }
  }
  const std::string& out() const { return out_; }
  const std::string& err() const { return err_; }

 private:
  bool exited_now() {
    if (exited_) return true;
    int st = 0;
    if (waitpid(pid_, &st, WNOHANG) == pid_) {
      exited_ = true;
      code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    }
    return exited_;
  }
  // Reads what is there (waiting up to ms); true if anything was read.
  bool pump(int ms) {
    pollfd p[2] = {{out_fd_, POLLIN, 0}, {err_fd_, POLLIN, 0}};
    if (poll(p, 2, ms) <= 0) return false;
    bool any = false;
    char b[4096];
    if (p[0].revents & (POLLIN | POLLHUP)) {
      ssize_t n = read(out_fd_, b, sizeof b);
      if (n > 0) out_.append(b, size_t(n)), any = true;
    }
    if (p[1].revents & (POLLIN | POLLHUP)) {
      ssize_t n = read(err_fd_, b, sizeof b);
      if (n > 0) err_.append(b, size_t(n)), any = true;
    }
    return any;
  }
  pid_t pid_ = -1;
  int out_fd_ = -1, err_fd_ = -1;
  bool exited_ = false, end_kill_ = false;
  int code_ = -1;
  std::string out_, err_;
  size_t out_seen_ = 0, err_seen_ = 0;
};

}  // namespace mca::test
