// tools/robot_sim against the unmodified robot part (config/grasp_robot.yaml): the cameras,
// the WSG 50 and the DSACON32 at their protocols on loopback ports that robot_sim picks free
// (so tests in parallel do not collide); the part's addresses are set to what robot_sim says.
// The test waits on the processes' lines and exits, never a fixed sleep; every wait is bounded.
#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

#include "../dds/child.h"
#include "cli_support.h"

namespace {

using mca::test::Child;
using namespace std::chrono_literals;

// The vision part's plan for config/scenes/two_objects.yaml (its Table 1, G1 and G2): where
// the arm, which has no driver, holds the fingers.
const char* kPlan = "0.0353,-0.0154,0.6872,-0.0490,0.0118,0.6676";
constexpr double kTolerance = 1.5;  // config/grasp_robot.yaml's controller tolerance_mm

std::string after(const std::string& text, const std::string& key) {
  const size_t at = text.find(key);
  if (at == std::string::npos) return "";
  const size_t end = text.find('\n', at);
  return text.substr(at + key.size(), end - at - key.size());
}

struct RobotRun {
  std::string part_out, part_err, robot_out;
  int part_code = -1, robot_code = -1;
  double first = -1, last = -1;  // robot_sim's true contact error
};

// robot_sim with free ports, then the robot part for `duration` against it; robot_sim is
// stopped (SIGINT) when the part has ended and reports the ground truth.
RobotRun run_against_robot_sim(const std::vector<std::string>& robot_args, const std::string& duration) {
  RobotRun r;
  std::vector<std::string> argv = {MCA_ROBOT_SIM, "--scene", "config/scenes/two_objects.yaml", "--rig", "config/calib/sim_rig.yaml",
                                   "--left-port", "0", "--right-port", "0", "--wsg-port", "0", "--dsacon-port", "0"};
  argv.insert(argv.end(), robot_args.begin(), robot_args.end());
  Child robot(argv);
  if (!robot.wait_for("robot_sim: ready", 60s, true)) {
    ADD_FAILURE() << "robot_sim did not get ready:\n" << robot.out() << robot.err();
    return r;
  }
  const std::string& o = robot.out();
  Child part({MCA_TOOL, "run", "config/grasp_robot.yaml", "-d", duration, "-s", "vision.cam_left.source=" + after(o, "left camera: "), "-s",
              "vision.cam_right.source=" + after(o, "right camera: "), "-s", "hand.gripper.address=" + after(o, "wsg50: "), "-s",
              "hand.tactile.address=" + after(o, "dsacon32: ")});
  r.part_code = part.wait(240s);
  r.part_out = part.out(), r.part_err = part.err();
  robot.kill_group(SIGINT);
  r.robot_code = robot.wait(60s);
  r.robot_out = robot.out();
  std::smatch m;
  if (std::regex_search(r.robot_out, m, std::regex("true contact error at the first contact ([0-9.]+) mm, at the end ([0-9.]+) mm")))
    r.first = std::stod(m[1]), r.last = std::stod(m[2]);
  return r;
}

TEST(RobotSim, TheRobotPartReachesHoldWithTheTrueErrorWithinTolerance) {
  const RobotRun r = run_against_robot_sim({"--grasp", kPlan}, "15s");
  ASSERT_EQ(r.part_code, 0) << r.part_err << r.part_out;
  EXPECT_NE(r.part_out.find("grasp controller ended in 'hold'"), std::string::npos)
      << r.part_out << r.part_err << "--- robot_sim (the ground truth):\n" << r.robot_out;
  // the cameras delivered stereo pairs, the drivers stayed connected
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.part_out, m, std::regex("vision.pair: pairs ([0-9]+)"))) << r.part_out;
  EXPECT_GT(std::stoi(m[1]), 100);
  EXPECT_NE(r.part_out.find("hand.gripper: state updates"), std::string::npos);
  EXPECT_EQ(r.robot_code, 0) << r.robot_out;
  ASSERT_GE(r.last, 0) << "robot_sim saw no contact:\n" << r.robot_out;
  EXPECT_LE(r.last, kTolerance) << r.robot_out;
  EXPECT_NE(r.robot_out.find("3-D planning error"), std::string::npos) << r.robot_out;
}

// The same with the arm 4 mm off along the object: the contact offset reaches the part through
// the DSACON32 frames, the controller measures it, and, with no arm to correct it, fails.
TEST(RobotSim, AGraspOffByMoreThanTheToleranceFailsAndTheTruthSaysSo) {
  const RobotRun r = run_against_robot_sim({"--grasp", kPlan, "--error-u", "4"}, "10s");
  ASSERT_EQ(r.part_code, 0) << r.part_err << r.part_out;
  EXPECT_NE(r.part_out.find("grasp controller ended in 'fail'"), std::string::npos) << r.part_out << r.part_err;
  ASSERT_GE(r.last, 0) << r.robot_out;
  EXPECT_GT(r.last, kTolerance) << r.robot_out;
  EXPECT_GT(r.first, 3.0) << r.robot_out;
}

TEST(RobotSim, HelpAndBadArguments) {
  using mca::test::run;
  const auto help = run(std::string(MCA_ROBOT_SIM) + " --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("Usage: robot_sim"), std::string::npos) << help.out;
  const auto bad_grasp = run(std::string(MCA_ROBOT_SIM) + " --grasp 1,2,3");
  EXPECT_EQ(bad_grasp.code, 2);
  EXPECT_NE(bad_grasp.out.find("six numbers"), std::string::npos) << bad_grasp.out;
  EXPECT_EQ(run(std::string(MCA_ROBOT_SIM) + " --wsg-port 70000").code, 2);
  const auto missing = run(std::string(MCA_ROBOT_SIM) + " --scene config/scenes/no_such_scene.yaml --left-port 0 --right-port 0 --wsg-port 0 --dsacon-port 0");
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.out.find("no_such_scene"), std::string::npos) << missing.out;
  // grasp points that miss every object
  const auto miss = run(std::string(MCA_ROBOT_SIM) + " --grasp 0.3,0.2,0.6,0.32,0.2,0.6 --left-port 0 --right-port 0 --wsg-port 0 --dsacon-port 0");
  EXPECT_EQ(miss.code, 1);
  EXPECT_NE(miss.out.find("off every object"), std::string::npos) << miss.out;
}

}  // namespace
