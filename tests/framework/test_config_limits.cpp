// Hostile and broken configs: every one ends in a ConfigError that names file and line and
// says what is wrong - never another exception, a null dereference, a wrapped number, a
// silently ignored duplicate, an exhausted machine or a hang (README, "Limits").
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "mca/config.h"
#include "mca/registry.h"

using namespace mca;
namespace fs = std::filesystem;

namespace {

struct Dir {
  fs::path dir;
  Dir() {
    static int n = 0;
    dir = fs::temp_directory_path() / ("mca_limits_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    fs::create_directories(dir);
  }
  ~Dir() { fs::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name, std::ios::binary) << text;
    return (dir / name).string();
  }
};

// The message of loading `yaml` as part.yaml (with the temp dir cut off), or "" if it loaded.
// Anything but a ConfigError fails the test.
std::string error_of(const std::string& yaml, const std::vector<std::string>& sets = {},
                     const std::function<void(const Dir&)>& setup = {}) {
  Dir d;
  if (setup) setup(d);
  const std::string f = d.write("part.yaml", yaml);
  try {
    LoadOptions o;
    o.sets = sets;
    load_part(f, o);
    return "";
  } catch (const ConfigError& e) {
    std::string m = e.what();
    for (size_t cut; (cut = m.find(d.dir.string() + "/")) != std::string::npos;) m.erase(cut, d.dir.string().size() + 1);
    return m;
  } catch (const std::exception& e) {
    return std::string("NOT A ConfigError: ") + typeid(e).name() + ": " + e.what();
  }
}

const std::string kLoops = "loops: {l: {period: 1ms}}\n";
const std::string kPid = "groups:\n  g:\n    modules:\n      a: {type: control.Pid}\n";

#define EXPECT_HAS(msg, what) EXPECT_NE((msg).find(what), std::string::npos) << "'" << (what) << "' not in: " << (msg)

}  // namespace

// ---- 1. every exception becomes a located ConfigError ---------------------------------

TEST(ConfigLimits, EdgeIndexOfTwentyDigits) {
  std::string m = error_of(kLoops + kPid + "      b: {type: control.Pid}\n    edges: [\"a.co[12345678901234567890] -> b.ci[0]\"]\n");
  EXPECT_HAS(m, "part.yaml:7:");
  EXPECT_HAS(m, "index 12345678901234567890 is out of range");
  m = error_of(kLoops + kPid + "      b: {type: control.Pid}\n    edges: [\"a.co[0:12345678901234567890] -> b.ci\"]\n");
  EXPECT_HAS(m, "part.yaml:7:");
  EXPECT_HAS(m, "out of bounds");
}

TEST(ConfigLimits, IncludeNameTooLong) {
  // a mis-indented list folds into one scalar of more than 255 characters
  std::string list;
  for (int i = 0; i < 30; ++i) list += " - common_settings_" + std::to_string(i) + ".yaml";
  std::string m = error_of("include:\n- a.yaml" + list + "\n" + kLoops);
  EXPECT_HAS(m, "part.yaml:2:");
  EXPECT_HAS(m, "cannot open included file");
  EXPECT_HAS(m, "255 characters");
}

TEST(ConfigLimits, IncludeSymlinkLoop) {
  std::string m = error_of("include: a.yaml\n" + kLoops, {}, [](const Dir& d) {
    fs::create_symlink("b.yaml", d.dir / "a.yaml");
    fs::create_symlink("a.yaml", d.dir / "b.yaml");
  });
  EXPECT_HAS(m, "part.yaml:1:");
  EXPECT_HAS(m, "cannot open included file");
  EXPECT_HAS(m, "symbolic links");
}

TEST(ConfigLimits, IncludeDirectoryOrDevice) {
  std::string m = error_of("include: sub\n" + kLoops, {}, [](const Dir& d) { fs::create_directories(d.dir / "sub"); });
  EXPECT_HAS(m, "part.yaml:1:");
  EXPECT_HAS(m, "is a directory, not a file");
  m = error_of("include: /dev/zero\n" + kLoops);
  EXPECT_HAS(m, "part.yaml:1:");
  EXPECT_HAS(m, "is not a regular file");
}

TEST(ConfigLimits, IncludeTwiceIsAnError) {
  std::string m = error_of("include: [x.yaml, ./x.yaml]\n" + kLoops, {}, [](const Dir& d) { d.write("x.yaml", "params: {}\n"); });
  EXPECT_HAS(m, "part.yaml:1:");
  EXPECT_HAS(m, "is included twice (first at ");
}

TEST(ConfigLimits, DoublesBlackboardSize) {
  std::string m = error_of(kLoops + "blackboards:\n  b: {type: doubles, size: 1e19}\n");
  EXPECT_HAS(m, "part.yaml:3:");
  EXPECT_HAS(m, "too large");
  m = error_of(kLoops + "blackboards:\n  b: {type: doubles, size: nan}\n");
  EXPECT_HAS(m, "part.yaml:3:");
  EXPECT_HAS(m, "not a number");
  m = error_of(kLoops + "blackboards:\n  b: {type: doubles, size: 1e400}\n");
  EXPECT_HAS(m, "too large");
  EXPECT_EQ(error_of(kLoops + kPid + "blackboards:\n  b: {type: doubles, size: 1000}\n"), "");
}

TEST(ConfigLimits, ImageBlackboardSize) {
  std::string m = error_of(kLoops + "blackboards:\n  b: {type: image, width: 16384, height: 16384}\n");
  EXPECT_HAS(m, "part.yaml:3:");
  EXPECT_HAS(m, "too large");
  m = error_of(kLoops + "blackboards:\n  b: {type: image, width: nan}\n");
  EXPECT_HAS(m, "not a number");
  m = error_of(kLoops + "blackboards:\n  b: {type: image, height: inf}\n");
  EXPECT_HAS(m, "too large");
}

// ---- 2. no null dereference ------------------------------------------------------------

TEST(ConfigLimits, SelfParameterPaths) {
  std::string m = error_of(kLoops + kPid + "params: {self.kp: 1}\n");
  EXPECT_HAS(m, "part.yaml:6:");
  EXPECT_HAS(m, "the part has no parameters of its own");
  m = error_of(kLoops + kPid, {"self.kp=1"});
  EXPECT_HAS(m, "--set self.kp=1");
  m = error_of(kLoops + kPid + "params: {g.self.kp: 1, \"\": 2}\n");
  EXPECT_HAS(m, "part.yaml:6:");
  m = error_of(kLoops + kPid, {"g.kp=1"});
  EXPECT_HAS(m, "unknown parameter 'kp'");
}

// ---- 3. numbers --------------------------------------------------------------------------

TEST(ConfigLimits, LoopIntegersDoNotWrap) {
  std::string m = error_of("loops: {l: {period: 1ms, priority: 4294967306}}\n" + kPid);
  EXPECT_HAS(m, "part.yaml:1:");
  EXPECT_HAS(m, "priority 4294967306 is too large");
  m = error_of("loops: {l: {period: 1ms, cpu: 4294967296}}\n" + kPid);
  EXPECT_HAS(m, "cpu 4294967296 is too large");
  m = error_of("loops: {l: {period: 1ms, max_consecutive_overruns: 4294967295}}\n" + kPid);
  EXPECT_HAS(m, "max_consecutive_overruns 4294967295 is too large");
  m = error_of("loops: {l: {period: 1ms, priority: 99999999999999999999}}\n" + kPid);
  EXPECT_HAS(m, "too large");
}

TEST(ConfigLimits, PeriodsThatOverflow) {
  std::string m = error_of("loops: {l: {period: 1e30s}}\n" + kPid);
  EXPECT_HAS(m, "part.yaml:1:");
  EXPECT_HAS(m, "too large");
  EXPECT_EQ(m.find("needs a period > 0"), std::string::npos) << m;
  m = error_of("loops: {l: {period: 1e400ms}}\n" + kPid);
  EXPECT_HAS(m, "too large");
  m = error_of("loops: {l: {period: 61min}}\n" + kPid);
  EXPECT_HAS(m, "is too large (at most 1 h)");
  EXPECT_EQ(error_of("loops: {l: {period: 60min}}\n" + kPid), "");
  EXPECT_THROW(parse_duration("1e30s"), std::invalid_argument);
  EXPECT_THROW(parse_duration("300years"), std::invalid_argument);
}

TEST(ConfigLimits, ParametersSayNotANumberOrTooLarge) {
  const std::string g = kLoops + "groups:\n  g:\n    modules:\n      a: {type: control.Pid, params: {kp: ";
  std::string m = error_of(g + "nan}}\n");
  EXPECT_HAS(m, "part.yaml:5:");
  EXPECT_HAS(m, "not a number");
  EXPECT_HAS(error_of(g + "1e400}}\n"), "too large");
  EXPECT_HAS(error_of(g + "-inf}}\n"), "too large");
  EXPECT_HAS(error_of(kLoops + "groups:\n  g:\n    modules:\n      a: {type: sim.Axis1D, params: {substeps: 99999999999}}\n"),
             "is too large");
}

// ---- 4. YAML -------------------------------------------------------------------------------

TEST(ConfigLimits, DuplicateKeysNameBothLines) {
  std::string m = error_of(kLoops + kPid + "loops: {m: {period: 2ms}}\n");
  EXPECT_HAS(m, "part.yaml:6:1: duplicate key 'loops' (first at line 1)");
  m = error_of("loops: {l: {period: 1ms, period: 2ms}}\n" + kPid);
  EXPECT_HAS(m, "part.yaml:1:");
  EXPECT_HAS(m, "duplicate key 'period' (first at line 1)");
  m = error_of(kLoops + "groups:\n  g:\n    modules:\n      a: {type: control.Pid, params: {kp: 1, kp: 2}}\n");
  EXPECT_HAS(m, "duplicate key 'kp'");
  m = error_of(kLoops + "groups:\n  g:\n    modules:\n      a: {type: control.Pid}\n      a: {type: control.Pid}\n");
  EXPECT_HAS(m, "part.yaml:6:");
  EXPECT_HAS(m, "duplicate module name 'a' in group 'g' (first declared at part.yaml:5");
  // an alias as a key counts as the value it names
  m = error_of(kLoops + "groups:\n  g:\n    modules:\n      &n a: {type: control.Pid}\n      *n : {type: control.Pid}\n");
  EXPECT_HAS(m, "duplicate module name 'a'");
  m = error_of(kLoops + "groups:\n  g:\n    modules:\n      a: {type: control.Pid}\n  &n h: {modules: {}}\n  *n : {modules: {}}\n");
  EXPECT_HAS(m, "part.yaml:7:");
  EXPECT_HAS(m, "duplicate key 'h' (first at line 6)");
  EXPECT_HAS(error_of(kLoops + kPid + "[a, b]: 1\n"), "a key must be a single value");
  EXPECT_HAS(error_of(kLoops + kPid + "---\nloops: {}\n"), "a second YAML document");
}

TEST(ConfigLimits, AliasExpansionIsBounded) {
  // ~1 KB that expands to 10^7 modules: refused quickly, by the node count
  std::string y = kLoops + "groups:\n  g:\n    modules: &h0\n";
  for (int k = 0; k < 10; ++k) y += "      m" + std::to_string(k) + ": {type: control.Pid}\n";
  for (int i = 1; i <= 6; ++i) {
    y += "  g" + std::to_string(i) + ":\n    modules: &h" + std::to_string(i) + "\n";
    for (int k = 0; k < 10; ++k) y += "      s" + std::to_string(k) + ": {modules: *h" + std::to_string(i - 1) + "}\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::string m = error_of(y);
  EXPECT_HAS(m, "YAML values (aliases");
  // 111,111 modules from a few aliases: refused by the module count
  std::string z = kLoops + "groups:\n  g:\n    modules: &h0\n";
  for (int k = 0; k < 10; ++k) z += "      m" + std::to_string(k) + ": {type: control.Pid}\n";
  for (int i = 1; i <= 4; ++i) {
    z += "  g" + std::to_string(i) + ":\n    modules: &h" + std::to_string(i) + "\n";
    for (int k = 0; k < 10; ++k) z += "      s" + std::to_string(k) + ": {modules: *h" + std::to_string(i - 1) + "}\n";
  }
  m = error_of(z);
  EXPECT_HAS(m, "too many modules: a part has at most 10000");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
}

TEST(ConfigLimits, DeepNestingSaysSo) {
  std::string m = error_of(kLoops + "x: " + std::string(3000, '[') + std::string(3000, ']') + "\n");
  EXPECT_HAS(m, "part.yaml:2:");
  EXPECT_HAS(m, "nested more than 100 levels deep");
  EXPECT_EQ(m.find("bad file"), std::string::npos) << m;
  std::string block = kLoops + "groups:\n";
  for (int i = 0; i < 600; ++i) block += std::string(size_t(2 * i + 2), ' ') + "g" + std::to_string(i) + ":\n";
  m = error_of(block);
  EXPECT_HAS(m, "nested more than 100 levels deep");
}

TEST(ConfigLimits, CrOnlyLineEndingsAreRead) {
  std::string good = "loops:\r  l: {period: 2ms}\rgroups:\r  g:\r    modules:\r      a: {type: control.Pid}\r";
  EXPECT_EQ(error_of(good), "");
  std::string bad = good + "      b: {type: control.Pdi}\r";
  EXPECT_HAS(error_of(bad), "part.yaml:7:");
  EXPECT_EQ(error_of("loops:\r\n  l: {period: 2ms}\r\n" + kPid), "");
}

// ---- 5. wiring ---------------------------------------------------------------------------

TEST(ConfigLimits, ControlSelfLoopIsACycle) {
  std::string m = error_of(kLoops + kPid + "    edges: [a.co -> a.ci]\n");
  EXPECT_HAS(m, "part.yaml:6:");
  EXPECT_HAS(m, "cycle in the control phase of group 'g': a.co -> a.ci -> a");
  // a nested group's own output into its own input, seen from its parent
  m = error_of(kLoops + "groups:\n  g:\n    modules:\n      s:\n        ci: [x]\n        co: [x]\n        modules:\n"
                        "          a: {type: control.Pid}\n        edges: [self.ci -> a.ci.setpoint, a.co.output -> self.co]\n"
                        "    edges: [s.co -> s.ci]\n");
  EXPECT_HAS(m, "cycle in the control phase of group 'g': s.co -> s.ci -> s");
  // a pass-through inside a group is not a cycle; feedback (CO -> SI) neither
  EXPECT_EQ(error_of(kLoops + "groups:\n  g:\n    modules:\n      s:\n        ci: [x]\n        co: [x]\n        modules: {}\n"
                              "        edges: [self.ci -> self.co]\n"),
            "");
}

TEST(ConfigLimits, LargeGroupsAndInterfacesLoad) {
  // 10,000 modules and a 10,000-element interface, every element wired: linear checks
  std::string y = kLoops + "groups:\n  g:\n    ci: [";
  for (int i = 0; i < 10000; ++i) y += std::string(i ? "," : "") + "e" + std::to_string(i);
  y += "]\n    modules:\n";
  for (int i = 0; i < 9998; ++i) y += "      m" + std::to_string(i) + ": {type: control.Pid}\n";
  y += "    edges:\n";
  for (int i = 0; i < 9998; ++i) y += "      - self.ci.e" + std::to_string(i) + " -> m" + std::to_string(i) + ".ci.setpoint\n";
  EXPECT_EQ(error_of(y), "");  // (checks through maps: a few tenths of a second; the test's timeout bounds the rest)
  EXPECT_HAS(error_of(kLoops + "groups:\n  g:\n    si: [" + [] {
               std::string s;
               for (int i = 0; i < 10001; ++i) s += std::string(i ? "," : "") + "e" + std::to_string(i);
               return s;
             }() + "]\n"),
             "at most 10000 (too large)");
  EXPECT_HAS(error_of(kLoops + "groups:\n  g:\n    si: [a, b, a]\n"), "duplicate element 'a' in si of group 'g' (first at ");
}

// ---- 6. paths and locations ------------------------------------------------------------

TEST(ConfigLimits, PluginWithoutSlashIsNotSearchedOnTheLibraryPath) {
  // libm.so.6 is on the system library path; as a plugin it is a file next to the config
  std::string m = error_of("plugins: [libm.so.6]\n" + kLoops);
  EXPECT_HAS(m, "part.yaml:1:");
  EXPECT_HAS(m, "libm.so.6' does not exist");
  try {
    load_plugin("libm.so.6");
    ADD_FAILURE() << "libm.so.6 was found on the library path";
  } catch (const std::exception& e) {
    EXPECT_HAS(std::string(e.what()), "/libm.so.6' does not exist");
  }
}

TEST(ConfigLimits, ConfigureFailuresNameTheModulesLine) {
  std::string m = error_of(kLoops + "groups:\n  g:\n    modules:\n      w: {type: control.Waypoints, params: {targets: \"1, x\"}}\n");
  EXPECT_HAS(m, "part.yaml:5:");
  EXPECT_HAS(m, "module 'g.w' (control.Waypoints)");
  EXPECT_EQ(m.find("<code>"), std::string::npos) << m;
  m = error_of("part: x\n");
  EXPECT_HAS(m, "part.yaml:1:1: part 'x' has no loops");
}
