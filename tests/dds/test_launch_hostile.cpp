// `mca launch` against hostile launch files and parts that misbehave: the part loader's limits
// (an alias bomb, deep nesting, a second document), an empty part list, a required part that
// ends with 0, processes a part leaves behind in its group or outside it, SIGQUIT, and Ctrl-Z
// (SIGTSTP/SIGCONT forwarded). Tiny shell commands; every wait is for a line or a state, bounded.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <functional>
#include <thread>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "dds/child.h"

namespace {

using namespace std::chrono_literals;
using mca::test::Child;
namespace fs = std::filesystem;

struct Scratch {
  std::string dir;
  Scratch() {
    char t[] = "/tmp/mca_launch_hostile_XXXXXX";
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

// The process state letter of `pid` ('R', 'S', 'T', 'Z', ...), or 0 when it is gone.
char state_of(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(in, text)) return 0;
  const size_t close = text.rfind(')');
  return close == std::string::npos || close + 2 >= text.size() ? 0 : text[close + 2];
}
// Waits (bounded) until `pred` holds of the state of `pid`.
bool state_becomes(pid_t pid, const std::function<bool(char)>& pred, std::chrono::milliseconds timeout = 10000ms) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (pred(state_of(pid))) return true;
    std::this_thread::yield();
  }
  return pred(state_of(pid));
}
bool gone(char s) { return s == 0 || s == 'Z' || s == 'X'; }

// The number after `key` in `text` ("bg 1234"), or 0.
pid_t pid_after(const std::string& text, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(key + " ([0-9]+)"))) return 0;
  return pid_t(std::stol(m[1]));
}

}  // namespace

TEST(LaunchHostile, LaunchFilesAreReadUnderThePartLoadersLimits) {
  Scratch s;
  // an alias bomb: each level repeats the one before ten times (10^9 values expanded)
  std::string bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n", prev = "a";
  for (int i = 1; i < 9; ++i) {
    const std::string name = "b" + std::to_string(i);
    bomb += name + ": &" + name + " [*" + prev;
    for (int k = 1; k < 10; ++k) bomb += ", *" + prev;
    bomb += "]\n";
    prev = name;
  }
  struct Case {
    std::string name, text, expected;
  } cases[] = {
      {"bomb", bomb + "launch:\n  parts: [{name: a, exec: [true]}]\n", "aliases"},
      {"deep", "launch:\n  parts: " + std::string(100000, '[') + std::string(100000, ']') + "\n", "nested more than 100 levels deep"},
      {"two", "launch:\n  parts: [{name: a, exec: [true]}]\n---\nlaunch: {}\n", "a second YAML document ('---'); a launch file holds one"},
      {"empty", "launch:\n  parts: []\n", "2:10: 'parts' is empty; list at least one {name, config | exec, ...}"},
  };
  for (const auto& c : cases) {
    const std::string f = s.write(c.name + ".yaml", c.text);
    Child l(launch(f, {"--dry-run"}));
    EXPECT_EQ(l.wait(30000ms), 1) << c.name << ": " << l.err();
    EXPECT_NE(l.err().find(f + ":"), std::string::npos) << c.name << ": no location: " << l.err();
    EXPECT_NE(l.err().find(c.expected), std::string::npos) << c.name << ": expected '" << c.expected << "', got:\n" << l.err();
    EXPECT_EQ(l.err().find("got a list"), std::string::npos) << l.err();
  }
}

TEST(LaunchHostile, ARequiredPartEndingWith0IsNamedAndGivesTheExitCode) {
  Scratch s;
  for (int code : {0, 4}) {
    const std::string f = s.write("l.yaml", "launch:\n  parts:\n    - {name: a, exec: [sh, -c, 'exit " + std::to_string(code) +
                                                "']}\n    - {name: b, exec: [sleep, '60']}\n");
    Child l(launch(f));
    ASSERT_EQ(l.wait(30000ms), code) << l.err();
    const std::string said = code == 0 ? "mca launch: exit code 0, of the required part that ended: a (exit code 0)"
                                       : "mca launch: exit code 4, of the first part that failed: a (exit code 4)";
    EXPECT_NE(l.err().find(said), std::string::npos) << l.err();
    EXPECT_EQ(l.err().find("failed: b"), std::string::npos) << l.err();
  }
}

TEST(LaunchHostile, WhatAPartLeavesInItsGroupIsKilledAndSaid) {
  Scratch s;
  const std::string f = s.write("l.yaml", "launch:\n  parts:\n    - {name: a, exec: [sh, -c, 'sleep 40 & echo bg $!; exit 0']}\n");
  Child l(launch(f));
  ASSERT_EQ(l.wait(30000ms), 0) << l.err();
  const pid_t bg = pid_after(l.out(), "bg");
  ASSERT_GT(bg, 0) << l.out();
  // named by its pid and command: "sleep", or "sh" when it was killed before its exec
  EXPECT_NE(l.err().find("killed what a left behind in its process group: pid " + std::to_string(bg) + " ("), std::string::npos)
      << l.err();
  EXPECT_TRUE(state_becomes(bg, gone)) << "the background sleep lives on";
}

TEST(LaunchHostile, WhatEscapesItsGroupIsFoundAsASubreaperAndKilled) {
  Scratch s;
  // setsid: the sleep leaves the part's group and session; its parent ends at once
  // (the part ends once the sleep has left its group)
  const std::string f = s.write("l.yaml", R"~(launch:
  parts:
    - {name: a, exec: [sh, -c, 'setsid sleep 40 & echo bg $!; while [ "$(cut -d" " -f5 /proc/$!/stat)" = "$(cut -d" " -f5 /proc/$$/stat)" ]; do :; done']}
)~");
  Child l(launch(f));
  ASSERT_EQ(l.wait(30000ms), 0) << l.err();
  const pid_t bg = pid_after(l.out(), "bg");
  ASSERT_GT(bg, 0) << l.out();
  EXPECT_NE(l.err().find("outside their groups: pid " + std::to_string(bg) + " ("), std::string::npos) << l.err();
  EXPECT_TRUE(state_becomes(bg, gone)) << "the escaped sleep lives on";
}

TEST(LaunchHostile, SigquitStopsEveryPartLikeSigterm) {
  Scratch s;
  const std::string f = s.write("l.yaml", "launch:\n  parts:\n    - {name: a, exec: [sh, -c, 'sleep 60 & echo bg $!; wait']}\n");
  Child l(launch(f));
  ASSERT_TRUE(l.wait_for("bg ", 30000ms, true)) << l.err();
  ASSERT_TRUE(l.wait_for("\n", 30000ms, true));
  const pid_t bg = pid_after(l.out(), "bg");
  ASSERT_GT(bg, 0) << l.out();
  ::kill(l.pid(), SIGQUIT);
  l.wait(30000ms);
  EXPECT_NE(l.err().find("mca launch: SIGQUIT: stopping every part"), std::string::npos) << l.err();
  EXPECT_TRUE(state_becomes(bg, gone)) << "a part's child lives on after SIGQUIT";
}

TEST(LaunchHostile, CtrlZStopsThePartsAndFgContinuesThem) {
  Scratch s;
  const std::string f = s.write("l.yaml", "launch:\n  parts:\n    - {name: a, exec: [sleep, '60']}\n");
  Child l(launch(f));
  ASSERT_TRUE(l.wait_for("mca launch: started a (pid ", 30000ms)) << l.err();
  ASSERT_TRUE(l.wait_for("\n", 30000ms));
  const pid_t part = pid_after(l.err(), "started a \\(pid");
  ASSERT_GT(part, 0) << l.err();
  ::kill(l.pid(), SIGTSTP);
  EXPECT_TRUE(state_becomes(part, [](char c) { return c == 'T'; })) << "the part did not stop";
  EXPECT_TRUE(state_becomes(l.pid(), [](char c) { return c == 'T'; })) << "the launcher did not stop";
  ::kill(l.pid(), SIGCONT);
  EXPECT_TRUE(state_becomes(part, [](char c) { return c == 'S' || c == 'R'; })) << "the part did not go on";
  ::kill(l.pid(), SIGINT);
  EXPECT_EQ(l.wait(30000ms), 130) << l.err();  // sleep ends by the SIGINT passed on
}

// Killed with SIGKILL, the launcher can do nothing: its guard ends the parts' groups, also the
// processes the parent-death signal does not reach.
TEST(LaunchHostile, ALauncherKilledWithSigkillLeavesNoPartsChildrenBehind) {
  Scratch s;
  const std::string f = s.write("l.yaml", "launch:\n  parts:\n    - {name: a, exec: [sh, -c, 'sleep 60 & echo bg $!; wait']}\n");
  Child l(launch(f));
  ASSERT_TRUE(l.wait_for("bg ", 30000ms, true)) << l.err();
  ASSERT_TRUE(l.wait_for("\n", 30000ms, true));
  const pid_t bg = pid_after(l.out(), "bg");
  ASSERT_GT(bg, 0) << l.out();
  ::kill(l.pid(), SIGKILL);
  EXPECT_EQ(l.wait(30000ms), 128 + SIGKILL);
  EXPECT_TRUE(state_becomes(bg, gone)) << "a part's child lives on after SIGKILL to the launcher";
  ::kill(bg, SIGKILL);  // whatever the outcome, nothing is left
}
