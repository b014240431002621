// The grasp loop in one simulated world (issue: grasp loop fidelity): the gripper closes on the
// true object at the 3-D points the vision planned, so errors of the vision side become real
// contact offsets, which the tactile-visual match (eq. 14) measures and the controller
// corrects. Simulated clock, deterministic. Each experiment perturbs only what the vision
// uses (its calibration); the world (scene and true cameras) stays true.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "mca/config.h"
#include "support/source_path.h"
#include "vision/stereo_rig.h"

using namespace mca;
namespace fs = std::filesystem;

namespace {

struct Tmp {
  fs::path dir = fs::temp_directory_path() / ("mca_world_" + std::to_string(getpid()) + "_" + std::to_string(n()++));
  Tmp() { fs::create_directories(dir); }
  ~Tmp() { fs::remove_all(dir); }
  static int& n() {
    static int k = 0;
    return k;
  }
};

struct Outcome {
  double planning_error = -1;  // mm, mean |T - P| of the commanded points (gripper ground truth)
  double first_true = -1;      // mm, true contact offset when the first measurement was made
  double first_measured = -1;  // mm, the first measured grasp error
  double final_true = -1;      // mm
  double corrections = 0;
  double state = -1;
};

Outcome run_grasp(const std::vector<std::string>& sets, const fs::path& out) {
  LoadOptions o;
  o.sets = sets;
  o.sets.push_back("vision.overlay.output_dir=" + (out / "ov").string());
  o.sets.push_back("hand.heatmap.output_dir=" + (out / "hm").string());
  o.sets.push_back("hand.gripper.error_u_mm=0");  // no injected positioning error: vision's errors only
  auto part = load_part(mca::test::source_path("config/grasp_part.yaml"), o);
  part->use_sim_clock(true);
  Observer& obs = part->observe("hand", {"hand.gripper.so.plan_error", "hand.gripper.so.true_error", "hand.controller.so.grasp_error",
                                         "hand.controller.so.corrections", "hand.controller.so.state"},
                                1 << 12);
  part->start();
  part->run_for(std::chrono::seconds(4));
  part->stop();
  Outcome r;
  uint64_t cycle;
  TimePoint time;
  std::vector<double> v;
  while (obs.pop(cycle, time, v)) {
    if (v[0] >= 0 && r.planning_error < 0) r.planning_error = v[0];
    if (r.first_measured < 0 && v[2] >= 0) r.first_measured = v[2], r.first_true = v[1];
    r.final_true = v[1];
    r.corrections = v[3];
    r.state = v[4];
  }
  std::cout << "[ figures  ] planning error " << r.planning_error << " mm, first measured " << r.first_measured << " mm (true "
            << r.first_true << " mm), final true " << r.final_true << " mm after " << r.corrections << " correction(s), state "
            << r.state << "\n";
  return r;
}

// A copy of the simulated head's calibration with one change, as the vision would use it.
std::string perturbed_rig(const fs::path& dir, double right_cx_px, double baseline_scale) {
  vision::StereoRig rig = vision::StereoRig::load(mca::test::source_path("config/calib/sim_rig.yaml"));
  rig.M2(0, 2) += right_cx_px;
  rig.T *= baseline_scale;
  rig.derive();
  const std::string path = (dir / "perturbed_rig.yml").string();
  rig.save(path);
  return path;
}

}  // namespace

TEST(GraspWorld, WithoutErrorsNothingIsCorrected) {
  Tmp t;
  Outcome r = run_grasp({}, t.dir);
  EXPECT_EQ(r.state, 5.0) << "hold";
  EXPECT_GE(r.planning_error, 0.0);
  EXPECT_LT(r.planning_error, 2.0) << "the vision's 3-D points lie on the true object";
  EXPECT_LT(r.first_measured, 1.0) << "the measured error stays below the tolerance";
  EXPECT_EQ(r.corrections, 0.0);
  EXPECT_LT(r.final_true, 1.0);
}

TEST(GraspWorld, RightPrincipalPointOffByThreePixelsIsMeasuredAndCorrected) {
  Tmp t;
  Outcome r = run_grasp({"vision.matcher.calibration=" + perturbed_rig(t.dir, 3.0, 1.0)}, t.dir);
  EXPECT_GT(r.planning_error, 10.0) << "3 px of disparity put the 3-D points centimetres off";
  EXPECT_GT(r.first_true, 5.0) << "so the fingers land off the true grasp points";
  EXPECT_GT(r.first_measured, 3.0) << "and the tactile-visual match sees it";
  EXPECT_GE(r.corrections, 1.0);
  EXPECT_EQ(r.state, 5.0) << "hold";
  EXPECT_LT(r.final_true, 1.0) << "corrected to under 1 mm of the true grasp points";
}

TEST(GraspWorld, BaselineTwoPercentLongIsMeasuredAndCorrected) {
  Tmp t;
  Outcome r = run_grasp({"vision.matcher.calibration=" + perturbed_rig(t.dir, 0.0, 1.02)}, t.dir);
  EXPECT_GT(r.planning_error, 5.0);
  EXPECT_GT(r.first_true, 5.0);
  EXPECT_GT(r.first_measured, 3.0);
  EXPECT_GE(r.corrections, 1.0);
  EXPECT_EQ(r.state, 5.0) << "hold";
  EXPECT_LT(r.final_true, 1.0);
}
