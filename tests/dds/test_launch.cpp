// `mca launch FILE`: the launch file's diagnostics (file:line:column), the supervisor (prefixed
// lines, exit codes, a failing required part stops the others, SIGINT forwarded to every part,
// SIGTERM/SIGKILL after the grace period, bounded respawn) with small parts of examples/ and
// tiny shell commands, and config/grasp_distributed.yaml for real on DDS domain 71 (loopback).
// Every wait is for a line, an exit or a DDS sample, bounded; nothing sleeps.
#include <dds/dds.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "Float64MultiArray.h"
#include "dds/child.h"

namespace {

using namespace std::chrono_literals;
using mca::test::Child;
namespace fs = std::filesystem;

const std::string kSource = MCA_SOURCE_DIR;
const std::string kTwoLoops = kSource + "/examples/two_loops/two_loops.yaml";

// A folder of launch files and configs written by a test, removed after it.
struct Scratch {
  std::string dir;
  Scratch() {
    char t[] = "/tmp/mca_launch_test_XXXXXX";
    dir = mkdtemp(t);
  }
  ~Scratch() { fs::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  }
};

std::vector<std::string> launch(const std::string& file, const std::vector<std::string>& more = {}) {
  std::vector<std::string> a{MCA_TOOL, "launch", file};
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

// Every line of `text` starts with one of `prefixes`: no part's line is cut by another's.
void expect_whole_lines(const std::string& text, const std::vector<std::string>& prefixes) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    bool ok = false;
    for (const auto& p : prefixes) ok |= line.compare(0, p.size(), p) == 0;
    EXPECT_TRUE(ok) << "line without a part's prefix: '" << line << "'\n" << text;
  }
}

TEST(Launch, FileErrorsNameFileLineAndColumn) {
  Scratch s;
  s.write("p.yaml", "part: p\n");
  struct Case {
    std::string text, expected;  // expected: after "<file>:"
  } cases[] = {
      {"lunch:\n  parts: []\n", "1:1: unknown key 'lunch' in a launch file; known: launch"},
      {"launch:\n  parts:\n    - {name: a, config: p.yaml, respawns: true}\n",
       "3:33: unknown key 'respawns' in part 'a'; known: name, config, exec, args, required, respawn, respawn_limit, "
       "respawn_delay, ready, after"},
      {"launch:\n  parts:\n    - {name: a, config: nothere.yaml}\n",
       "3:25: config file of part 'a' '" + s.dir + "/nothere.yaml' does not exist"},
      {"launch:\n  parts:\n    - {name: a, config: p.yaml}\n    - {name: a, config: p.yaml}\n",
       "4:14: duplicate part name 'a' (first at line 3)"},
      {"launch:\n  grace: 5\n  parts:\n    - {name: a, config: p.yaml}\n", "2:10: bad duration 'grace' '5': "},
      {"launch:\n  grace: 1s\n  grace: 2s\n  parts: []\n",
       "3:3: duplicate key 'grace' (first at line 2); a key may appear once in a mapping"},
      {"launch:\n  parts:\n    - {name: a, config: p.yaml, respawn_delay: 1 fortnight, respawn: true}\n",
       "3:48: bad duration 'respawn_delay' of part 'a' '1 fortnight': "},
      {"launch:\n  parts:\n    - {name: a, config: p.yaml, after: [b]}\n    - {name: b, config: p.yaml}\n",
       "3:41: unknown part 'b' in 'after' of part 'a' (a part listed before it); known: (none)"},
      {"launch:\n  parts:\n    - {name: a, config: p.yaml, exec: [sh]}\n",
       "3:39: part 'a': 'config' and 'exec' exclude each other; give one"},
      {"launch:\n  parts:\n    - {name: a}\n",
       "3:7: part 'a' needs 'config' (a part config, run as `mca run CONFIG`) or 'exec' ([program, args...])"},
      {"launch:\n  env: {X: \"${home}/x\"}\n  parts:\n    - {name: a, config: p.yaml}\n",
       "2:12: unknown variable '${home}' in the value of X; known: ${dir} (the launch file's folder)"},
      {"launch:\n  parts:\n    - {name: a, config: p.yaml, respawn: true, respawn_limit: -1}\n",
       "3:63: 'respawn_limit' of part 'a' must be a whole number from 0 to 1000, got '-1'"},
      {"launch:\n  parts:\n    - {name: a, config: p.yaml, required: yes please}\n",
       "3:43: 'required' of part 'a' must be true or false, got 'yes please'"},
      {"launch:\n  parts: {name: a}\n", "2:10: 'parts' must be a list of {name, config | exec, ...}, got a mapping"},
      {"launch:\n  parts:\n    - {name: a, config: p.yaml\n", "4:1: YAML syntax error: end of map flow not found"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const std::string f = s.write("bad" + std::to_string(i++) + ".yaml", c.text);
    Child l(launch(f, {"--dry-run"}));
    EXPECT_EQ(l.wait(), 1) << c.text << l.err();
    EXPECT_NE(l.err().find(f + ":" + c.expected), std::string::npos) << "expected '" << f << ":" << c.expected << "', got:\n" << l.err();
  }
  Child missing(launch(s.dir + "/none.yaml"));
  EXPECT_EQ(missing.wait(), 1);
  EXPECT_NE(missing.err().find(s.dir + "/none.yaml: launch file '" + s.dir + "/none.yaml' does not exist"), std::string::npos) << missing.err();
}

TEST(Launch, CommandLineHelpAndUsageErrors) {
  Child help({MCA_TOOL, "launch", "--help"});
  EXPECT_EQ(help.wait(), 0);
  EXPECT_NE(help.out().find("Usage: mca launch FILE"), std::string::npos) << help.out();
  Child none({MCA_TOOL, "launch"});
  EXPECT_EQ(none.wait(), 2);
  EXPECT_NE(none.err().find("mca launch: no launch file given"), std::string::npos) << none.err();
  Child grace({MCA_TOOL, "launch", "config/grasp_distributed.yaml", "--grace", "5"});
  EXPECT_EQ(grace.wait(), 2);
  EXPECT_NE(grace.err().find("mca launch: --grace: "), std::string::npos) << grace.err();
}

TEST(Launch, DryRunPrintsEnvironmentAndCommands) {
  Scratch s;
  const std::string f = s.write("l.yaml",
                                "launch:\n  env: {MCA_LAUNCH_TEST_X: \"${dir}/x y\"}\n  parts:\n"
                                "    - {name: a, config: ../" + fs::path(s.dir).filename().string() + "/p.yaml, args: [--duration, 1s]}\n"
                                "    - {name: b, exec: [sh, -c, \"echo hi\"]}\n");
  s.write("p.yaml", "part: p\n");
  const std::string self = fs::canonical(MCA_TOOL).string();
  {
    Child l(launch(f, {"--dry-run", "--", "--domain", "71"}));
    ASSERT_EQ(l.wait(), 0) << l.err();
    EXPECT_NE(l.out().find("MCA_LAUNCH_TEST_X='" + s.dir + "/x y'\n"), std::string::npos) << l.out();
    EXPECT_NE(l.out().find("[a] " + self + " run " + s.dir + "/p.yaml --duration 1s --domain 71\n"), std::string::npos) << l.out();
    EXPECT_NE(l.out().find("[b] sh -c 'echo hi' --domain 71\n"), std::string::npos) << l.out();
  }
  {  // the caller's environment wins over the file's env:
    Child l(launch(f, {"--dry-run"}), {"MCA_LAUNCH_TEST_X=mine"});
    ASSERT_EQ(l.wait(), 0) << l.err();
    EXPECT_NE(l.out().find("MCA_LAUNCH_TEST_X from the environment"), std::string::npos) << l.out();
    EXPECT_NE(l.out().find("MCA_LAUNCH_TEST_X=mine\n"), std::string::npos) << l.out();
  }
}

// Two parts that end on their own (not required: each may end without stopping the other).
TEST(Launch, TwoPartsEndOnTheirOwnWithPrefixedLinesAndExitCode0) {
  Scratch s;
  // two two_loops parts, a and `second`, neither required; `more`: keys of the second
  auto two = [&](const std::string& file, const std::string& second, const std::string& more) {
    return s.write(file, "launch:\n  parts:\n    - {name: a, config: " + kTwoLoops + ", required: false}\n    - {name: " + second +
                             ", config: " + kTwoLoops + ", required: false" + more + "}\n");
  };
  Child l(launch(two("l.yaml", "b", ", args: [--cycles, '500']"), {"--", "--sim-clock", "--duration", "1s"}));
  // b has --cycles and --duration: its own usage error (exit 2), which stops nobody
  ASSERT_EQ(l.wait(60000ms), 2) << l.err();
  EXPECT_NE(l.err().find("[b] mca run: give --duration or --cycles, not both"), std::string::npos) << l.err();
  EXPECT_NE(l.out().find("[a] === part 'two_loops' summary (simulated clock) ==="), std::string::npos) << l.out();
  EXPECT_NE(l.err().find("mca launch: exit code 2, of the first part that failed: b (exit code 2)"), std::string::npos) << l.err();

  Child ok(launch(two("g.yaml", "bee", ""), {"--", "--sim-clock", "--duration", "1s"}));
  ASSERT_EQ(ok.wait(60000ms), 0) << ok.err();
  EXPECT_NE(ok.out().find("[a] === part 'two_loops' summary (simulated clock) ==="), std::string::npos) << ok.out();
  EXPECT_NE(ok.out().find("[bee] === part 'two_loops' summary (simulated clock) ==="), std::string::npos) << ok.out();
  EXPECT_NE(ok.err().find("mca launch: every part ended; exit code 0"), std::string::npos) << ok.err();
  expect_whole_lines(ok.out(), {"[a] ", "[bee] "});
  expect_whole_lines(ok.err(), {"[a] ", "[bee] ", "mca launch: "});
}

// A required part fails (a config error) once the other runs: the other gets SIGINT and says its summary.
TEST(Launch, RequiredPartFailsAndTheOtherIsStoppedWithItsSummary) {
  Scratch s;
  const std::string bad = s.write("bad.yaml", "part: bad\nloops:\n  l: {period: 5}\n");
  const std::string f = s.write("l.yaml", "launch:\n  parts:\n    - {name: a, config: " + kTwoLoops + "}\n"
                                          "    - {name: b, config: bad.yaml, after: [a]}\n");
  Child l(launch(f));
  ASSERT_EQ(l.wait(60000ms), 1) << l.err();
  EXPECT_NE(l.err().find("[b] " + bad + ":3:"), std::string::npos) << l.err();
  EXPECT_NE(l.err().find("mca launch: SIGINT to a (SIGTERM after 5 s)"), std::string::npos) << l.err();
  EXPECT_NE(l.err().find("[a] mca run: SIGINT: stopping"), std::string::npos) << l.err();
  EXPECT_NE(l.out().find("[a] === part 'two_loops' summary (real clock) ==="), std::string::npos) << l.out();
  EXPECT_NE(l.err().find("mca launch: a ended (exit code 0)"), std::string::npos) << l.err();
  EXPECT_NE(l.err().find("first part that failed: b (exit code 1)"), std::string::npos) << l.err();
  expect_whole_lines(l.out(), {"[a] ", "[b] "});
}

TEST(Launch, SigintReachesEveryPartAndEachPrintsItsSummary) {
  Scratch s;
  const std::string f = s.write("l.yaml", "launch:\n  parts:\n    - {name: a, config: " + kTwoLoops + "}\n"
                                          "    - {name: b, config: " + kTwoLoops + "}\n");
  Child l(launch(f));
  ASSERT_TRUE(l.wait_for("[a] mca: running", 60000ms, false, true)) << l.err();
  ASSERT_TRUE(l.wait_for("[b] mca: running", 60000ms, false, true)) << l.err();
  ::kill(l.pid(), SIGINT);  // to mca launch alone (its parts are process groups of their own)
  ASSERT_EQ(l.wait(30000ms), 0) << l.err();
  EXPECT_NE(l.err().find("mca launch: SIGINT: stopping every part"), std::string::npos) << l.err();
  for (const std::string p : {"a", "b"}) {
    EXPECT_NE(l.err().find("[" + p + "] mca run: SIGINT: stopping"), std::string::npos) << l.err();
    EXPECT_NE(l.out().find("[" + p + "] === part 'two_loops' summary (real clock) ==="), std::string::npos) << l.out();
  }
}

// A part that ignores SIGINT gets SIGTERM after the grace period; one that ignores both, SIGKILL
// after another; the exit code is the first failure's (SIGTERM: 128 + 15).
TEST(Launch, PartsThatIgnoreSigintAreEscalatedToSigtermThenSigkill) {
  Scratch s;
  const std::string f = s.write("l.yaml",
                                "launch:\n  parts:\n    - {name: a, config: " + kTwoLoops + "}\n"
                                "    - {name: t, exec: [sh, -c, \"trap '' INT; echo ready; exec sleep 600\"], ready: ready}\n"
                                "    - {name: k, exec: [sh, -c, \"trap '' INT TERM; echo ready; exec sleep 600\"], ready: ready}\n");
  Child l(launch(f, {"--grace", "300ms"}));
  ASSERT_TRUE(l.wait_for("[a] mca: running", 60000ms, false, true)) << l.err();
  ASSERT_TRUE(l.wait_for("[t] ready", 10000ms, true, true)) << l.out();
  ASSERT_TRUE(l.wait_for("[k] ready", 10000ms, true, true)) << l.out();
  const auto t0 = std::chrono::steady_clock::now();
  ::kill(l.pid(), SIGINT);
  ASSERT_EQ(l.wait(30000ms), 128 + SIGTERM) << l.err();
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(took, 0.6) << "two grace periods of 300 ms";
  EXPECT_LT(took, 20.0);
  EXPECT_NE(l.out().find("[a] === part 'two_loops' summary"), std::string::npos) << l.out();
  EXPECT_NE(l.err().find("mca launch: a ended (exit code 0)"), std::string::npos) << l.err();
  EXPECT_NE(l.err().find("mca launch: SIGTERM to t, k (SIGKILL after 300 ms)"), std::string::npos) << l.err();
  EXPECT_NE(l.err().find("mca launch: t ended (killed by SIGTERM (143))"), std::string::npos) << l.err();
  EXPECT_NE(l.err().find("mca launch: SIGKILL to k\n"), std::string::npos) << l.err();
  EXPECT_NE(l.err().find("mca launch: k ended (killed by SIGKILL (137))"), std::string::npos) << l.err();
}

TEST(Launch, RespawnIsBoundedWithADoublingDelay) {
  Scratch s;
  const std::string f = s.write("l.yaml", "launch:\n  parts:\n    - {name: r, exec: [sh, -c, \"echo run; exit 3\"], respawn: true, "
                                          "respawn_limit: 2, respawn_delay: 20ms}\n");
  Child l(launch(f));
  ASSERT_EQ(l.wait(30000ms), 3) << l.err();
  size_t runs = 0;
  for (size_t at = l.out().find("[r] run\n"); at != std::string::npos; at = l.out().find("[r] run\n", at + 1)) ++runs;
  EXPECT_EQ(runs, 3u) << l.out();
  EXPECT_NE(l.err().find("mca launch: r ended (exit code 3); respawn 1 of 2 in 20 ms"), std::string::npos) << l.err();
  EXPECT_NE(l.err().find("mca launch: r ended (exit code 3); respawn 2 of 2 in 40 ms"), std::string::npos) << l.err();
  EXPECT_NE(l.err().find("mca launch: r ended (exit code 3)\n"), std::string::npos) << l.err();
}

// config/grasp_distributed.yaml for real: both parts start, the hand reaches hold (watched on
// its rt/grasp/controller topic, DDS domain 71), SIGINT stops both with their summaries.
TEST(Launch, GraspDistributedReachesHoldAndStopsOnSigint) {
  constexpr int kDomain = 71, kHold = 5;  // grasp.Controller SO[0]: state
  unsetenv("CYCLONEDDS_URI");             // the launch file's default: config/dds/loopback.xml
  Child l(launch("config/grasp_distributed.yaml", {"--", "--domain", std::to_string(kDomain)}));
  setenv("CYCLONEDDS_URI", ("file://" + kSource + "/config/dds/loopback.xml").c_str(), 1);
  const dds_entity_t pp = dds_create_participant(kDomain, nullptr, nullptr);
  ASSERT_GT(pp, 0);
  const dds_entity_t topic = dds_create_topic(pp, &std_msgs_msg_dds__Float64MultiArray__desc, "rt/grasp/controller", nullptr, nullptr);
  const dds_entity_t reader = dds_create_reader(pp, topic, nullptr, nullptr);
  double state = -1, error = -1;
  const auto end = std::chrono::steady_clock::now() + 120s;
  while (state != kHold && std::chrono::steady_clock::now() < end) {
    l.wait_for("\n(a line never printed)", 50ms);  // keeps the launcher's pipes drained
    void* samples[8] = {nullptr};
    dds_sample_info_t info[8];
    const int n = dds_take(reader, samples, info, 8, 8);
    for (int i = 0; i < n; ++i) {
      auto* m = static_cast<std_msgs_msg_dds__Float64MultiArray_*>(samples[i]);
      if (info[i].valid_data && m->data._length > 1) state = m->data._buffer[0], error = m->data._buffer[1];
    }
    if (n > 0) dds_return_loan(reader, samples, n);
  }
  dds_delete(pp);
  ASSERT_EQ(state, kHold) << l.err();
  ::kill(l.pid(), SIGINT);
  ASSERT_EQ(l.wait(60000ms), 0) << l.err();
  EXPECT_NE(l.err().find("[hand] mca run: SIGINT: stopping"), std::string::npos) << l.err();
  EXPECT_NE(l.err().find("[vision] mca run: SIGINT: stopping"), std::string::npos) << l.err();
  EXPECT_NE(l.out().find("[hand] === part 'hand' summary"), std::string::npos) << l.out();
  EXPECT_NE(l.out().find("[vision] === part 'vision' summary"), std::string::npos) << l.out();
  EXPECT_NE(l.out().find("[hand] hand.controller: grasp controller ended in 'hold'"), std::string::npos) << l.out();
  // the one-process part's result: hold within the controller's tolerance_mm (1.0)
  EXPECT_GE(error, 0.0);
  EXPECT_LE(error, 1.0) << "grasp error at hold " << error << " mm";
  std::cout << "hold: grasp error " << error << " mm\n";
}

}  // namespace
