// Stereo correspondence on the synthetic scene without noise, against ground truth:
// contour mode (the paper's scheme) on planned grasp points, window mode (NCC along L_r)
// on textured surface points; deviations, costs and triangulation.
#include <gtest/gtest.h>

#include <iostream>
#include <map>
#include <sstream>

#include "sim/stereo_scene.h"
#include "vision/features.h"
#include "vision/grasp_planner.h"
#include "vision/stereo_matcher.h"
#include "matcher_scenes.h"

using namespace mca;
using namespace mca::vision;
using namespace mca::test;

namespace {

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

namespace {

sim::SceneSpec striped_table(double noise) {
  sim::SceneSpec s = scene_spec(20, false);
  s.table_texture = 0.6;      // a random texture under ...
  s.table_stripes = 0.4;      // ... stripes along the epipolar lines, every 12 mm (14 px at 0.7 m)
  s.stripe_period_m = 0.012;
  s.noise_sigma = noise;
  s.supersampling = 2;
  return s;
}

}  // namespace

TEST(WindowMatching, RepetitiveTextureIsRejectedAsAmbiguousNotMatchedWrongly) {
  for (double noise : {0.0, 3.0}) {
    sim::StereoScene scene(striped_table(noise));
    cv::Mat L, R;
    scene.frame(L, R, 1);
    MatchParams mp;  // the defaults: 0.2 m .. 10 m, uniqueness margin 0.02, left-right check
    TableFigures f = match_table(scene, L, R, mp);
    std::cout << "[ figures  ] striped table, noise " << noise << ": " << f.text() << "\n";
    EXPECT_GE(f.points, 300);
    EXPECT_GE(f.precision(), 0.98) << f.text();
    EXPECT_GT(f.reasons["ambiguous"], f.points / 4) << "the stripes repeat along L_r: " << f.text();
    // without the uniqueness check, the left-right check and the depth range (the whole
    // line in front of the cameras), many more stripes are matched a period off
    MatchParams off = mp;
    off.uniqueness = 0;
    off.lr_check = false;
    off.zmin = off.zmax = 0;
    TableFigures g = match_table(scene, L, R, off);
    std::cout << "[ figures  ] striped table, noise " << noise << ", constraints off: " << g.text() << "\n";
    EXPECT_LT(g.precision(), f.precision() - 0.05) << g.text();
  }
}

TEST(WindowMatching, NoisyTexturedTableMatchesGroundTruth) {
  sim::SceneSpec s = scene_spec(20, false);
  s.table_texture = 1.0;  // 7 x 7 windows of the 0.3 texture hold about as much noise as signal
  s.noise_sigma = 4;
  s.supersampling = 2;
  sim::StereoScene scene(s);
  cv::Mat L, R;
  scene.frame(L, R, 3);
  TableFigures f = match_table(scene, L, R, MatchParams());
  std::cout << "[ figures  ] random texture, noise 4: " << f.text() << "\n";
  EXPECT_GE(f.precision(), 0.98) << f.text();
  EXPECT_GE(f.coverage(), 0.8) << f.text();
}

TEST(WindowMatching, FlatWindowsAndLinesBehindTheCamerasSayWhy) {
  sim::SceneSpec s = scene_spec(20, false);
  s.table_texture = 0;  // a flat table: no texture
  sim::StereoScene scene(s);
  StereoMatcher m;
  m.set_rig(scene.rig());
  PointMatch flat = m.match_window(scene.clean_left(), scene.clean_right(), {60, 400}, MatchParams());
  EXPECT_EQ(flat.status, MatchStatus::kNoTexture);
  EXPECT_STREQ(reason(flat.status), "no texture");
  // the textured object's centre, with a depth range before or beyond it: outside range,
  // or a match in range that is not the object (then never outside the range)
  sim::StereoScene textured(scene_spec(20, false));
  m.set_rig(textured.rig());
  cv::Point2d c = textured.rig().project_left(textured.centroid_top(0));
  MatchParams mp;
  mp.zmin = 20;
  mp.zmax = 30;
  PointMatch far = m.match_window(textured.clean_left(), textured.clean_right(), c, mp);
  if (far.accepted) {
    EXPECT_GE(far.X.z, 20);
    EXPECT_LE(far.X.z, 30);
  }
  // a right camera that looks the other way (turned by pi about y): nothing on L_r lies in
  // front of both cameras
  StereoRig back = textured.rig();
  back.R = cv::Matx33d(-1, 0, 0, 0, 1, 0, 0, 0, -1) * back.R;
  back.derive();
  m.set_rig(back);
  PointMatch behind = m.match_window(textured.clean_left(), textured.clean_right(), c, MatchParams());
  EXPECT_FALSE(behind.accepted);
  EXPECT_EQ(behind.status, MatchStatus::kBehind) << to_string(behind.status);
}

TEST(WindowMatching, UnderBarrelDistortionTheImageBorderIsSearchedToo) {
  // with k1 < 0 the undistorted image reaches beyond its own rectangle: an epipolar line
  // near the top or bottom border lies outside [0, w) x [0, h) in undistorted pixels, yet
  // in the image
  sim::SceneSpec s = scene_spec(20, false);
  s.table_texture = 1.0;
  s.supersampling = 2;
  s.head.distortion = (cv::Mat_<double>(1, 5) << -0.3, 0.1, 0, 0, 0);
  sim::StereoScene scene(s);
  StereoMatcher m;
  m.set_rig(scene.rig());
  int points = 0, accepted = 0, within = 0, outside_rect = 0, outside_accepted = 0;
  std::map<std::string, int> reasons;
  for (int v : {6, 10, 14, 466, 470, 474})
    for (int u = 40; u < 600; u += 8) {
      const cv::Point2d q(u, v), ul = scene.rig().undistort_left(q);
      const cv::Point2d truth = scene.rig().project_right(scene.on_table(ul));
      if (truth.x < 10 || truth.x > 630 || truth.y < 4 || truth.y > 476) continue;  // the true match's window fits
      const cv::Point2d ur = scene.rig().undistort_right(truth);
      const bool outside = ur.y < 0 || ur.y > 479;
      outside_rect += outside;
      PointMatch pm = m.match_window(scene.clean_left(), scene.clean_right(), q, MatchParams());
      ++points;
      ++reasons[reason(pm.status)];
      if (!pm.accepted) continue;
      ++accepted;
      outside_accepted += outside;
      within += cv::norm(pm.right - truth) <= 1.0;
    }
  std::ostringstream text;
  text << points << " border points, " << accepted << " accepted, " << within << " within 1 px; " << outside_rect
       << " with the true match outside the image rectangle in undistorted pixels, " << outside_accepted << " of them accepted; by reason:";
  for (const auto& [r, n] : reasons) text << " " << r << " " << n << ";";
  std::cout << "[ figures  ] barrel distortion, image border: " << text.str() << "\n";
  EXPECT_GE(outside_rect, 50) << text.str();
  EXPECT_GE(outside_accepted, outside_rect * 8 / 10) << text.str();
  EXPECT_GE(accepted, points * 8 / 10) << text.str();
  EXPECT_GE(within, accepted * 98 / 100) << text.str();
}

TEST(WindowMatching, TexturedScenesReachTheAccuracyTarget) {
  // the target for textured scenes: at least 99 % of the accepted matches within 1 px of
  // the renderer's true right point (the table's known plane, projected), at a coverage of
  // at least 90 % of the points that the right camera sees; random textures of two
  // strengths, without camera noise and with noise of sigma 2 grey levels.
  constexpr double kPrecision = 0.99, kCoverage = 0.90;
  for (double texture : {0.6, 1.0})
    for (double noise : {0.0, 2.0}) {
      sim::SceneSpec s = scene_spec(20, false);
      s.table_texture = texture;
      s.noise_sigma = noise;
      s.supersampling = 2;
      sim::StereoScene scene(s);
      cv::Mat L, R;
      scene.frame(L, R, 5);
      TableFigures f = match_table(scene, L, R, MatchParams());
      std::cout << "[ figures  ] random texture " << texture << ", noise " << noise << ": " << f.text() << "\n";
      EXPECT_GE(f.points, 300);
      EXPECT_GE(f.precision(), kPrecision) << f.text();
      EXPECT_GE(f.coverage(), kCoverage) << f.text();
    }
}

namespace {

// The grasp points of the default scene matched in contour mode with the parameters p and
// the rig `rig`: how many, and the statuses.
std::map<MatchStatus, int> contour_statuses(const StereoRig& rig, const MatchParams& p, double& zlo, double& zhi) {
  sim::StereoScene scene(scene_spec(20, false));
  FeatureExtractor fx;
  ObjectFeatures lf, rf;
  EXPECT_TRUE(fx.extract(scene.clean_left(), FeatureParams(), lf));
  EXPECT_TRUE(fx.extract(scene.clean_right(), FeatureParams(), rf));
  std::vector<GraspCandidate> grasps;
  PlannerParams pp;
  pp.mu = 0.4;
  plan_grasps(lf, pp, grasps);
  StereoMatcher m;
  m.set_rig(rig);
  std::map<MatchStatus, int> n;
  zlo = 1e9, zhi = -1e9;
  for (size_t g = 0; g < std::min<size_t>(grasps.size(), 8); ++g)
    for (int f = 0; f < grasps[g].k; ++f) {
      PointMatch pm = m.match_contour(lf, rf, grasps[g].points[f], grasps[g].regions[f], p);
      ++n[pm.status];
      EXPECT_EQ(pm.accepted, pm.status == MatchStatus::kOk) << to_string(pm.status);
      if (pm.accepted) zlo = std::min(zlo, pm.X.z), zhi = std::max(zhi, pm.X.z);
    }
  return n;
}

}  // namespace

TEST(ContourMatching, OnlyPointsInFrontOfBothCamerasAndInTheDepthRangeAreAccepted) {
  sim::StereoScene scene(scene_spec(20, false));  // the object's top at about 0.68 m
  MatchParams p;
  p.mode = MatchMode::kContour;
  double zlo, zhi, z0, z1;
  // a range around the object: all accepted, within it
  p.zmin = 0.5, p.zmax = 0.9;
  auto in = contour_statuses(scene.rig(), p, z0, z1);
  EXPECT_GE(in[MatchStatus::kOk], 8);
  EXPECT_EQ(in.size(), 1u) << "every grasp point accepted";
  EXPECT_GE(z0, 0.5);
  EXPECT_LE(z1, 0.9);
  // ranges before and beyond the object: L_r meets the regions only outside them
  for (auto [zmin, zmax] : {std::pair{0.2, 0.5}, std::pair{1.5, 3.0}}) {
    p.zmin = zmin, p.zmax = zmax;
    auto out = contour_statuses(scene.rig(), p, zlo, zhi);
    EXPECT_EQ(out[MatchStatus::kOk], 0) << zmin << " .. " << zmax;
    EXPECT_GE(out[MatchStatus::kOutsideRange], 8) << zmin << " .. " << zmax;
  }
  // a right camera that looks the other way, and no depth limits: where L_r meets the
  // regions nothing is in front of both cameras
  StereoRig back = scene.rig();
  back.R = cv::Matx33d(-1, 0, 0, 0, 1, 0, 0, 0, -1) * back.R;
  back.derive();
  p.zmin = p.zmax = 0;
  auto behind = contour_statuses(back, p, zlo, zhi);
  EXPECT_EQ(behind[MatchStatus::kOk], 0);
  EXPECT_GE(behind[MatchStatus::kBehind], 8);
  std::cout << "[ figures  ] contour mode: " << in[MatchStatus::kOk] << " grasp points accepted in 0.5 .. 0.9 m (Z " << z0
            << " .. " << z1 << " m), none in 0.2 .. 0.5 m or 1.5 .. 3 m, none with the right camera turned round ("
            << behind[MatchStatus::kBehind] << " behind, no depth limits)\n";
}
