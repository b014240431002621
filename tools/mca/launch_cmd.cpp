// mca launch FILE [-- ARGS]: a supervisor for several parts (issue #14), in the manner of
// `ros2 launch`: each part of a launch file runs as a child process in a process group of its
// own (`mca run CONFIG ARGS` from this very binary, or any command), its lines prefixed with
// `[name] `; when a required part ends the others are stopped (SIGINT, after the grace period
// SIGTERM, then SIGKILL); SIGINT/SIGTERM/SIGHUP to the launcher are forwarded to every part.
// One poll loop over the children's pipes and a signalfd (SIGCHLD and the stop signals); every
// wait has a deadline, none is a fixed sleep.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <boost/program_options.hpp>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>

#include "commands.h"
#include "mca/error.h"
#include "mca/paths.h"
#include "mca/time.h"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace mca::tool {
namespace {

using namespace std::chrono_literals;

constexpr size_t kMaxParts = 64;
constexpr std::uintmax_t kMaxLaunchFileBytes = 1u << 20;
constexpr size_t kMaxLine = 64 * 1024;  // a longer line is passed on in pieces of this size
constexpr Duration kMaxBackoff = std::chrono::seconds(60);

struct LaunchPart {
  std::string name;
  std::vector<std::string> argv;  // program and its arguments, before the command line's extra ones
  bool use_path = false;          // exec: a program name without '/' is looked up in PATH
  bool required = true;
  bool respawn = false;
  int respawn_limit = 3;
  Duration respawn_delay = 1s;
  std::string ready;              // a line containing this marks the part ready ("" = ready when started)
  std::vector<size_t> after;      // parts that must be ready before this one starts
};

struct LaunchFile {
  std::string file;
  std::vector<std::pair<std::string, std::string>> env;  // defaults: the caller's environment wins
  Duration grace = 5s;
  std::vector<LaunchPart> parts;
};

// Reads and checks a launch file; every error a ConfigError at file:line:column.
class LaunchLoader {
 public:
  LaunchLoader(std::string file, std::string self) : file_(std::move(file)), self_(std::move(self)) {
    dir_ = resolve_relative(directory_of(file_), "");
  }

  LaunchFile load() {
    YAML::Node root = parse(read());
    LaunchFile lf;
    lf.file = file_;
    if (root.IsNull()) throw ConfigError(SourceLocation{file_, 1, 1}, "the file is empty; expected 'launch:' with 'parts:'");
    keys(root, {"launch"}, "a launch file", "the top level of a launch file");
    YAML::Node l = root["launch"];
    if (!l) throw ConfigError(at(root), "a launch file needs 'launch:' (with 'parts:')");
    keys(l, {"env", "grace", "parts"}, "'launch'", "'launch'");
    if (YAML::Node g = l["grace"]) lf.grace = duration(g, "'grace'");
    if (YAML::Node e = l["env"]) {
      keys(e, {}, "", "'env'");
      static const std::regex kName("[A-Za-z_][A-Za-z0-9_]*");
      for (auto it = e.begin(); it != e.end(); ++it) {
        const std::string k = it->first.Scalar();
        if (!std::regex_match(k, kName))
          throw ConfigError(at(it->first), "'" + k + "' is not an environment variable name (letters, digits, '_')");
        lf.env.emplace_back(k, expand(it->second, "the value of " + k));
      }
    }
    YAML::Node ps = l["parts"];
    if (!ps) throw ConfigError(at(l), "'launch' needs 'parts:', a list of {name, config | exec, ...}");
    if (!ps.IsSequence() || ps.size() == 0)
      throw ConfigError(at(ps), "'parts' must be a list of {name, config | exec, ...}, got " + kind(ps));
    if (ps.size() > kMaxParts) throw ConfigError(at(ps), "more than " + std::to_string(kMaxParts) + " parts");
    std::map<std::string, std::pair<size_t, int>> names;  // name -> index, line
    for (const auto& p : ps) lf.parts.push_back(part(p, names));
    return lf;
  }

 private:
  SourceLocation at(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    return m.line < 0 ? SourceLocation{file_, 0, 0} : SourceLocation{file_, m.line + 1, m.column + 1};
  }
  static std::string kind(const YAML::Node& n) {
    if (n.IsMap()) return "a mapping";
    if (n.IsSequence()) return "a list";
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    return "nothing";
  }

  std::string read() const {
    const SourceLocation here{file_, 0, 0};
    std::error_code ec;
    if (!fs::exists(file_, ec)) throw ConfigError(here, "launch file '" + file_ + "' does not exist");
    if (!fs::is_regular_file(file_, ec)) throw ConfigError(here, "launch file '" + file_ + "' is not a regular file");
    if (fs::file_size(file_, ec) > kMaxLaunchFileBytes)
      throw ConfigError(here, "launch file '" + file_ + "' is larger than 1 MiB; a launch file is far smaller");
    std::ifstream in(file_, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    if (!in) throw ConfigError(here, "cannot read launch file '" + file_ + "'");
    return text.str();
  }
  YAML::Node parse(const std::string& text) const {
    try {
      return YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw ConfigError(SourceLocation{file_, e.mark.line + 1, e.mark.column + 1}, "YAML syntax error: " + e.msg);
    }
  }

  // `n` must be a mapping whose keys are single values, each once; with `known` non-empty,
  // each one of `known`.
  void keys(const YAML::Node& n, const std::vector<std::string>& known, const std::string& context, const std::string& what) const {
    if (!n.IsMap()) throw ConfigError(at(n), what + " must be a mapping (key: value), got " + kind(n));
    std::map<std::string, int> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (!it->first.IsScalar()) throw ConfigError(at(it->first), "a key must be a single value, not " + kind(it->first));
      const std::string k = it->first.Scalar();
      auto ins = seen.emplace(k, at(it->first).line);
      if (!ins.second)
        throw ConfigError(at(it->first), "duplicate key '" + k + "' (first at line " + std::to_string(ins.first->second) +
                                              "); a key may appear once in a mapping");
      if (!known.empty() && std::find(known.begin(), known.end(), k) == known.end())
        throw ConfigError(at(it->first), unknown_message("key", k, " in " + context, join(known)));
    }
  }

  std::string scalar(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) throw ConfigError(at(n), what + " must be a single value, got " + kind(n));
    return n.Scalar();
  }
  // A value with ${dir} (the launch file's folder) replaced; any other ${...} is an error.
  std::string expand(const YAML::Node& n, const std::string& what) const {
    std::string s = scalar(n, what), out;
    for (size_t i = 0; i < s.size(); ++i) {
      if (s.compare(i, 2, "${") != 0) {
        out += s[i];
        continue;
      }
      const size_t end = s.find('}', i);
      const std::string var = s.substr(i, end == std::string::npos ? std::string::npos : end - i + 1);
      if (var != "${dir}") throw ConfigError(at(n), unknown_message("variable", var, " in " + what, "${dir} (the launch file's folder)"));
      out += dir_;
      i = end;
    }
    return out;
  }
  bool boolean(const YAML::Node& n, const std::string& what) const {
    const std::string s = scalar(n, what);
    if (s == "true") return true;
    if (s == "false") return false;
    throw ConfigError(at(n), what + " must be true or false, got '" + s + "'");
  }
  Duration duration(const YAML::Node& n, const std::string& what) const {
    const std::string s = scalar(n, what);
    Duration d;
    try {
      d = parse_duration(s);
    } catch (const std::exception& e) {
      throw ConfigError(at(n), "bad duration " + what + " '" + s + "': " + e.what());
    }
    if (d < Duration(0) || d > std::chrono::hours(1))
      throw ConfigError(at(n), what + " '" + s + "' is out of range (0 to 1 h)");
    return d;
  }
  std::vector<std::string> list(const YAML::Node& n, const std::string& what) const {
    if (!n.IsSequence()) throw ConfigError(at(n), what + " must be a list, e.g. [--duration, 6s], got " + kind(n));
    std::vector<std::string> out;
    for (const auto& i : n) out.push_back(expand(i, "an item of " + what));
    return out;
  }
  // An existing file named in the launch file, as an absolute path.
  std::string existing(const YAML::Node& n, const std::string& path, const std::string& what) const {
    const std::string abs = resolve_relative(path, dir_);
    std::error_code ec;
    if (!fs::exists(abs, ec)) throw ConfigError(at(n), what + " '" + abs + "' does not exist");
    if (fs::is_directory(abs, ec)) throw ConfigError(at(n), what + " '" + abs + "' is a directory, not a file");
    return abs;
  }

  LaunchPart part(const YAML::Node& p, std::map<std::string, std::pair<size_t, int>>& names) const {
    const bool named = p.IsMap() && p["name"] && p["name"].IsScalar();
    keys(p, {"name", "config", "exec", "args", "required", "respawn", "respawn_limit", "respawn_delay", "ready", "after"},
         named ? "part '" + p["name"].Scalar() + "'" : "a part", "an item of 'parts'");
    LaunchPart lp;
    if (!p["name"]) throw ConfigError(at(p), "a part needs a 'name' (its lines are prefixed with [name])");
    lp.name = scalar(p["name"], "'name'");
    static const std::regex kPartName("[A-Za-z0-9_.-]+");
    if (!std::regex_match(lp.name, kPartName))
      throw ConfigError(at(p["name"]), "part name '" + lp.name + "' must be letters, digits, '_', '-' or '.'");
    auto dup = names.find(lp.name);
    if (dup != names.end())
      throw ConfigError(at(p["name"]), "duplicate part name '" + lp.name + "' (first at line " + std::to_string(dup->second.second) + ")");
    const std::string ctx = "part '" + lp.name + "'";
    if (p["config"] && p["exec"]) throw ConfigError(at(p["exec"]), ctx + ": 'config' and 'exec' exclude each other; give one");
    if (YAML::Node c = p["config"]) {
      lp.argv = {self_, "run", existing(c, expand(c, "'config'"), "config file of " + ctx)};
      lp.ready = "mca: running";
    } else if (YAML::Node e = p["exec"]) {
      lp.argv = list(e, "'exec' of " + ctx);
      if (lp.argv.empty()) throw ConfigError(at(e), "'exec' of " + ctx + " is empty; expected [program, args...]");
      if (lp.argv[0].find('/') == std::string::npos)
        lp.use_path = true;
      else
        lp.argv[0] = existing(e, lp.argv[0], "program of " + ctx);
    } else {
      throw ConfigError(at(p), ctx + " needs 'config' (a part config, run as `mca run CONFIG`) or 'exec' ([program, args...])");
    }
    if (YAML::Node a = p["args"]) {
      auto args = list(a, "'args' of " + ctx);
      lp.argv.insert(lp.argv.end(), args.begin(), args.end());
    }
    if (YAML::Node n = p["required"]) lp.required = boolean(n, "'required' of " + ctx);
    if (YAML::Node n = p["respawn"]) lp.respawn = boolean(n, "'respawn' of " + ctx);
    if (YAML::Node n = p["respawn_limit"]) {
      const std::string s = scalar(n, "'respawn_limit'");
      if (s.empty() || s.size() > 4 || s.find_first_not_of("0123456789") != std::string::npos || std::stoi(s) > 1000)
        throw ConfigError(at(n), "'respawn_limit' of " + ctx + " must be a whole number from 0 to 1000, got '" + s + "'");
      lp.respawn_limit = std::stoi(s);
    }
    if (YAML::Node n = p["respawn_delay"]) lp.respawn_delay = duration(n, "'respawn_delay' of " + ctx);
    if ((p["respawn_limit"] || p["respawn_delay"]) && !lp.respawn)
      throw ConfigError(at(p["respawn_limit"] ? p["respawn_limit"] : p["respawn_delay"]),
                        ctx + ": 'respawn_limit' and 'respawn_delay' need 'respawn: true'");
    if (YAML::Node n = p["ready"]) lp.ready = scalar(n, "'ready' of " + ctx);
    if (YAML::Node a = p["after"]) {
      if (!a.IsSequence()) throw ConfigError(at(a), "'after' of " + ctx + " must be a list of part names, e.g. [hand], got " + kind(a));
      for (const auto& i : a) {
        const std::string dep = scalar(i, "an item of 'after' of " + ctx);
        auto d = names.find(dep);
        if (d == names.end()) {
          std::vector<std::string> earlier;
          for (const auto& kv : names) earlier.push_back(kv.first);
          throw ConfigError(at(i), unknown_message("part", dep, " in 'after' of " + ctx + " (a part listed before it)", join(earlier)));
        }
        lp.after.push_back(d->second.first);
      }
    }
    names.emplace(lp.name, std::make_pair(names.size(), at(p["name"]).line));
    return lp;
  }

  std::string file_, self_, dir_;
};

// A word as a POSIX shell reads it back (for --dry-run and the start lines).
std::string quoted(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-./=:,+@%") == std::string::npos)
    return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
std::string command_line(const std::vector<std::string>& argv) {
  std::string out;
  for (const auto& a : argv) out += (out.empty() ? "" : " ") + quoted(a);
  return out;
}

const char* signal_text(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGKILL: return "SIGKILL";
    case SIGHUP: return "SIGHUP";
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
    if (sfd_ >= 0) close(sfd_);
  }
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  int run() {
    sigset_t set;
    sigemptyset(&set);
    for (int s : {SIGINT, SIGTERM, SIGHUP, SIGCHLD}) sigaddset(&set, s);
    sigprocmask(SIG_BLOCK, &set, nullptr);
    sfd_ = signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK);
    if (sfd_ < 0) throw std::runtime_error(std::string("signalfd: ") + strerror(errno));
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
    say(first_failure_ ? "exit code " + std::to_string(first_failure_) + ", of the first part that failed: " + failed_name_
                       : std::string("every part ended; exit code 0"));
    return first_failure_;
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
      if (c.code != 0 && first_failure_ == 0) {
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
  int sfd_ = -1;
  int stage_ = 0;  // 0 running, 1 SIGINT sent, 2 SIGTERM sent, 3 SIGKILL sent
  TimePoint escalate_at_{0};
  int first_failure_ = 0;
  std::string failed_name_;
};

// The environment of the parts: the file's env: where the caller has not set the variable.
void apply_env(const LaunchFile& lf, bool dry_run) {
  for (const auto& kv : lf.env) {
    const char* have = getenv(kv.first.c_str());
    if (dry_run)
      std::cout << (have ? "# " + kv.first + " from the environment (wins over the launch file's " + quoted(kv.second) + "):\n" +
                               kv.first + "=" + quoted(have)
                         : kv.first + "=" + quoted(kv.second))
                << "\n";
    else if (!have)
      setenv(kv.first.c_str(), kv.second.c_str(), 0);
  }
}

const char* kHelp =
    "Usage: mca launch FILE [--dry-run] [--grace DURATION] [-- ARGS...]\n"
    "Starts the parts of a launch file, each in a process group of its own, prefixes their lines\n"
    "with [name], watches them and stops them together:\n"
    "  - when a required part ends (every part is required unless it says required: false), the\n"
    "    others get SIGINT, after the grace period SIGTERM, after another SIGKILL;\n"
    "  - SIGINT (Ctrl-C), SIGTERM or SIGHUP to mca launch are passed to every part; a second one\n"
    "    escalates at once;\n"
    "  - a part with respawn: true is started again when it ends (respawn_limit times, the delay\n"
    "    doubling from respawn_delay, at most 60 s).\n"
    "ARGS after -- go to every part, after its own args, e.g. -- --duration 6s --domain 7.\n"
    "Exit code: the first part's that failed for good (128 + signal when killed), else 0;\n"
    "1 for an error in the launch file, 2 for a bad command line.\n\n"
    "A launch file (paths relative to its folder; ${dir} is that folder):\n"
    "  launch:\n"
    "    env: {CYCLONEDDS_URI: \"file://${dir}/dds/loopback.xml\"}  # unless set in the environment\n"
    "    grace: 5s                          # SIGINT -> SIGTERM -> SIGKILL steps (default 5 s)\n"
    "    parts:\n"
    "      - {name: hand, config: hand_part.yaml}          # runs: mca run hand_part.yaml\n"
    "      - {name: vision, config: vision_part.yaml, args: [--set, vision.overlay.every_n=0],\n"
    "         after: [hand]}                # starts when hand says its ready line\n"
    "      - {name: logger, exec: [sh, -c, \"...\"], required: false, respawn: true,\n"
    "         respawn_limit: 3, respawn_delay: 1s}\n"
    "  A part's ready line (ready:) is 'mca: running' for config: parts; exec: parts are ready\n"
    "  when started unless they name one.\n\n";

}  // namespace

int launch_command(int argc, char** argv) {
  const std::string cmd = "mca launch";
  std::vector<std::string> extra;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--") {
      extra.assign(argv + i + 1, argv + argc);
      argc = i;
      break;
    }
  po::options_description opts("Options");
  std::string grace_text;
  opts.add_options()("help,h", "show this help")("dry-run", "print the environment and the commands, start nothing")(
      "grace", po::value(&grace_text), "time a part gets for each stop step (overrides the file's grace:), e.g. 2s");
  std::string file;
  po::variables_map vm;
  if (!parse_args(argc, argv, opts, "file", &file, vm, cmd)) return 2;
  if (vm.count("help")) {
    std::cout << kHelp << opts;
    return 0;
  }
  if (file.empty()) {
    std::cerr << cmd << ": no launch file given\n(see " << cmd << " --help)\n";
    return 2;
  }
  Duration grace{-1};
  if (vm.count("grace")) {
    try {
      grace = parse_duration(grace_text);
    } catch (const std::exception& e) {
      std::cerr << cmd << ": --grace: " << e.what() << "\n";
      return 2;
    }
  }
  return guarded(cmd, [&] {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw std::runtime_error("cannot find this program (/proc/self/exe): " + ec.message());
    LaunchFile lf = LaunchLoader(file, self.string()).load();
    if (grace >= Duration(0)) lf.grace = grace;
    if (vm.count("dry-run")) {
      apply_env(lf, true);
      for (const auto& p : lf.parts) {
        std::vector<std::string> a = p.argv;
        a.insert(a.end(), extra.begin(), extra.end());
        std::cout << "[" << p.name << "] " << command_line(a) << "\n";
      }
      return 0;
    }
    apply_env(lf, false);
    return Supervisor(lf, extra, lf.grace).run();
  });
}

}  // namespace mca::tool
