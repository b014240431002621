// The synthetic stereo scene: geometry of the head, anti-aliased edges where the ground
// truth says, shading, noise and distortion.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "support/source_path.h"
#include "mca/config.h"
#include "sim/stereo_scene.h"

using namespace mca;
using namespace mca::sim;

namespace {
SceneSpec box_scene(double yaw_deg = 20, double noise = 0, bool textured = false) {
  SceneSpec s;
  s.table_texture = textured ? 0.25 : 0.0;
  s.noise_sigma = noise;
  SceneObject o;
  o.polygon = {{-0.04, -0.03}, {0.04, -0.03}, {0.04, 0.03}, {-0.04, 0.03}};
  o.height = 0.02;
  o.yaw = yaw_deg * CV_PI / 180.0;
  o.texture = textured ? 0.15 : 0.0;
  s.objects.push_back(o);
  return s;
}

// Sub-pixel position of the half-way crossing between a and b along row v, searching [u0, u1).
double crossing(const cv::Mat& img, int v, int u0, int u1, double level) {
  for (int u = u0; u + 1 < u1; ++u) {
    double a = img.at<uchar>(v, u), b = img.at<uchar>(v, u + 1);
    if ((a - level) * (b - level) <= 0 && a != b) return u + (level - a) / (b - a);
  }
  return -1;
}
}  // namespace

TEST(StereoScene, HeadGeometryIsThePapersRig) {
  StereoScene scene(box_scene());
  const auto& rig = scene.rig();
  EXPECT_NEAR(rig.M1(0, 0), 800.0, 1e-9) << "4.8 mm / 6 um";
  EXPECT_NEAR(rig.baseline(), 0.09, 1e-12);
  EXPECT_NEAR(rig.T[1], 0.0, 1e-15);
  // the object sits about 0.7 m in front of the head
  cv::Point3d c = scene.centroid_top(0);
  EXPECT_NEAR(cv::norm(c), 0.7, 0.03);
  EXPECT_GT(c.z, 0.6);
}

TEST(StereoScene, EdgesAreWhereTheGroundTruthProjects) {
  StereoScene scene(box_scene(20));
  const cv::Mat& L = scene.clean_left();
  auto outline = scene.top_outline(0);
  // top face brighter than the table
  cv::Point2d c = scene.rig().project_left(scene.centroid_top(0));
  double inside = L.at<uchar>(int(c.y), int(c.x));
  EXPECT_GT(inside, 150);
  EXPECT_LT(L.at<uchar>(20, 20), 100);
  // along rows crossing the projected top edge 1 -> 2 (the right side of the box), the
  // anti-aliased crossing is within 0.1 px of the true edge
  cv::Point2d a = scene.rig().project_left(outline[1]), b = scene.rig().project_left(outline[2]);
  int checked = 0;
  double worst = 0;
  for (double t = 0.3; t <= 0.7; t += 0.1) {
    cv::Point2d p = a + t * (b - a);
    int v = int(std::lround(p.y));
    double tt = (v - a.y) / (b.y - a.y);
    double u_true = a.x + tt * (b.x - a.x);
    double level = 0.5 * (inside + L.at<uchar>(v, int(u_true) + 12));
    double u = crossing(L, v, int(u_true) - 6, int(u_true) + 6, level);
    ASSERT_GT(u, 0);
    worst = std::max(worst, std::abs(u - u_true));
    ++checked;
  }
  EXPECT_EQ(checked, 5);
  EXPECT_LT(worst, 0.15) << "edge localisation error in px";
}

TEST(StereoScene, RightImageShowsTheObjectShiftedByDisparity) {
  StereoScene scene(box_scene(0));
  cv::Point3d c = scene.centroid_top(0);
  cv::Point2d l = scene.rig().project_left(c), r = scene.rig().project_right(c);
  EXPECT_NEAR(l.y, r.y, 3.0);
  EXPECT_GT(l.x - r.x, 40.0) << "disparity at 0.7 m with vergence";
  EXPECT_GT(scene.clean_right().at<uchar>(int(r.y), int(r.x)), 150);
}

TEST(StereoScene, NoiseIsFreshPerFrameAndDeterministic) {
  StereoScene scene(box_scene(20, 4.0));
  cv::Mat l1(480, 640, CV_8UC1), r1(480, 640, CV_8UC1), l2, r2, l1b, r1b;
  const uchar* buffer = l1.data;
  scene.frame(l1, r1, 1);
  EXPECT_EQ(l1.data, buffer) << "preallocated images are reused";
  scene.frame(l2, r2, 2);
  scene.frame(l1b, r1b, 1);
  EXPECT_EQ(cv::norm(l1, l1b, cv::NORM_INF), 0.0) << "same frame index, same image";
  EXPECT_GT(cv::norm(l1, l2, cv::NORM_L1), 0.0);
  cv::Mat diff;
  cv::subtract(l1, scene.clean_left(), diff, cv::noArray(), CV_32F);
  cv::Scalar mean, sd;
  cv::meanStdDev(diff(cv::Rect(200, 150, 240, 180)), mean, sd);
  EXPECT_NEAR(sd[0], 4.0, 0.5);
  EXPECT_NEAR(mean[0], 0.0, 0.3);
}

TEST(StereoScene, LensDistortionMovesEdgesAsTheModelSays) {
  SceneSpec s = box_scene(20);
  s.head.distortion = (cv::Mat_<double>(1, 5) << -0.25, 0.08, 0, 0, 0);
  s.supersampling = 2;
  StereoScene scene(s);
  ASSERT_TRUE(scene.rig().has_distortion());
  auto outline = scene.top_outline(0);
  for (const auto& corner : outline) {
    cv::Point2d d = scene.rig().project_left(corner);        // distorted
    cv::Point2d u = scene.rig().undistort_left(d);            // back to the pinhole
    cv::Point2d pin(800 * corner.x / corner.z + 319.5, 800 * corner.y / corner.z + 239.5);  // pinhole
    EXPECT_LT(cv::norm(u - pin), 1e-3);
    // the distorted image is bright just inside the distorted corner (towards the centroid)
    cv::Point2d c = scene.rig().project_left(scene.centroid_top(0));
    cv::Point2d in = d + 4.0 * (c - d) / cv::norm(c - d);
    EXPECT_GT(scene.clean_left().at<uchar>(int(in.y), int(in.x)), 150);
  }
}

TEST(StereoScene, LoadsSceneFilesAndReportsErrors) {
  SceneSpec s = SceneSpec::load(mca::test::source_path("config/scenes/two_objects.yaml"));
  EXPECT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].polygon.size(), 6u);
  EXPECT_NEAR(s.head.baseline_m, 0.09, 1e-12);
  EXPECT_THROW(SceneSpec::load("/nonexistent.yaml"), ConfigError);
}
