// Stereo correspondence on the synthetic scene without noise, against ground truth:
// contour mode (the paper's scheme) on planned grasp points, window mode (NCC along L_r)
// on textured surface points; deviations, costs and triangulation.
#include <gtest/gtest.h>

#include <iostream>

#include "sim/stereo_scene.h"
#include "vision/features.h"
#include "vision/grasp_planner.h"
#include "vision/stereo_matcher.h"

using namespace mca;
using namespace mca::vision;

namespace {

sim::SceneSpec scene_spec(double yaw_deg, bool l_shape) {
  sim::SceneSpec s;
  s.table_texture = 0.3;
  s.noise_sigma = 0;
  sim::SceneObject o;
  if (l_shape)
    o.polygon = {{-0.045, -0.035}, {0.045, -0.035}, {0.045, 0.0}, {0.0, 0.0}, {0.0, 0.035}, {-0.045, 0.035}};
  else
    o.polygon = {{-0.04, -0.03}, {0.04, -0.03}, {0.04, 0.03}, {-0.04, 0.03}};
  o.height = 0.02;
  o.yaw = yaw_deg * CV_PI / 180.0;
  o.texture = 0.2;
  s.objects.push_back(o);
  return s;
}

struct Stats {
  double sum2 = 0, max = 0;
  double sum3 = 0, max3 = 0;
  int n = 0;
  void add(double px, double mm) {
    sum2 += px * px, max = std::max(max, px), sum3 += mm * mm, max3 = std::max(max3, mm), ++n;
  }
  double rms() const { return std::sqrt(sum2 / n); }
  double rms3() const { return std::sqrt(sum3 / n); }
};

}  // namespace

class ContourMatching : public ::testing::TestWithParam<std::tuple<double, bool>> {};

TEST_P(ContourMatching, GraspPointsMatchGroundTruth) {
  auto [yaw, l_shape] = GetParam();
  sim::StereoScene scene(scene_spec(yaw, l_shape));
  FeatureExtractor fx;
  ObjectFeatures lf, rf;
  ASSERT_TRUE(fx.extract(scene.clean_left(), FeatureParams(), lf));
  ASSERT_TRUE(fx.extract(scene.clean_right(), FeatureParams(), rf));
  std::vector<GraspCandidate> grasps;
  PlannerParams pp;
  pp.mu = 0.4;
  plan_grasps(lf, pp, grasps);
  ASSERT_GE(grasps.size(), 3u);
  StereoMatcher m;
  m.set_rig(scene.rig());
  MatchParams mp;
  mp.mode = MatchMode::kContour;
  Stats st;
  for (size_t g = 0; g < std::min<size_t>(grasps.size(), 8); ++g)
    for (int f = 0; f < grasps[g].k; ++f) {
      cv::Point2d gl = grasps[g].points[f];
      PointMatch pm = m.match_contour(lf, rf, gl, grasps[g].regions[f], mp);
      ASSERT_TRUE(pm.accepted) << to_string(pm.status) << " at " << gl;
      cv::Point3d truth = scene.silhouette_point(0, scene.rig().undistort_left(gl));
      cv::Point2d gr = scene.rig().project_right(truth);
      st.add(cv::norm(pm.right - gr), 1000 * cv::norm(pm.X - truth));
      EXPECT_LE(pm.d_l, mp.max_deviation_px);
      EXPECT_NEAR(pm.cost, pm.d_l * pm.d_l + pm.d_r * pm.d_r, 1e-12);
    }
  std::cout << "[ figures  ] contour mode, yaw " << yaw << (l_shape ? " L-shape" : " box") << ": " << st.n
            << " grasp points, right point error RMS " << st.rms() << " px (max " << st.max << "), 3-D error RMS "
            << st.rms3() << " mm (max " << st.max3 << ") at " << cv::norm(scene.centroid_top(0)) << " m\n";
  RecordProperty("rms_px", std::to_string(st.rms()));
  EXPECT_LT(st.rms(), 0.3);
  EXPECT_LT(st.max3, 5.0);
}

INSTANTIATE_TEST_SUITE_P(Scenes, ContourMatching,
                         ::testing::Values(std::make_tuple(20.0, false), std::make_tuple(-35.0, false),
                                           std::make_tuple(15.0, true)));

TEST(WindowMatching, TexturedSurfacePointsMatchGroundTruth) {
  sim::StereoScene scene(scene_spec(20, false));
  StereoMatcher m;
  m.set_rig(scene.rig());
  MatchParams mp;
  mp.mode = MatchMode::kWindow;  // the default 7 x 7 window
  Stats st;
  int rejected = 0;
  // a grid of points on the object's top face (inside by 8 px) and on the table around it
  auto outline = scene.top_outline(0);
  std::vector<cv::Point2d> poly;
  for (auto& p : outline) poly.push_back(scene.rig().project_left(p));
  cv::Point2d c = scene.rig().project_left(scene.centroid_top(0));
  for (int j = -6; j <= 6; ++j)
    for (int i = -10; i <= 10; ++i) {
      cv::Point2d q = c + cv::Point2d(i * 13.0, j * 13.0);
      // classify: on the top face well inside, or on the table well outside
      double dmin = 1e9;
      for (size_t k = 0; k < poly.size(); ++k) {
        cv::Point2d a = poly[k], b = poly[(k + 1) % poly.size()], e = b - a;
        double t = std::clamp((q - a).dot(e) / e.dot(e), 0.0, 1.0);
        dmin = std::min(dmin, cv::norm(q - (a + t * e)));
      }
      if (dmin < 25) continue;
      bool on_top = point_in_polygon(poly, q);
      cv::Point3d truth = on_top ? scene.on_top_plane(0, q) : scene.on_table(q);
      PointMatch pm = m.match_window(scene.clean_left(), scene.clean_right(), q, mp);
      if (!pm.accepted) {
        ++rejected;
        continue;
      }
      cv::Point2d gr = scene.rig().project_right(truth);
      st.add(cv::norm(pm.right - gr), 1000 * cv::norm(pm.X - truth));
      EXPECT_LT(pm.d_r, 1e-6) << "window mode keeps G_r on L_r";
      EXPECT_LT(pm.lr_error, mp.lr_tolerance);
    }
  std::cout << "[ figures  ] window mode: " << st.n << " textured points (" << rejected << " rejected), error RMS "
            << st.rms() << " px (max " << st.max << "), 3-D RMS " << st.rms3() << " mm (max " << st.max3 << ")\n";
  EXPECT_GE(st.n, 30);
  EXPECT_LE(rejected, st.n / 10);
  EXPECT_LT(st.rms(), 0.3);
  EXPECT_LT(st.max3, 5.0);
}

TEST(WindowMatching, DepthRangeBoundsTheSearchAndBadInputsAreRejected) {
  sim::StereoScene scene(scene_spec(20, false));
  StereoMatcher m;
  m.set_rig(scene.rig());
  MatchParams mp;
  mp.window_px = 11;
  cv::Point2d c = scene.rig().project_left(scene.centroid_top(0));
  PointMatch ok = m.match_window(scene.clean_left(), scene.clean_right(), c, mp);
  ASSERT_TRUE(ok.accepted);
  // a depth range that excludes the object: the best match in range is not the object
  mp.zmin = 1.5;
  mp.zmax = 3.0;
  PointMatch far = m.match_window(scene.clean_left(), scene.clean_right(), c, mp);
  EXPECT_GT(cv::norm(far.right - ok.right), 5.0);
  EXPECT_GT(far.X.z, 1.2);
  // a point too close to the border for the window
  PointMatch edge = m.match_window(scene.clean_left(), scene.clean_right(), {2, 2}, MatchParams());
  EXPECT_FALSE(edge.accepted);
  EXPECT_EQ(edge.status, MatchStatus::kOutsideImage);
}

TEST(ContourMatching, MiscalibrationShowsInTheDeviations) {
  sim::StereoScene scene(scene_spec(20, false));
  FeatureExtractor fx;
  ObjectFeatures lf, rf;
  ASSERT_TRUE(fx.extract(scene.clean_left(), FeatureParams(), lf));
  ASSERT_TRUE(fx.extract(scene.clean_right(), FeatureParams(), rf));
  StereoMatcher m;
  StereoRig bad = scene.rig();
  // the right camera believed 40 px lower: epipolar lines shift by about that
  bad.M2(1, 2) += 40;
  bad.derive();
  m.set_rig(bad);
  MatchParams mp;
  mp.mode = MatchMode::kContour;
  int rejected = 0, total = 0;
  for (size_t r = 0; r < lf.regions.size(); ++r) {
    const auto& g = lf.regions[r];
    if (std::abs(g.normal.x) < 0.5) continue;  // steep edges: the line crosses the region anyway
    PointMatch pm = m.match_contour(lf, rf, g.p0 + 0.9 * (g.p1 - g.p0), int(r), mp);
    ++total;
    rejected += !pm.accepted;
    if (!pm.accepted) {
      EXPECT_EQ(pm.status, MatchStatus::kDeviation);
    }
  }
  EXPECT_GT(total, 0);
  EXPECT_GT(rejected, 0) << "a 40 px calibration error must push some points beyond t = 2 px";
}
