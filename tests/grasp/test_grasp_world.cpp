// The grasp loop in one simulated world (issue: grasp loop fidelity): the gripper closes on the
// true object at the 3-D points the vision planned, so errors of the vision side become real
// contact offsets, which the tactile-visual match (eq. 14) measures and the controller
// corrects. Simulated clock, deterministic. Each experiment perturbs only what the vision
// uses (its calibration); the world (scene and true cameras) stays true.
#include <gtest/gtest.h>

#include "support/status_assert.h"
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "mca/config.h"
#include "mca/registry.h"
#include "sim/stereo_scene.h"
#include "vision/features.h"
#include "vision/grasp_plan.h"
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
  while (std::optional<Sample> s = obs.pop()) {
    const SampleValues& v = s->values;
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

// ---- one plan record on the real clock ----------------------------------------------------

namespace {
// Burns `ms` of CPU time in every vision cycle after the planner: a deliberately slow vision
// loop whose matches and plans arrive late and irregularly against the 5 ms hand loop.
class SlowVision : public Module {
 public:
  BlackboardReader<vision::GraspPlan> plan{this, "plan"};
  Parameter<double> ms{this, "ms", 20.0, ParamInfo().min(0).unit("ms").runtime()};
  SoElement spins{this, "spins"};
  void sense() override {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double, std::milli>(ms());
    double n = 0;
    while (std::chrono::steady_clock::now() < until) n += 1;
    spins.set(n);
  }
};
}  // namespace
MCA_REGISTER_MODULE(SlowVision, "test.SlowVision", "spins for ms in every cycle (a slow vision loop)")

// Every plan the hand works with is one frame's plan: the 3-D points the hand's matcher
// latched for frame f are exactly the points the vision loop matched in frame f, never
// frame f's pixels with another frame's points.
TEST(GraspWorld, EveryPlanTheHandSeesIsOneFramesPlanOnTheRealClock) {
  Tmp t;
  const std::string cfg = (t.dir / "slow.yaml").string();
  std::ofstream(cfg) << "part: slow_grasp\ninclude: " << mca::test::source_path("config/grasp_part.yaml")
                     << "\ngroups:\n  slow:\n    loop: vision\n    modules:\n      busy: {type: test.SlowVision, params: {ms: 20}}\n";
  LoadOptions o;
  o.sets = {"vision.overlay.output_dir=" + (t.dir / "ov").string(), "hand.heatmap.output_dir=" + (t.dir / "hm").string()};
  auto part = load_part(cfg, o);
  Observer& vis = part->observe("vision", {"vision.plan.so.frame", "vision.matcher.so.X0", "vision.matcher.so.Z0", "vision.matcher.so.X1",
                                           "vision.matcher.so.Z1", "vision.matcher.so.frame"},
                                1 << 12);
  Observer& hand = part->observe("hand", {"hand.matcher.so.plan_frame", "hand.matcher.so.X0", "hand.matcher.so.Z0", "hand.matcher.so.X1",
                                          "hand.matcher.so.Z1", "hand.controller.so.state"},
                                 1 << 14);
  std::map<double, std::array<double, 4>> by_frame;  // vision: frame -> its points
  size_t hand_samples = 0, checked = 0, mismatches = 0, changed_during_grasp = 0;
  std::set<double> frames_waiting, frames_grasping;
  double grasp_frame = -1;
  auto drain = [&] {
    while (std::optional<Sample> s = vis.pop()) {
      const SampleValues& v = s->values;
      if (v[0] > 0 && v[0] == v[5]) by_frame[v[0]] = {v[1], v[2], v[3], v[4]};  // the plan of the frame just matched
    }
    while (std::optional<Sample> s = hand.pop()) {
      const SampleValues& v = s->values;
      ++hand_samples;
      if (v[0] <= 0) continue;
      if (v[5] == 0) {
        frames_waiting.insert(v[0]);
      } else {  // a grasp is under way: the plan stays the one it started on
        frames_grasping.insert(v[0]);
        if (grasp_frame >= 0 && v[0] != grasp_frame) ++changed_during_grasp;
        grasp_frame = v[0];
      }
      auto it = by_frame.find(v[0]);
      if (it == by_frame.end()) continue;  // the vision sample of that frame was not drained yet
      ++checked;
      if (it->second != std::array<double, 4>{v[1], v[2], v[3], v[4]}) ++mismatches;
    }
  };
  // first no point is accepted (t = 0 px): the controller waits and the hand follows every
  // plan; then t = 2 px: a grasp starts on one plan and keeps it
  ASSERT_TRUE(mca::test::is_ok(part->set_parameter("vision.matcher.max_deviation_px", "0")));
  part->start();
  for (int i = 0; i < 40; ++i) {  // 2 s, draining as it runs (the rings are bounded)
    if (i == 20) {
      ASSERT_TRUE(mca::test::is_ok(part->set_parameter("vision.matcher.max_deviation_px", "2")));
    }
    part->run_for(std::chrono::milliseconds(50));
    drain();
  }
  part->stop();
  drain();
  std::cout << "[ figures  ] " << by_frame.size() << " vision plans, " << hand_samples << " hand cycles, " << checked
            << " checked against their frame, " << frames_waiting.size() << " frames followed while waiting, "
            << frames_grasping.size() << " during the grasp, " << mismatches << " inconsistent\n";
  EXPECT_GT(by_frame.size(), 10u) << "the vision loop ran";
  EXPECT_GT(checked, 100u) << "the hand saw plans";
  EXPECT_GE(frames_waiting.size(), 3u) << "while waiting the hand follows the newest plan";
  EXPECT_EQ(frames_grasping.size(), 1u) << "a grasp keeps the plan it started on";
  EXPECT_EQ(changed_during_grasp, 0u);
  EXPECT_EQ(mismatches, 0u) << "a plan the hand saw mixes frames";
}

// ---- segmentation error -------------------------------------------------------------------

namespace {
// The scene of the grasp part with a defocused head (a Gaussian point spread of 2 px), so that
// the grey threshold decides where the silhouette's edge lies.
std::string blurred_scene(const fs::path& dir) {
  const std::string path = (dir / "two_objects_blurred.yaml").string();
  std::ifstream in(mca::test::source_path("config/scenes/two_objects.yaml"));
  std::ofstream out(path);
  out << in.rdbuf() << "\nblur_px: 2.0\n";
  return path;
}
// How far the silhouette of the left image moves inwards with `threshold` against Otsu's:
// the area lost over the perimeter (px), on the clean rendering.
double shrink_px(const std::string& scene_file, int threshold) {
  sim::StereoScene scene(sim::SceneSpec::load(scene_file));
  vision::FeatureExtractor fx;
  vision::ObjectFeatures otsu, thr;
  vision::FeatureParams p;
  p.refine = false;
  fx.extract(scene.clean_left(), p, otsu);
  p.grey_threshold = threshold;
  fx.extract(scene.clean_left(), p, thr);
  double perimeter = 0;
  for (size_t i = 0; i < otsu.polygon.size(); ++i) perimeter += cv::norm(otsu.polygon[i] - otsu.polygon[(i + 1) % otsu.polygon.size()]);
  return (otsu.area - thr.area) / perimeter;
}
}  // namespace

TEST(GraspWorld, SegmentationThatShrinksTheSilhouetteIsMeasuredAndCorrected) {
  Tmp t;
  const std::string scene = blurred_scene(t.dir);
  const double shrink = shrink_px(scene, 160);
  std::cout << "[ figures  ] grey threshold 160 against Otsu's: the silhouette shrinks by " << shrink << " px\n";
  ASSERT_GT(shrink, 1.5);
  ASSERT_LT(shrink, 2.5);
  std::vector<std::string> sets = {"vision.head.scene=" + scene};
  for (const char* side : {"left", "right"}) {
    sets.push_back(std::string("vision.") + side + "_features.refine=false");  // pixel edges: the threshold decides
    sets.push_back(std::string("vision.") + side + "_features.grey_threshold=160");
  }
  Outcome r = run_grasp(sets, t.dir);
  EXPECT_GT(r.planning_error, 1.5) << "the shrunk silhouette moves the planned points";
  EXPECT_GT(r.first_true, 1.5) << "so the fingers land off the true grasp points";
  EXPECT_GE(r.corrections, 1.0) << "the match sees it";
  EXPECT_EQ(r.state, 5.0) << "hold";
  EXPECT_LT(r.final_true, 1.0);
}
