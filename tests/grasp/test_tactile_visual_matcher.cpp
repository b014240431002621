// grasp.TactileVisualMatcher alone, on one plan and one true contact per pad, with the contact
// patches that grip forces across the controller's band (2.4 to 3.6 N around its 3 N target)
// press into the pads: the measured offset follows the contact, not the force. The plan is the
// robot part's (config/grasp_robot.yaml): its frames file, the left camera of its calibration,
// the grasp points of config/scenes/two_objects.yaml, and the object's top edge through each
// point across the closing line as the region V.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "grasp/frames.h"
#include "mca/part.h"
#include "mca/registry.h"
#include "support/source_path.h"
#include "tactile/patch.h"
#include "vision/grasp_plan.h"
#include "vision/stereo_rig.h"

using namespace mca;

namespace {

constexpr int kRows = 7, kCols = 8, kCells = kRows * kCols;

// Stands in for the tactile driver and the controller: the pads' cells and the measurement
// request as SO, and the one plan record on its blackboard (the matcher latches it).
class MatcherFeed : public Module {
 public:
  SoBlock cells{this, "cells", tactile::pad_cells(2, kRows, kCols)};
  SoElement measure{this, "measure"};
  BlackboardWriter<vision::GraspPlan> plan_out{this, "plan", "the plan record"};
  vision::GraspPlan plan;
  double values[2 * kCells] = {};
  double request = 0;

  void sense() override {
    if (!published_) {
      plan_out.begin_write() = plan;
      plan_out.commit(now());
      published_ = true;
    }
    cells.assign(values);
    measure.set(request);
  }

 private:
  bool published_ = false;
};

cv::Point2d project(const cv::Matx33d& K, const Eigen::Vector3d& p) {
  return {K(0, 0) * p.x() / p.z() + K(0, 1) * p.y() / p.z() + K(0, 2), K(1, 1) * p.y() / p.z() + K(1, 2)};
}

// Grasp points in the head frame (m), the plan of the vision part for the L plate.
const Eigen::Vector3d kPoints[2] = {{0.0353, -0.0154, 0.6872}, {-0.0490, 0.0118, 0.6676}};

// The plan record: both points accepted; each region the edge through the point along the pad's
// x axis (horizontal, across the closing line), 20 mm either way, at 0.25 mm.
vision::GraspPlan edge_plan(const grasp::Frames& frames, const cv::Matx33d& K) {
  vision::GraspPlan p;
  p.frame = 1;
  p.fingers = 2, p.accepted = 2;
  p.K = K;
  p.width = (kPoints[1] - kPoints[0]).norm();
  const Eigen::Vector3d z = frames.table_normal_in_head();
  Eigen::Vector3d x = kPoints[1] - kPoints[0];
  x = (x - x.dot(z) * z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  for (int f = 0; f < 2; ++f) {
    vision::GraspPlan::Finger& g = p.finger[f];
    const Eigen::Vector3d& X = kPoints[f];
    g.accepted = true;
    g.X = {X.x(), X.y(), X.z()};
    g.left = project(K, X);
    const cv::Point2d out = project(K, X + (f == 0 ? -1e-3 : 1e-3) * x) - g.left;  // away from the object
    g.normal = out * (1.0 / std::hypot(out.x, out.y));
    for (int i = -80; i <= 80; ++i) g.region[g.region_points++] = project(K, X + i * 0.25e-3 * y);
  }
  return p;
}

struct Measured {
  double cu[2], cv[2];  // per pad (mm)
  double u, v;          // their mean: the grasp error's components
};

class MatcherBench {
 public:
  // budget_pairs: the matcher's per-cycle budget (0: its default)
  explicit MatcherBench(double budget_pairs = 0) {
    part_.add_loop("hand", LoopConfig{std::chrono::milliseconds(5)});
    Group& g = part_.add_group("hand", "hand");
    feed_ = &g.add<MatcherFeed>("feed");
    matcher_ = &g.add("matcher", Registry::instance().find_module("grasp.TactileVisualMatcher")->make(), "grasp.TactileVisualMatcher");
    g.connect("feed.so[0:112]", "matcher.si[0:112]");
    g.connect("feed.so.measure", "matcher.si.measure");
    BlackboardOptions bo;
    part_.add_blackboard(Registry::instance().find_blackboard("grasp_plan")->make("plan", bo));
    const std::string frames_file = mca::test::source_path("config/frames/robot_frames.yaml");
    part_.set_initial_parameter("hand.matcher.frames", frames_file);
    if (budget_pairs > 0) part_.set_initial_parameter("hand.matcher.budget_pairs", std::to_string(budget_pairs));
    const vision::StereoRig rig = vision::StereoRig::load(mca::test::source_path("config/calib/sim_rig.yaml"));
    feed_->plan = edge_plan(grasp::Frames::load(frames_file), rig.M1);
    part_.use_sim_clock(true);
    part_.build();
    part_.start();
  }
  ~MatcherBench() { part_.stop(); }

  // One measurement of the patches that `force` presses into the pads at the true contacts;
  // cycles: the hand cycles until the answer, the request's own included.
  bool measure(double force, const double cu[2], const double cv[2], Measured& m, int* cycles = nullptr) {
    const tactile::PatchModel model;
    for (int f = 0; f < 2; ++f) {
      double patch[kCells];
      tactile::render_patch(patch, kRows, kCols, cu[f], cv[f], force, model);
      for (int i = 0; i < kCells; ++i) feed_->values[f * kCells + i] = std::round(patch[i]);
    }
    feed_->request += 1;
    int k = 0;
    for (; k < 400 && so("seq") != feed_->request; ++k) part_.run_cycles(1, "hand");
    if (cycles) *cycles = k;
    if (so("seq") != feed_->request || so("valid") < 1) return false;
    for (int f = 0; f < 2; ++f) m.cu[f] = so(f ? "cu1" : "cu0"), m.cv[f] = so(f ? "cv1" : "cv0");
    m.u = so("cu"), m.v = so("cv");
    return true;
  }

 private:
  double so(const char* name) const { return matcher_->so()[*matcher_->so().find(name)]; }
  Part part_{"t"};
  MatcherFeed* feed_ = nullptr;
  Module* matcher_ = nullptr;
};

}  // namespace

TEST(TactileVisualMatcher, TheMeasuredOffsetFollowsTheContactAndNotTheGripForce) {
  MatcherBench bench;
  // the contacts the robot simulator's arm makes at these points (pad mm), and two more
  const double contacts[][4] = {{0.45, 0.15, -0.68, -0.23}, {2.0, 2.0, 0.0, 0.0}, {-1.5, -1.0, 1.0, 0.5}};
  for (const auto& c : contacts) {
    const double cu[2] = {c[0], c[1]}, cv[2] = {c[2], c[3]};
    const double true_u = 0.5 * (cu[0] + cu[1]), true_v = 0.5 * (cv[0] + cv[1]);
    double lo_u = 1e9, hi_u = -1e9, lo_v = 1e9, hi_v = -1e9, worst_pad = 0, worst_mean = 0;
    for (double force = 2.4; force <= 3.6 + 1e-9; force += 0.02) {
      Measured m;
      ASSERT_TRUE(bench.measure(force, cu, cv, m)) << "no measurement at " << force << " N";
      lo_u = std::min(lo_u, m.u), hi_u = std::max(hi_u, m.u), lo_v = std::min(lo_v, m.v), hi_v = std::max(hi_v, m.v);
      for (int f = 0; f < 2; ++f) worst_pad = std::max(worst_pad, std::hypot(m.cu[f] - cu[f], m.cv[f] - cv[f]));
      worst_mean = std::max(worst_mean, std::hypot(m.u - true_u, m.v - true_v));
    }
    std::cout << "[ figures  ] contact (" << true_u << ", " << true_v << ") mm: measured u " << lo_u << " .. " << hi_u << ", v " << lo_v
              << " .. " << hi_v << " mm over 2.4 .. 3.6 N; worst pad error " << worst_pad << " mm, grasp error off by at most " << worst_mean
              << " mm\n";
    // a pad's cells are 3.8 mm apart; the force must not move the measurement by one of them
    EXPECT_LT(hi_u - lo_u, 0.8) << "the measured offset along the object jumps with the force";
    EXPECT_LT(hi_v - lo_v, 0.8) << "the measured offset downwards jumps with the force";
    EXPECT_LT(worst_pad, 1.2) << "a pad's measured contact is off its true contact";
    EXPECT_LT(worst_mean, 0.8) << "the grasp error is off the true one";
  }
}

TEST(TactileVisualMatcher, ALargeContactIsMeasuredOverSeveralCyclesWithTheSameResult) {
  // the per-cycle budget bounds what one hand cycle spends: the larger the contact area (30 N:
  // the pad nearly all in contact), the more cycles a measurement takes, and it gives exactly
  // what one unbounded search gives
  MatcherBench bounded, unbounded(1e15), tight(1e5);
  const double cu[2] = {0.45, 0.15}, cv[2] = {-0.68, -0.23};
  for (double force : {3.0, 12.0, 30.0}) {
    Measured a, b, c;
    int na = 0, nb = 0, nc = 0;
    ASSERT_TRUE(bounded.measure(force, cu, cv, a, &na)) << force;
    ASSERT_TRUE(unbounded.measure(force, cu, cv, b, &nb)) << force;
    ASSERT_TRUE(tight.measure(force, cu, cv, c, &nc)) << force;
    std::cout << "[ figures  ] " << force << " N: answered after " << na << " cycle(s) with the default budget, " << nb
              << " unbounded, " << nc << " with 1e5 pairs a cycle; measured (" << a.u << ", " << a.v << ") mm\n";
    EXPECT_EQ(nb, 1) << force << " N: unbounded, in the request's cycle";
    EXPECT_GE(na, nb) << force;
    if (force >= 30) {
      EXPECT_GT(na, nb) << "30 N: spread over cycles";
    }
    EXPECT_GT(nc, na) << force;
    for (const Measured* m : {&a, &c}) {
      EXPECT_EQ(m->u, b.u) << force;
      EXPECT_EQ(m->v, b.v) << force;
      for (int f = 0; f < 2; ++f) EXPECT_EQ(m->cu[f], b.cu[f]) << force;
    }
  }
}
