// A hostile-input campaign against `mca check`, `mca graph` and `mca modules`: several
// hundred generated bad configs (mutations of config/*.yaml and synthetic ones) and bad
// command lines. Each child runs under a memory limit (ulimit -v) and a timeout; every one
// must end with exit 1 (config error) or 2 (usage error) and a located message - never a
// crash, an abort, a hang or an exhausted machine. Mutations that may happen to leave a
// valid config (truncations, replaced numbers) may also exit 0, but only with "OK".
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "cli_support.h"

namespace fs = std::filesystem;

namespace {

const std::string kMca = MCA_TOOL;
constexpr int kTimeoutSeconds = 20 * mca::test::kSlowdown;
constexpr long kMemoryKiB = 3L << 20;  // 3 GiB of address space (OpenCV and TBB reserve some)

struct Case {
  std::string name;
  std::string args;      // the command line after `mca`
  bool must_fail = true;  // false: exit 0 with "OK" is also accepted
  std::string located;   // the message must contain this (default: a temp-dir file with a line)
};

std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::string line;
  std::istringstream in(text);
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

std::string join_lines(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

std::string quote(const std::string& s) { return "'" + s + "'"; }

class Campaign {
 public:
  Campaign() {
    dir_ = fs::temp_directory_path() / ("mca_hostile_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    // A copy of config/: mutated files sit next to the calibration, scene and frame files
    // they name, so that only the mutation is wrong.
    fs::copy(fs::path(MCA_SOURCE_DIR) / "config", dir_, fs::copy_options::recursive);
  }
  ~Campaign() { fs::remove_all(dir_); }

  const fs::path& dir() const { return dir_; }
  std::vector<Case>& cases() { return cases_; }

  // A config file in the temp dir checked by `mca check` (and every 3rd by `mca graph`).
  void add_file(const std::string& name, const std::string& text, bool must_fail = true) {
    const fs::path p = dir_ / ("m_" + std::to_string(cases_.size()) + ".yaml");
    write(p, text);
    const char* cmd = cases_.size() % 3 == 2 ? "graph " : "check ";
    cases_.push_back(Case{name, cmd + quote(p.string()), must_fail, ""});
  }

  // `cheap`: only mutations the loader rejects before any module is configured (the vision
  // configs render a scene in configure(), seconds each): unknown keys, duplicates, type swaps.
  void mutate(const std::string& base, bool cheap = false) {
    const std::string text = read(dir_ / base);
    const auto lines = lines_of(text);
    const std::regex key_line(R"(^(\s*)([A-Za-z_][\w.]*):(\s+(.*))?$)");
    const std::regex edge_line(R"re(^(\s*)- +"?([^"#]*->[^"#]*?)"?\s*(#.*)?$)re");
    int unknown = 0, dup = 0, swap = 0, number = 0, edges = 0;
    for (size_t i = 0; i < lines.size(); ++i) {
      std::smatch m;
      if (std::regex_match(lines[i], m, key_line)) {
        const std::string indent = m[1], key = m[2], value = m[4];
        if (unknown < (cheap ? 9 : 7)) {  // an unknown key as a sibling: never valid anywhere
          auto l = lines;
          l.insert(l.begin() + long(i) + 1, indent + "zzz_unknown_key: 1");
          add_file(base + ": unknown key after line " + std::to_string(i + 1), join_lines(l));
          ++unknown;
        }
        if (dup < (cheap ? 9 : 7)) {  // the key twice in one mapping
          auto l = lines;
          l.insert(l.begin() + long(i) + 1, indent + key + ": 1");
          add_file(base + ": duplicate key '" + key + "'", join_lines(l));
          ++dup;
        }
        const std::string v = value.substr(0, value.find(" #"));
        if (!v.empty() && v[0] != '#' && swap < 8) {  // a type swap of an inline value
          for (const char* repl : {"[[]]", "{zzz: [1]}"}) {
            auto l = lines;
            l[i] = indent + key + ": " + repl;
            add_file(base + ": '" + key + "' swapped to " + repl, join_lines(l));
            ++swap;
          }
        }
      }
      // numbers inside values: huge, wrapped, not a number
      static const std::regex num(R"(\b\d+(\.\d+)?)");
      if (!cheap && number < 3 && std::regex_search(lines[i], m, num) && lines[i].find(':') != std::string::npos &&
          lines[i].find('#') != 0) {
        for (const char* repl : {"1e400", "nan"}) {
          auto l = lines;
          l[i] = m.prefix().str() + repl + m.suffix().str();
          add_file(base + ": number on line " + std::to_string(i + 1) + " -> " + repl, join_lines(l), false);
        }
        ++number;
      }
      if (!cheap && edges < 2 && std::regex_match(lines[i], m, edge_line)) {
        const std::string indent = m[1], e = m[2];
        const std::string from = e.substr(0, e.find("->"));
        for (const std::string& bad : {from + "-> ", from + "[99999999999999999999] -> " + e.substr(e.find("->") + 2),
                                       from + "-> " + from}) {
          auto l = lines;
          l[i] = indent + "- \"" + bad + "\"";
          add_file(base + ": bad edge '" + bad + "'", join_lines(l));
        }
        ++edges;
      }
    }
    if (cheap) return;
    for (int k = 1; k < 4; ++k)  // truncations: may be valid, must not crash
      add_file(base + ": truncated to " + std::to_string(k) + "/4", text.substr(0, text.size() * size_t(k) / 4), false);
    add_file(base + ": truncated in a flow mapping", text.substr(0, text.find('{') + 4));
  }

  void synthetic() {
    const std::string loops = "loops: {l: {period: 1ms}}\n";
    const std::string pid = "groups:\n  g:\n    modules:\n      a: {type: control.Pid}\n";
    for (int depth : {101, 150, 1000, 3000}) {
      add_file("flow nesting " + std::to_string(depth), loops + "x: " + std::string(size_t(depth), '[') + std::string(size_t(depth), ']') + "\n");
      std::string block = loops + "groups:\n";
      for (int i = 0; i < depth && i < 600; ++i) block += std::string(size_t(2 * i + 2), ' ') + "g" + std::to_string(i) + ":\n";
      add_file("block nesting " + std::to_string(depth), block);
    }
    for (int levels : {3, 5, 7, 9}) {  // aliases that multiply: "billion laughs"
      std::string y = loops + "a0: &a0 {type: control.Pid}\n";
      for (int i = 1; i <= levels; ++i) {
        y += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
        for (int k = 0; k < 10; ++k) y += std::string(k ? ", " : "") + "*a" + std::to_string(i - 1);
        y += "]\n";
      }
      add_file("alias expansion " + std::to_string(levels), y);
      // ... and as modules of a group: 10^levels modules from a few hundred bytes
      std::string g = loops + "groups:\n  g:\n    modules:\n";
      for (int k = 0; k < 10; ++k) g += "      m" + std::to_string(k) + ": &m" + std::to_string(k) + " {type: control.Pid}\n";
      g += "  h:\n    modules: &h0\n";
      for (int k = 0; k < 10; ++k) g += "      n" + std::to_string(k) + ": {type: control.Pid}\n";
      for (int i = 1; i <= levels; ++i) {
        g += "  h" + std::to_string(i) + ":\n    modules: &h" + std::to_string(i) + "\n";
        for (int k = 0; k < 10; ++k) g += "      s" + std::to_string(k) + ": {modules: *h" + std::to_string(i - 1) + "}\n";
      }
      add_file("aliased nested groups " + std::to_string(levels), g);
    }
    add_file("many modules", [&] {
      std::string y = loops + "groups:\n  g:\n    modules:\n";
      for (int i = 0; i < 10001; ++i) y += "      m" + std::to_string(i) + ": {type: control.Pid}\n";
      return y;
    }());
    add_file("huge interface", [&] {
      std::string y = loops + "groups:\n  g:\n    si: [";
      for (int i = 0; i < 10001; ++i) y += std::string(i ? "," : "") + "e" + std::to_string(i);
      return y + "]\n    modules: {}\n";
    }());
    add_file("second loops key", loops + pid + "loops: {m: {period: 2ms}}\n");
    add_file("duplicate in flow map", "loops: {l: {period: 1ms, period: 2ms}}\n" + pid);
    add_file("duplicate param", loops + "groups:\n  g:\n    modules:\n      a: {type: control.Pid, params: {kp: 1, kp: 2}}\n");
    add_file("second document", loops + pid + "---\nloops: {}\n");
    add_file("list as key", loops + pid + "[a, b]: 1\n");
    add_file("undefined alias", loops + "groups: *nothing\n");
    add_file("cr only, broken", "loops:\r  l: {period: 1ms}\rgroups:\r  g:\r    modules:\r      a: {type: control.Pdi}\r");
    add_file("nul bytes", loops + std::string("groups:\n  g\0:\n", 14) + "    modules: {}\n");
    add_file("invalid utf-8", loops + "groups:\n  \xff\xfe:\n    modules: {}\n");
    static const char kElf[] = "\x7f" "ELF\x02\x01\x01\0\0\0\0\x03\0>\0\x01\0\0\0\x10\x10@\0";  // an ELF header's start
    add_file("binary garbage", std::string(kElf, sizeof kElf - 1));
    add_file("tab indentation", "loops:\n\tl: {period: 1ms}\n");
    add_file("unterminated quote", "loops: {l: {period: \"1ms}}\n");
    add_file("empty", "");
    add_file("only a comment", "# nothing\n");
    add_file("a list at the top", "- loops\n- groups\n");
    add_file("a scalar at the top", "hello\n");
    add_file("no loops", pid);
    add_file("doubles size 1e19", loops + "blackboards: {b: {type: doubles, size: 1e19}}\n");
    add_file("doubles size nan", loops + "blackboards: {b: {type: doubles, size: nan}}\n");
    add_file("doubles size -1", loops + "blackboards: {b: {type: doubles, size: -1}}\n");
    add_file("image 16384 square", loops + "blackboards: {b: {type: image, width: 16384, height: 16384}}\n");
    add_file("image width nan", loops + "blackboards: {b: {type: image, width: nan}}\n");
    add_file("image width inf", loops + "blackboards: {b: {type: image, width: inf}}\n");
    add_file("priority wraps", "loops: {l: {period: 1ms, priority: 4294967306}}\n" + pid);
    add_file("cpu wraps", "loops: {l: {period: 1ms, cpu: 4294967296}}\n" + pid);
    add_file("overruns wrap", "loops: {l: {period: 1ms, max_consecutive_overruns: 4294967295}}\n" + pid);
    add_file("period 1e30s", "loops: {l: {period: 1e30s}}\n" + pid);
    add_file("period 1e400ms", "loops: {l: {period: 1e400ms}}\n" + pid);
    add_file("period 2h", "loops: {l: {period: 120min}}\n" + pid);
    add_file("period nan", "loops: {l: {period: nans}}\n" + pid);
    add_file("param nan", loops + "groups:\n  g:\n    modules:\n      a: {type: control.Pid, params: {kp: nan}}\n");
    add_file("param inf", loops + "groups:\n  g:\n    modules:\n      a: {type: control.Pid, params: {kp: -inf}}\n");
    add_file("param 1e400", loops + "groups:\n  g:\n    modules:\n      a: {type: control.Pid, params: {kp: 1e400}}\n");
    add_file("self param at part level", loops + pid + "params: {self.kp: 1}\n");
    add_file("empty param path", loops + pid + "params: {\"\": 1}\n");
    add_file("self loop", loops + pid + "    edges: [a.co -> a.ci]\n");
    add_file("index of 20 digits", loops + pid + "      b: {type: control.Pid}\n    edges: [\"a.co[12345678901234567890] -> b.ci[0]\"]\n");
    add_file("range of 20 digits", loops + pid + "      b: {type: control.Pid}\n    edges: [\"a.co[0:12345678901234567890] -> b.ci\"]\n");
    add_file("long include", "include: " + std::string(300, 'a') + ".yaml\n" + loops);
    add_file("folded include list", "include:\n- a.yaml\n- b.yaml " + [] {
      std::string s;
      for (int i = 0; i < 40; ++i) s += " - part_number_" + std::to_string(i) + ".yaml";
      return s;
    }() + "\n" + loops);
    fs::create_directories(dir_ / "adir");
    add_file("include a directory", "include: adir\n" + loops);
    add_file("include /dev/zero", "include: /dev/zero\n" + loops);
    add_file("include itself", "include: m_" + std::to_string(cases_.size()) + ".yaml\n" + loops);
    fs::create_symlink("loop_b.yaml", dir_ / "loop_a.yaml");
    fs::create_symlink("loop_a.yaml", dir_ / "loop_b.yaml");
    add_file("include a symlink loop", "include: loop_a.yaml\n" + loops);
    write(dir_ / "twice.yaml", "params: {}\n");
    add_file("include twice", "include: [twice.yaml, ./twice.yaml]\n" + loops + pid);
    add_file("plugin without a slash", "plugins: [libm.so.6]\n" + loops);
    add_file("plugin not a library", "plugins: [axis_part.yaml]\n" + loops);
    add_file("configure fails", loops + "groups:\n  g:\n    modules:\n      w: {type: control.Waypoints, params: {targets: \"1, x\"}}\n");
  }

  void command_lines() {
    const std::string good = quote((dir_ / "axis_part.yaml").string());
    auto cli = [&](const std::string& name, const std::string& args, const std::string& located) {
      cases_.push_back(Case{name, args, true, located});
    };
    cli("no command", "", "Usage: mca");
    cli("unknown command", "frobnicate", "mca: unknown command");
    for (const char* c : {"check", "graph"}) {
      const std::string cmd = c, tag = "mca " + cmd;
      cli(cmd + " without config", cmd, tag);
      cli(cmd + " with two configs", cmd + " " + good + " " + good, tag);
      cli(cmd + " unknown option", cmd + " " + good + " --frobnicate", tag);
      cli(cmd + " --set without value", cmd + " " + good + " --set", tag);
      cli(cmd + " --set without '='", cmd + " " + good + " --set axis", "--set");
      cli(cmd + " --set =1", cmd + " " + good + " --set =1", "--set");
      cli(cmd + " --set self", cmd + " " + good + " --set self.kp=1", "--set self.kp=1");
      cli(cmd + " --set huge", cmd + " " + good + " --set axis.servo.pid.kp=1e400", "too large");
      cli(cmd + " --set nan", cmd + " " + good + " --set axis.servo.pid.kp=nan", "not a number");
      cli(cmd + " --set unknown", cmd + " " + good + " --set a.b.c=1", "--set a.b.c=1");
      cli(cmd + " --plugin without slash", cmd + " " + good + " --plugin libm.so.6", "--plugin libm.so.6");
      cli(cmd + " --plugin empty", cmd + " " + good + " --plugin ''", "--plugin");
      cli(cmd + " --plugin not a library", cmd + " " + good + " --plugin /etc/hostname", "--plugin /etc/hostname");
      cli(cmd + " missing config", cmd + " /nonexistent/part.yaml", "/nonexistent/part.yaml");
      cli(cmd + " directory", cmd + " /", "is a directory");
      cli(cmd + " device", cmd + " /dev/null", "/dev/null");
      cli(cmd + " empty name", cmd + " ''", tag);
    }
    cli("graph to a missing directory", "graph " + good + " -o /nonexistent/dir/part.dot", "cannot write");
    cli("modules unknown option", "modules --frobnicate", "mca modules");
    cli("modules --plugin without path", "modules --plugin", "mca modules");
    cli("modules --plugin without slash", "modules --plugin libm.so.6", "libm.so.6");
    cli("modules --plugin a text file", "modules --plugin /etc/hostname", "/etc/hostname");
    cli("modules --plugin a directory", "modules --plugin /", "'/'");
    cli("modules unknown type", "modules no.SuchType", "unknown module type 'no.SuchType'");
    cli("modules two types", "modules control.Pid sim.Axis1D", "mca modules");
  }

 private:
  fs::path dir_;
  std::vector<Case> cases_;
};

}  // namespace

TEST(HostileConfig, EveryBadInputEndsInALocatedErrorWithoutCrashOrHang) {
  const auto t0 = std::chrono::steady_clock::now();
  Campaign c;
  // The unmodified configs pass: the copy is sound, so each mutation is what fails.
  // (stereo_files.yaml reads images that `mca render-scene` writes first: not a base here)
  for (const fs::path base : {"axis_part.yaml", "stereo_grasp.yaml", "grasp_part.yaml", "grasp_dsacon.yaml"}) {
    auto r = mca::test::run(kMca + " check " + quote((c.dir() / base).string()));
    ASSERT_EQ(r.code, 0) << base << ":\n" << r.out;
    c.mutate(base.string(), base == "stereo_grasp.yaml" || base == "grasp_part.yaml");
  }
  c.synthetic();
  c.command_lines();

  size_t must_fail = 0, passed_ok = 0;
  std::vector<std::string> bad;
  const std::regex located_in_dir(std::regex_replace(c.dir().string(), std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)") +
                                  R"(/[^:\s]+:\d+)");
  // Four children at a time (each is mostly dynamic linking); results in case order.
  std::vector<mca::test::Result> results(c.cases().size());
  std::atomic<size_t> next{0};
  std::vector<std::thread> workers;
  for (int w = 0; w < 4; ++w)
    workers.emplace_back([&] {
      for (size_t i; (i = next++) < c.cases().size();) {
        // The child: a memory limit, a timeout that kills, stdin closed.
        results[i] = mca::test::run(mca::test::memory_limit(kMemoryKiB) + "timeout -s KILL " +
                                    std::to_string(kTimeoutSeconds) + " " + kMca + " " + c.cases()[i].args + " < /dev/null");
      }
    });
  for (auto& t : workers) t.join();
  for (size_t i = 0; i < c.cases().size(); ++i) {
    const Case& k = c.cases()[i];
    const mca::test::Result& r = results[i];
    must_fail += k.must_fail;
    std::string why;
    if (r.code == 0) {
      if (k.must_fail) why = "exit 0, expected 1 or 2";
      else if (r.out.find("OK") == std::string::npos && k.args.rfind("graph", 0) != 0) why = "exit 0 without OK";
      else ++passed_ok;
    } else if (r.code == 137 || r.code == 124) {
      why = "killed after " + std::to_string(kTimeoutSeconds) + " s (a hang)";
    } else if (r.code != 1 && r.code != 2) {
      why = "exit " + std::to_string(r.code) + " (a crash or an abort)";
    } else if (r.out.find("terminate called") != std::string::npos) {
      why = "terminate";
    } else if (k.located.empty() ? !std::regex_search(r.out, located_in_dir) : r.out.find(k.located) == std::string::npos) {
      why = "no location (" + (k.located.empty() ? std::string("file:line") : "'" + k.located + "'") + ") in the message";
    }
    if (!why.empty()) bad.push_back(k.name + ": " + why + "\n  mca " + k.args.substr(0, 300) + "\n  " + r.out.substr(0, 600));
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << c.cases().size() << " inputs (" << must_fail << " certainly bad, " << passed_ok
            << " mutations still valid) in " << seconds << " s\n";
  EXPECT_GE(must_fail, 200u);
  std::string report;
  for (size_t i = 0; i < bad.size() && i < 40; ++i) report += bad[i] + "\n";
  EXPECT_TRUE(bad.empty()) << bad.size() << " of " << c.cases().size() << " inputs misbehaved:\n" << report;
}
