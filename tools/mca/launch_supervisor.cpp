// The supervisor of `mca launch` (launch_supervisor.h).
#include "launch_supervisor.h"

#include "launch_guard.h"
#include "process_tree.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace mca::tool {
namespace {

constexpr size_t kMaxLine = 64 * 1024;  // a longer line is passed on in pieces of this size
constexpr Duration kMaxBackoff = std::chrono::seconds(60);

const char* signal_text(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGKILL: return "SIGKILL";
    case SIGHUP: return "SIGHUP";
    case SIGQUIT: return "SIGQUIT";
    case SIGUSR1: return "SIGUSR1";
    case SIGUSR2: return "SIGUSR2";
    case SIGTSTP: return "SIGTSTP";
    case SIGCONT: return "SIGCONT";
    default: return strsignal(sig);
  }
}

// write() all of `s`, across partial writes and EINTR; a closed reader is not our problem.
void write_all(int fd, const std::string& s) {
  size_t done = 0;
  while (done < s.size()) {
    ssize_t n = ::write(fd, s.data() + done, s.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    done += size_t(n);
  }
}

// One pipe of a child: bytes in, whole lines out, each with the prefix, in one write().
struct Stream {
  int fd = -1;
  int to = 1;  // our stdout or stderr
  std::string pending;
};

struct Child {
  explicit Child(const LaunchPart* s) : spec(s) {}
  const LaunchPart* spec;
  pid_t pid = -1;
  enum class State { kWaiting, kRunning, kRespawnPending, kDone } state = State::kWaiting;
  Stream out, err;
  bool ready = false;
  int restarts = 0;
  TimePoint respawn_at{0};
  int code = 0;  // exit code of the last run: 128 + signal when killed
};

class Supervisor {
 public:
  Supervisor(const LaunchFile& lf, std::vector<std::string> extra, Duration grace)
      : lf_(lf), extra_(std::move(extra)), grace_(grace) {
    for (const auto& p : lf_.parts) children_.emplace_back(&p);
  }

  // Whatever ends the supervisor early (an exception) leaves no part behind.
  ~Supervisor() {
    for (auto& c : children_)
      if (c.state == Child::State::kRunning) {
        ::kill(-c.pid, SIGKILL);
        waitpid(c.pid, nullptr, 0);
      }
    for (const auto& p : descendants(getpid(), guard_ ? guard_->pid() : 0)) ::kill(p.pid, SIGKILL);
    if (sfd_ >= 0) close(sfd_);
  }
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  int run() {
    sigset_t set;
    sigemptyset(&set);
    for (int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGTSTP, SIGCONT, SIGCHLD}) sigaddset(&set, s);
    sigprocmask(SIG_BLOCK, &set, nullptr);
    sfd_ = signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK);
    if (sfd_ < 0) throw std::runtime_error(std::string("signalfd: ") + strerror(errno));
    // A process a part leaves behind outside its group (a daemon, a double fork) is
    // re-parented to the launcher, not to init: found and ended when the launcher ends.
    prctl(PR_SET_CHILD_SUBREAPER, 1);
    guard_ = std::make_unique<LaunchGuard>();  // ends the parts' groups should the launcher be killed
    signal(SIGPIPE, SIG_IGN);  // a closed stdout of ours must not kill the supervisor (children get SIG_DFL back)
    start_ready();
    while (!finished()) {
      std::vector<pollfd> fds{{sfd_, POLLIN, 0}};
      std::vector<Stream*> streams;
      for (auto& c : children_)
        for (Stream* s : {&c.out, &c.err})
          if (s->fd >= 0) {
            fds.push_back({s->fd, POLLIN, 0});
            streams.push_back(s);
          }
      int r = poll(fds.data(), fds.size(), timeout_ms());
      if (r < 0 && errno != EINTR) throw std::runtime_error(std::string("poll: ") + strerror(errno));
      for (size_t i = 1; r > 0 && i < fds.size(); ++i)
        if (fds[i].revents) pump(child_of(streams[i - 1]), *streams[i - 1]);
      if (r > 0 && fds[0].revents) signals();
      timers();
    }
    guard_->done();
    sweep();
    if (first_failure_) {
      say("exit code " + std::to_string(first_failure_) + ", of the first part that failed: " + failed_name_);
      return first_failure_;
    }
    if (!ended_name_.empty()) {
      say("exit code " + std::to_string(ended_code_) + ", of the required part that ended: " + ended_name_ +
          (children_.size() > 1 ? "; the others were stopped" : ""));
      return ended_code_;
    }
    say("every part ended; exit code 0");
    return 0;
  }

 private:
  void say(const std::string& what) { write_all(2, "mca launch: " + what + "\n"); }

  Child& child_of(const Stream* s) {
    for (auto& c : children_)
      if (&c.out == s || &c.err == s) return c;
    throw std::logic_error("stream of no child");
  }

  bool finished() const {
    for (const auto& c : children_)
      if (c.state == Child::State::kRunning || c.state == Child::State::kRespawnPending) return false;
    return true;
  }

  int timeout_ms() const {
    TimePoint next{INT64_MAX};
    if (stage_ > 0 && stage_ < 3) next = std::min(next, escalate_at_);
    for (const auto& c : children_)
      if (c.state == Child::State::kRespawnPending) next = std::min(next, c.respawn_at);
    if (next.count() == INT64_MAX) return -1;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(next - monotonic_now()).count() + 1;
    return int(std::clamp<long long>(left, 0, 60000));
  }

  // Starts every waiting part whose `after` parts are ready (none while stopping).
  void start_ready() {
    bool again = true;
    while (again && stage_ == 0) {
      again = false;
      for (auto& c : children_) {
        if (c.state != Child::State::kWaiting) continue;
        bool go = true;
        for (size_t d : c.spec->after) go &= children_[d].ready;
        if (!go) continue;
        spawn(c);
        again |= c.ready;
      }
    }
  }

  void spawn(Child& c) {
    std::vector<std::string> argv = c.spec->argv;
    argv.insert(argv.end(), extra_.begin(), extra_.end());
    int out[2], err[2];
    if (pipe2(out, O_CLOEXEC) != 0 || pipe2(err, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + strerror(errno));
    std::vector<char*> a;
    for (auto& s : argv) a.push_back(&s[0]);
    a.push_back(nullptr);
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error(std::string("fork: ") + strerror(errno));
    if (pid == 0) {
      setpgid(0, 0);
      prctl(PR_SET_PDEATHSIG, SIGTERM);  // the launcher killed with -9: its parts do not live on
      if (getppid() != parent) _exit(1);
      int devnull = open("/dev/null", O_RDONLY);
      dup2(devnull, 0);
      dup2(out[1], 1);
      dup2(err[1], 2);
      signal(SIGPIPE, SIG_DFL);
      sigset_t none;
      sigemptyset(&none);
      sigprocmask(SIG_SETMASK, &none, nullptr);
      if (c.spec->use_path)
        execvp(a[0], a.data());
      else
        execv(a[0], a.data());
      const std::string msg = "mca launch: cannot run '" + argv[0] + "': " + strerror(errno) + "\n";
      write_all(2, msg);
      _exit(127);
    }
    setpgid(pid, pid);  // also here: no race with a first signal
    guard_->started(pid);
    close(out[1]);
    close(err[1]);
    fcntl(out[0], F_SETFL, O_NONBLOCK);
    fcntl(err[0], F_SETFL, O_NONBLOCK);
    c.pid = pid;
    c.out = Stream{out[0], 1, {}};
    c.err = Stream{err[0], 2, {}};
    c.state = Child::State::kRunning;
    c.ready = c.spec->ready.empty();
    say("started " + c.spec->name + " (pid " + std::to_string(pid) + "): " + command_line(argv));
  }

  // Reads what the pipe has; passes on the whole lines.
  void pump(Child& c, Stream& s) {
    char buf[65536];
    for (;;) {
      ssize_t n = read(s.fd, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n > 0) {
        s.pending.append(buf, size_t(n));
        lines(c, s, false);
        continue;
      }
      if (n == 0 || errno != EAGAIN) {  // end of file (or a broken pipe): the rest, then close
        lines(c, s, true);
        close(s.fd);
        s.fd = -1;
      }
      return;
    }
  }
  void lines(Child& c, Stream& s, bool eof) {
    const std::string prefix = "[" + c.spec->name + "] ";
    size_t from = 0;
    for (;;) {
      const size_t nl = s.pending.find('\n', from);
      size_t end, next;
      if (nl != std::string::npos) {
        end = nl, next = nl + 1;
      } else if (s.pending.size() - from >= kMaxLine || (eof && from < s.pending.size())) {
        end = std::min(s.pending.size(), from + kMaxLine), next = end;
      } else {
        break;
      }
      const std::string line = s.pending.substr(from, end - from);
      write_all(s.to, prefix + line + "\n");
      from = next;
      if (!c.ready && line.find(c.spec->ready) != std::string::npos) {
        c.ready = true;
        start_ready();
      }
    }
    s.pending.erase(0, from);
  }
  // The rest of a pipe when its part has ended (a process it left behind may hold it open).
  void finish(Child& c) {
    for (Stream* s : {&c.out, &c.err}) {
      if (s->fd < 0) continue;
      pump(c, *s);
      if (s->fd < 0) continue;
      lines(c, *s, true);
      close(s->fd);
      s->fd = -1;
    }
  }

  void signals() {
    signalfd_siginfo si;
    while (read(sfd_, &si, sizeof si) == ssize_t(sizeof si)) {
      const int sig = int(si.ssi_signo);
      if (sig == SIGCHLD) {
        reap();
      } else if (sig == SIGTSTP || sig == SIGCONT) {
        forward(sig);
      } else if (stage_ == 0) {
        say(std::string(signal_text(sig)) + ": stopping every part");
        stop_all();
      } else {
        say(std::string(signal_text(sig)) + " again: escalating");
        escalate();
      }
    }
  }

  void reap() {
    int st = 0;
    pid_t pid;
    while ((pid = waitpid(-1, &st, WNOHANG)) > 0) {
      auto it = std::find_if(children_.begin(), children_.end(), [&](const Child& c) { return c.pid == pid && c.state == Child::State::kRunning; });
      if (it == children_.end()) continue;
      Child& c = *it;
      end_group(c);
      finish(c);  // what it wrote before it ended is in the pipes now
      c.code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      c.pid = -1;
      std::string how = WIFEXITED(st) ? "exit code " + std::to_string(c.code)
                                      : std::string("killed by ") + signal_text(WTERMSIG(st)) + " (" + std::to_string(c.code) + ")";
      if (stage_ == 0 && c.spec->respawn && c.restarts < c.spec->respawn_limit) {
        Duration delay = c.spec->respawn_delay * (1LL << std::min(c.restarts, 20));
        delay = std::min(delay, std::max(kMaxBackoff, c.spec->respawn_delay));
        c.restarts++;
        c.state = Child::State::kRespawnPending;
        c.respawn_at = monotonic_now() + delay;
        say(c.spec->name + " ended (" + how + "); respawn " + std::to_string(c.restarts) + " of " +
            std::to_string(c.spec->respawn_limit) + " in " + format_duration(delay));
        continue;
      }
      c.state = Child::State::kDone;
      if (stage_ == 0 && c.spec->required && first_failure_ == 0) {
        ended_name_ = c.spec->name + " (" + how + ")";  // the cause of the stop; what the stop ends is no failure
        ended_code_ = c.code;
      }
      if (c.code != 0 && first_failure_ == 0 && (stage_ == 0 || ended_name_.empty())) {
        first_failure_ = c.code;
        failed_name_ = c.spec->name + " (" + how + ")";
      }
      say(c.spec->name + " ended (" + how + ")");
      if (stage_ == 0 && c.spec->required) {
        stop_all();
      } else if (stage_ == 0) {
        never_started(c);
      }
    }
  }

  // Parts waiting for `c` to be ready will not start when it ended before.
  void never_started(const Child& ended) {
    const size_t idx = size_t(&ended - children_.data());
    for (auto& c : children_) {
      if (c.state != Child::State::kWaiting || ended.ready) continue;
      if (std::find(c.spec->after.begin(), c.spec->after.end(), idx) == c.spec->after.end()) continue;
      c.state = Child::State::kDone;
      say(c.spec->name + " not started: " + ended.spec->name + " ended before it was ready");
      never_started(c);
    }
  }

  // What a part left behind in its process group when it ended is ended with it.
  void end_group(const Child& c) {
    const auto left = group_members(c.pid);
    if (!left.empty()) ::kill(-c.pid, SIGKILL);
    guard_->ended(c.pid);
    if (left.empty()) return;
    say("killed what " + c.spec->name + " left behind in its process group: " + describe(left));
  }
  // At the end: every process still below the launcher (escaped from its part's group).
  void sweep() {
    const auto left = descendants(getpid(), guard_ ? guard_->pid() : 0);
    if (left.empty()) return;
    for (const auto& p : left) ::kill(p.pid, SIGKILL);
    say("killed " + std::to_string(left.size()) + " process" + (left.size() == 1 ? "" : "es") +
        " the parts left behind outside their groups: " + describe(left));
    const TimePoint end = monotonic_now() + std::chrono::seconds(5);  // an unkillable one is not waited for
    while (monotonic_now() < end) {
      const pid_t r = waitpid(-1, nullptr, WNOHANG);
      if (r < 0) break;  // no child left
      if (r == 0) {
        pollfd p{sfd_, POLLIN, 0};  // SIGCHLD
        poll(&p, 1, 50);
        signalfd_siginfo si;
        while (read(sfd_, &si, sizeof si) == ssize_t(sizeof si)) {
        }
      }
    }
  }
  // Ctrl-Z: the parts stop with the launcher; fg/bg: they go on with it.
  void forward(int sig) {
    for (auto& c : children_)
      if (c.state == Child::State::kRunning) ::kill(-c.pid, sig);
    if (sig == SIGTSTP) raise(SIGSTOP);
  }

  void stop_all() {
    stage_ = 1;
    for (auto& c : children_)
      if (c.state == Child::State::kRespawnPending || c.state == Child::State::kWaiting) c.state = Child::State::kDone;
    signal_running(SIGINT);
  }
  void escalate() {
    stage_ = std::min(stage_ + 1, 3);
    signal_running(stage_ == 2 ? SIGTERM : SIGKILL);
  }
  void signal_running(int sig) {
    std::string who;
    for (auto& c : children_)
      if (c.state == Child::State::kRunning) {
        ::kill(-c.pid, sig);
        who += (who.empty() ? "" : ", ") + c.spec->name;
      }
    escalate_at_ = monotonic_now() + grace_;
    if (!who.empty())
      say(std::string(signal_text(sig)) + " to " + who +
          (sig == SIGKILL ? std::string() : " (" + std::string(sig == SIGINT ? "SIGTERM" : "SIGKILL") + " after " + format_duration(grace_) + ")"));
  }

  void timers() {
    const TimePoint now = monotonic_now();
    if (stage_ > 0 && stage_ < 3 && now >= escalate_at_) {
      say("grace period of " + format_duration(grace_) + " over");
      escalate();
    }
    for (auto& c : children_)
      if (c.state == Child::State::kRespawnPending && now >= c.respawn_at) spawn(c);
  }

  const LaunchFile& lf_;
  std::vector<std::string> extra_;
  Duration grace_;
  std::vector<Child> children_;
  std::unique_ptr<LaunchGuard> guard_;
  int sfd_ = -1;
  int stage_ = 0;  // 0 running, 1 SIGINT sent, 2 SIGTERM sent, 3 SIGKILL sent
  TimePoint escalate_at_{0};
  int first_failure_ = 0;
  std::string failed_name_;
  std::string ended_name_;  // the required part whose end stopped the others, and its code
  int ended_code_ = 0;
};

}  // namespace

int supervise(const LaunchFile& lf, const std::vector<std::string>& extra, Duration grace) { return Supervisor(lf, extra, grace).run(); }

}  // namespace mca::tool
