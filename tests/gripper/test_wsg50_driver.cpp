// gripper.Wsg50 against the WSG 50 simulator over loopback TCP: homing, following an opening,
// grasping a part and releasing it, automatic updates, and every fault - a dropped
// connection, replies that come late, bad CRCs, error replies, a fast stop - seen on SO,
// said on stderr and in the summary, with the gripper put into its safe state and no new
// motion sent on stale state.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <sstream>

#include "gripper/wsg50_protocol.h"
#include "gripper/wsg50_sim.h"
#include "rig.h"

using namespace mca;
using namespace mca::gripper;
using mca::test::GripperRig;
using Clock = std::chrono::steady_clock;

namespace {
Wsg50SimConfig part_of(double width) {
  Wsg50SimConfig c;
  c.part_width = width;
  return c;
}
std::string summary_of(const Part& p) {
  std::ostringstream s;
  p.print_summary(s);
  return s.str();
}
}  // namespace

TEST(Wsg50Driver, HomesOnConnectAndStreamsTheState) {
  Wsg50Simulator sim(part_of(0));
  sim.start();
  GripperRig rig(sim.address());
  ASSERT_TRUE(rig.run_until([&] { return rig.ready(); })) << "fault " << rig.so("fault") << ", last_error " << rig.so("last_error");
  EXPECT_TRUE(sim.snapshot().homed);
  EXPECT_NEAR(rig.so("opening"), 110.0, 1e-3);
  EXPECT_EQ(rig.so("connected"), 1.0);
  EXPECT_GE(rig.so("state_age_ms"), 0.0);
  EXPECT_LE(rig.so("state_age_ms"), 100.0);
  // automatic updates keep coming without a command from the loop
  const double u0 = rig.so("updates"), commands = double(sim.snapshot().commands);
  ASSERT_TRUE(rig.run_until([&] { return rig.so("updates") >= u0 + 20; }));
  EXPECT_EQ(double(sim.snapshot().commands), commands) << "updates are pushed, not polled";
  EXPECT_GT(rig.so("round_trip_ms"), 0.0);
  rig.part.stop();
  sim.stop();
}

TEST(Wsg50Driver, FollowsTheOpeningTarget) {
  Wsg50Simulator sim(part_of(0));
  sim.start();
  GripperRig rig(sim.address());
  ASSERT_TRUE(rig.run_until([&] { return rig.ready(); }));
  rig.ci("speed", 200);
  rig.ci("opening", 40);
  bool moving_seen = false;
  ASSERT_TRUE(rig.run_until([&] {
    moving_seen |= rig.so("speed") > 50;
    return std::abs(rig.so("opening") - 40) < 0.05 && rig.so("speed") == 0;
  })) << "opening " << rig.so("opening");
  EXPECT_TRUE(moving_seen) << "the speed shows the motion";
  EXPECT_NEAR(sim.snapshot().width, 40.0, 0.05);
  EXPECT_EQ(rig.so("safe"), 0.0);
  rig.part.stop();
  sim.stop();
}

TEST(Wsg50Driver, GraspsAPartAtTheForceLimitAndReleasesIt) {
  Wsg50SimConfig c = part_of(30);
  c.part_stiffness = 4;
  Wsg50Simulator sim(c);
  sim.start();
  GripperRig rig(sim.address());
  ASSERT_TRUE(rig.run_until([&] { return rig.ready(); }));
  rig.ci("force_limit", 12);
  rig.ci("speed", 150);
  rig.ci("opening", 30);  // the part's nominal width
  rig.ci("command", 1);   // grasp
  ASSERT_TRUE(rig.run_until([&] { return rig.so("grasp_state") == 4; })) << "grasp state " << rig.so("grasp_state");
  ASSERT_TRUE(rig.run_until([&] { return std::abs(rig.so("force") - 12) < 0.05; })) << "force " << rig.so("force");
  EXPECT_NEAR(rig.so("opening"), 30 - 12 / 4.0, 0.05) << "the fingers stop where the part's force reaches the limit";
  EXPECT_EQ(sim.snapshot().force_limit, 12.0);
  EXPECT_EQ(rig.so("error_replies"), 0.0);
  rig.ci("opening", 80);
  rig.ci("command", 2);  // release
  ASSERT_TRUE(rig.run_until([&] { return std::abs(rig.so("opening") - 80) < 0.05 && rig.so("grasp_state") == 0; }))
      << "opening " << rig.so("opening") << ", grasp state " << rig.so("grasp_state");
  EXPECT_EQ(rig.so("force"), 0.0);
  rig.part.stop();
  sim.stop();
}

TEST(Wsg50Driver, AGraspWithoutAPartSaysSoWithoutAFault) {
  Wsg50Simulator sim(part_of(0));
  sim.start();
  GripperRig rig(sim.address());
  ASSERT_TRUE(rig.run_until([&] { return rig.ready(); }));
  rig.ci("speed", 300);
  rig.ci("opening", 20);
  rig.ci("command", 1);
  ASSERT_TRUE(rig.run_until([&] { return rig.so("grasp_state") == 2; })) << "grasp state " << rig.so("grasp_state");
  rig.run_until([&] { return false; }, 100);
  EXPECT_EQ(rig.so("safe"), 0.0) << "no part found is a result, not a fault";
  EXPECT_EQ(rig.so("error_replies"), 0.0);
  EXPECT_NEAR(rig.so("opening"), 0.0, 0.05);
  rig.part.stop();
  sim.stop();
}

TEST(Wsg50Driver, DropIsSeenAndReconnected) {
  Wsg50Simulator sim(part_of(0));
  sim.start();
  GripperRig rig(sim.address());
  ASSERT_TRUE(rig.run_until([&] { return rig.ready(); }));
  testing::internal::CaptureStderr();
  sim.set_fault(Wsg50Fault::kDrop);
  ASSERT_TRUE(rig.run_until([&] { return rig.so("safe") == 1 && rig.so("valid") == 0; }));
  ASSERT_TRUE(rig.run_until([&] { return rig.ready() && rig.so("reconnects") >= 1; })) << "fault " << rig.so("fault");
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("hand.gripper: safe state (stop): disconnected"), std::string::npos) << err;
  EXPECT_NE(err.find("left the safe state"), std::string::npos) << err;
  EXPECT_EQ(sim.snapshot().connections, 2u);
  EXPECT_EQ(sim.snapshot().homed, true);
  rig.part.stop();
  const std::string h = summary_of(rig.part);
  EXPECT_NE(h.find("hand.gripper: state updates "), std::string::npos) << h;
  EXPECT_NE(h.find("reconnects 1"), std::string::npos) << h;
  EXPECT_NE(h.find("safe states 1"), std::string::npos) << h;
  sim.stop();
}

TEST(Wsg50Driver, LateRepliesAreATimeoutAndTheStateGoesInvalid) {
  Wsg50SimConfig c = part_of(0);
  c.delay_ms = 1000;  // far beyond timeout_ms
  Wsg50Simulator sim(c);
  sim.start();
  GripperRig rig(sim.address());
  ASSERT_TRUE(rig.run_until([&] { return rig.ready(); }));
  testing::internal::CaptureStderr();
  sim.set_fault(Wsg50Fault::kDelay);
  ASSERT_TRUE(rig.run_until([&] { return rig.so("timeouts") >= 1 && rig.so("safe") == 1 && rig.so("valid") == 0; }));
  sim.set_fault(Wsg50Fault::kNone);
  ASSERT_TRUE(rig.run_until([&] { return rig.ready(); }, 8000)) << "fault " << rig.so("fault");
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_TRUE(err.find("state stale") != std::string::npos || err.find("timeout") != std::string::npos) << err;
  rig.part.stop();
  sim.stop();
}

TEST(Wsg50Driver, BadCrcsAreCountedAndMakeItSafe) {
  Wsg50Simulator sim(part_of(0));
  sim.start();
  GripperRig rig(sim.address());
  ASSERT_TRUE(rig.run_until([&] { return rig.ready(); }));
  testing::internal::CaptureStderr();
  sim.set_fault(Wsg50Fault::kBadCrc, 7);
  ASSERT_TRUE(rig.run_until([&] { return rig.so("crc_errors") >= 3 && rig.so("safe") == 1; }));
  EXPECT_EQ(rig.so("fault"), 4.0) << "bad CRC";
  sim.set_fault(Wsg50Fault::kNone);
  ASSERT_TRUE(rig.run_until([&] { return rig.ready(); }));
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("safe state (stop): bad CRC"), std::string::npos) << err;
  rig.part.stop();
  EXPECT_NE(summary_of(rig.part).find("crc errors "), std::string::npos);
  sim.stop();
}

TEST(Wsg50Driver, AnErrorReplyIsNamedAndMakesItSafeUntilTheStateIsFresh) {
  Wsg50Simulator sim(part_of(0));
  sim.start();
  GripperRig rig(sim.address(), {"recover_ms=300"});
  ASSERT_TRUE(rig.run_until([&] { return rig.ready(); }));
  testing::internal::CaptureStderr();
  sim.set_fault(Wsg50Fault::kErrorReply, 1);
  rig.ci("speed", 200);
  rig.ci("opening", 50);
  ASSERT_TRUE(rig.run_until([&] { return rig.so("error_replies") >= 1 && rig.so("safe") == 1; }));
  EXPECT_EQ(rig.so("last_error"), double(wsg::E_CMD_FAILED));
  EXPECT_EQ(rig.so("fault"), 6.0);
  EXPECT_NEAR(sim.snapshot().width, 110, 1e-3) << "the refused motion did not happen";
  // fresh state again for recover_ms: the link leaves the safe state, and "follow" moves to the
  // target on state measured after it
  ASSERT_TRUE(rig.run_until([&] { return std::abs(rig.so("opening") - 50) < 0.05; })) << "safe " << rig.so("safe");
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("the gripper answered E_CMD_FAILED to pre-position"), std::string::npos) << err;
  rig.part.stop();
  EXPECT_NE(summary_of(rig.part).find("error replies 1 (last E_CMD_FAILED)"), std::string::npos) << summary_of(rig.part);
  sim.stop();
}

TEST(Wsg50Driver, FastStopHoldsEveryMotionUntilAcknowledged) {
  Wsg50Simulator sim(part_of(0));
  sim.start();
  GripperRig rig(sim.address());
  ASSERT_TRUE(rig.run_until([&] { return rig.ready(); }));
  testing::internal::CaptureStderr();
  sim.set_fault(Wsg50Fault::kFastStop);
  ASSERT_TRUE(rig.run_until([&] { return rig.so("fast_stop") == 1 && rig.so("safe") == 1; }));
  EXPECT_EQ(rig.so("fault"), 7.0);
  const uint64_t commands = sim.snapshot().commands;
  rig.ci("opening", 60);
  const double u0 = rig.so("updates");
  ASSERT_TRUE(rig.run_until([&] { return rig.so("updates") > u0 + 30; }));
  EXPECT_EQ(sim.snapshot().commands, commands) << "no motion sent while fast-stopped";
  EXPECT_NEAR(sim.snapshot().width, 110, 1e-3);
  rig.ci("command", 5);  // acknowledge
  ASSERT_TRUE(rig.run_until([&] { return rig.so("fast_stop") == 0 && rig.so("safe") == 0; }));
  EXPECT_FALSE(sim.snapshot().fast_stopped);
  rig.ci("command", 0);  // follow again
  ASSERT_TRUE(rig.run_until([&] { return std::abs(rig.so("opening") - 60) < 0.05; }));
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("fast stop (acknowledge with command 5)"), std::string::npos) << err;
  EXPECT_NE(err.find("fast stop acknowledged"), std::string::npos) << err;
  rig.part.stop();
  EXPECT_NE(summary_of(rig.part).find("fast stops 1"), std::string::npos);
  sim.stop();
}

// Stale state (replies held back, the link itself not yet timed out): the safe action runs
// - stop halts a motion under way, keep sends nothing (the part stays held), open opens -
// and no motion of the loop's is sent.
class Wsg50SafeAction : public ::testing::TestWithParam<const char*> {};

TEST_P(Wsg50SafeAction, OnStaleState) {
  const std::string action = GetParam();
  Wsg50SimConfig c = part_of(30);
  c.delay_ms = 3000;
  Wsg50Simulator sim(c);
  sim.start();
  GripperRig rig(sim.address(), {"safe_action=" + action, "timeout_ms=8000", "max_state_age=50", "open_width=90"});
  ASSERT_TRUE(rig.run_until([&] { return rig.ready(); }));
  rig.ci("force_limit", 10);
  if (action == "stop") {  // a slow motion under way
    rig.ci("speed", 10);
    rig.ci("opening", 40);
    ASSERT_TRUE(rig.run_until([&] { return sim.snapshot().width < 108; }));
  } else {  // a part held
    rig.ci("speed", 100);
    rig.ci("opening", 30);
    rig.ci("command", 1);
    ASSERT_TRUE(rig.run_until([&] { return rig.so("grasp_state") == 4; }));
  }
  sim.set_fault(Wsg50Fault::kDelay);
  ASSERT_TRUE(rig.run_until([&] { return rig.so("valid") == 0 && rig.so("safe") == 1; }));
  EXPECT_EQ(rig.so("fault"), 5.0) << "stale state";
  const uint64_t commands = sim.snapshot().commands;
  rig.ci("command", 0);
  rig.ci("opening", 10);  // a new motion on stale state: must not be sent
  if (action == "open") {
    ASSERT_TRUE(rig.run_until([&] { return std::abs(sim.snapshot().width - 90) < 0.05; })) << "width " << sim.snapshot().width;
    EXPECT_EQ(sim.snapshot().force, 0.0);
  } else if (action == "stop") {
    ASSERT_TRUE(rig.run_until([&] { return sim.snapshot().speed == 0; })) << "the motion stops";
    const double w = sim.snapshot().width;
    rig.run_until([] { return false; }, 300);
    EXPECT_EQ(sim.snapshot().width, w) << "and stays stopped";
    EXPECT_GT(w, 45) << "short of its target";
  } else {
    const double w = sim.snapshot().width;
    rig.run_until([] { return false; }, 300);
    EXPECT_EQ(sim.snapshot().commands, commands) << "keep: nothing sent";
    EXPECT_EQ(sim.snapshot().width, w);
    EXPECT_EQ(sim.snapshot().grasp_state, 4) << "the part stays held";
    EXPECT_NEAR(sim.snapshot().force, 10, 0.05);
  }
  EXPECT_GT(sim.snapshot().width, 20) << "never the motion to 10 mm";
  rig.part.stop();
  sim.stop();
}

INSTANTIATE_TEST_SUITE_P(Actions, Wsg50SafeAction, ::testing::Values("stop", "keep", "open"),
                         [](const ::testing::TestParamInfo<const char*>& i) { return std::string(i.param); });

TEST(Wsg50Driver, NoGripperMeansConnectFaultsAndAPromptStop) {
  GripperRig rig("tcp:127.0.0.1:1");  // nothing listens on port 1
  testing::internal::CaptureStderr();
  ASSERT_TRUE(rig.run_until([&] { return rig.so("fault") == 1; }, 3000));
  EXPECT_EQ(rig.so("connected"), 0.0);
  EXPECT_EQ(rig.so("valid"), 0.0);
  EXPECT_EQ(rig.so("safe"), 1.0);
  const auto t0 = Clock::now();
  rig.part.stop();
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(2));
  const std::string err = testing::internal::GetCapturedStderr();
  const std::string line = "hand.gripper: safe state (stop): cannot connect";
  EXPECT_NE(err.find(line), std::string::npos) << err;
  EXPECT_EQ(err.find(line, err.find(line) + 1), std::string::npos) << "said once: " << err;
}

TEST(Wsg50Driver, StopDoesNotHangOnASilentGripper) {
  Wsg50SimConfig c = part_of(0);
  c.delay_ms = 30000;
  Wsg50Simulator sim(c);
  sim.start();
  GripperRig rig(sim.address(), {"timeout_ms=20000"});
  ASSERT_TRUE(rig.run_until([&] { return rig.ready(); }));
  sim.set_fault(Wsg50Fault::kDelay);
  rig.ci("opening", 20);
  rig.run_until([&] { return rig.so("valid") == 0; });
  const auto t0 = Clock::now();
  rig.part.stop();
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(2));
  sim.stop();
}

TEST(Wsg50Driver, BadAddressIsAConfigError) {
  Part part("t");
  part.add_loop("hand", LoopConfig{std::chrono::milliseconds(5)});
  part.add_group("hand", "hand").add("gripper", Registry::instance().find_module("gripper.Wsg50")->make(), "gripper.Wsg50");
  part.set_initial_parameter("hand.gripper.address", "127.0.0.1");
  try {
    part.build();
    FAIL() << "accepted an address without tcp:HOST:PORT";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("expected 'tcp:HOST:PORT'"), std::string::npos) << e.what();
  }
}

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

namespace {
// Starts tools/wsg50_sim with `args`; returns its pid and its stdout.
pid_t spawn(std::vector<std::string> args, int& out_fd) {
  int out[2];
  if (pipe(out) != 0) return -1;
  pid_t pid = fork();
  if (pid == 0) {
    dup2(out[1], 1);
    close(out[0]);
    std::vector<char*> argv{const_cast<char*>(MCA_WSG50_SIM)};
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(MCA_WSG50_SIM, argv.data());
    _exit(127);
  }
  close(out[1]);
  out_fd = out[0];
  return pid;
}
std::string read_line(int fd) {
  std::string line;
  char ch;
  while (read(fd, &ch, 1) == 1 && ch != '\n') line += ch;
  return line;
}
}  // namespace

TEST(Wsg50Tool, HelpSaysHowToUseIt) {
  int fd;
  pid_t pid = spawn({"--help"}, fd);
  ASSERT_GT(pid, 0);
  const std::string first = read_line(fd);
  int status = 0;
  waitpid(pid, &status, 0);
  close(fd);
  EXPECT_EQ(first.rfind("Usage: wsg50_sim", 0), 0u) << first;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  pid = spawn({"--fault", "sparks"}, fd);
  waitpid(pid, &status, 0);
  close(fd);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << "an unknown fault is refused";
}

TEST(Wsg50Tool, TheDriverGraspsAgainstTheSimulatorExecutable) {
  int fd;
  pid_t pid = spawn({"--port", "0", "--part-width", "25", "--seconds", "60"}, fd);
  ASSERT_GT(pid, 0);
  const std::string line = read_line(fd);
  const size_t at = line.find("tcp:");
  ASSERT_NE(at, std::string::npos) << "simulator said: " << line;
  {
    GripperRig rig(line.substr(at));
    ASSERT_TRUE(rig.run_until([&] { return rig.ready(); }));
    rig.ci("force_limit", 8);
    rig.ci("speed", 200);
    rig.ci("opening", 25);
    rig.ci("command", 1);
    ASSERT_TRUE(rig.run_until([&] { return rig.so("grasp_state") == 4 && std::abs(rig.so("force") - 8) < 0.05; }))
        << "grasp state " << rig.so("grasp_state") << ", force " << rig.so("force");
    rig.part.stop();
  }
  kill(pid, SIGTERM);
  const std::string last = read_line(fd);
  int status = 0;
  waitpid(pid, &status, 0);
  close(fd);
  EXPECT_NE(last.find(" commands, 1 connection(s)"), std::string::npos) << last;
  EXPECT_NE(last.find("force 8 N"), std::string::npos) << last;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}
