// Visual features (eq. 1) from rendered shapes, and grasp planning (section 4.1) on shapes
// whose valid grasps are known.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "vision/features.h"
#include "vision/grasp_planner.h"

using namespace mca::vision;

namespace {

// Exact area-coverage rendering of a polygon (bright on dark): 8 x 8 samples per pixel,
// pixel centres at integer coordinates.
cv::Mat render(const std::vector<cv::Point2d>& poly, cv::Size size = {640, 480}) {
  cv::Mat img(size, CV_8UC1, cv::Scalar(40));
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (auto& p : poly) x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
  for (int v = int(y0) - 1; v <= int(y1) + 1; ++v)
    for (int u = int(x0) - 1; u <= int(x1) + 1; ++u) {
      int in = 0;
      for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 8; ++i) in += point_in_polygon(poly, {u - 0.5 + (i + 0.5) / 8, v - 0.5 + (j + 0.5) / 8});
      img.at<uchar>(v, u) = cv::saturate_cast<uchar>(40 + 180.0 * in / 64);
    }
  return img;
}

std::vector<cv::Point2d> rect(double x, double y, double w, double h) { return {{x, y}, {x + w, y}, {x + w, y + h}, {x, y + h}}; }
std::vector<cv::Point2d> ngon(cv::Point2d c, double r, int n, double phase = 0) {
  std::vector<cv::Point2d> p;
  for (int i = 0; i < n; ++i) p.push_back(c + r * cv::Point2d(std::cos(phase + 2 * CV_PI * i / n), std::sin(phase + 2 * CV_PI * i / n)));
  return p;
}
const std::vector<cv::Point2d> kL = {{200, 150}, {300, 150}, {300, 190}, {240, 190}, {240, 250}, {200, 250}};

double nearest_vertex(const std::vector<cv::Point2d>& poly, cv::Point2d q) {
  double best = 1e9;
  for (auto& p : poly) best = std::min(best, std::hypot(p.x - q.x, p.y - q.y));
  return best;
}

bool segment_inside(const std::vector<cv::Point2d>& poly, cv::Point2d a, cv::Point2d b) {
  for (int k = 1; k < 20; ++k)
    if (!point_in_polygon(poly, a + (k / 20.0) * (b - a))) return false;
  return true;
}

}  // namespace

TEST(Features, RectangleGivesFourRegionsAndSubpixelVertices) {
  // rotated rectangle: no edge on the pixel grid
  std::vector<cv::Point2d> truth;
  cv::Point2d c(320.3, 240.7);
  double a = 0.35;
  for (auto q : {cv::Point2d(-70, -40), cv::Point2d(70, -40), cv::Point2d(70, 40), cv::Point2d(-70, 40)})
    truth.push_back(c + cv::Point2d(std::cos(a) * q.x - std::sin(a) * q.y, std::sin(a) * q.x + std::cos(a) * q.y));
  FeatureExtractor fx;
  ObjectFeatures f;
  ASSERT_TRUE(fx.extract(render(truth), FeatureParams(), f));
  ASSERT_EQ(f.polygon.size(), 4u);
  ASSERT_EQ(f.regions.size(), 4u);
  for (const auto& p : f.polygon) EXPECT_LT(nearest_vertex(truth, p), 0.25) << p;
  EXPECT_NEAR(f.com.x, c.x, 0.1);
  EXPECT_NEAR(f.com.y, c.y, 0.1);
  EXPECT_NEAR(f.area, 140 * 80, 140 * 80 * 0.02);
  EXPECT_TRUE(f.bbox.contains(cv::Point(int(c.x), int(c.y))));
  for (const auto& g : f.regions) {
    // outward normals point away from the centre of mass; phi is the direction of the region from com
    EXPECT_GT((g.mid - f.com).dot(g.normal), 0);
    EXPECT_NEAR(g.phi, std::atan2(g.mid.y - f.com.y, g.mid.x - f.com.x), 1e-12);
    EXPECT_TRUE(std::abs(g.length - 140) < 0.5 || std::abs(g.length - 80) < 0.5) << g.length;
  }
}

TEST(Features, NonConvexShapeKeepsItsNotch) {
  FeatureExtractor fx;
  ObjectFeatures f;
  ASSERT_TRUE(fx.extract(render(kL), FeatureParams(), f));
  ASSERT_EQ(f.polygon.size(), 6u);
  for (const auto& p : f.polygon) EXPECT_LT(nearest_vertex(kL, p), 0.3) << p;
  ObjectFeatures exact = features_from_polygon(kL);
  EXPECT_NEAR(f.com.x, exact.com.x, 0.15);
  EXPECT_NEAR(f.com.y, exact.com.y, 0.15);
}

TEST(Features, DarkObjectsThresholdsAndNothingFound) {
  cv::Mat img = render(rect(100, 100, 120, 90));
  cv::Mat inv = 255 - img;
  FeatureExtractor fx;
  ObjectFeatures f;
  FeatureParams p;
  p.dark_object = true;
  ASSERT_TRUE(fx.extract(inv, p, f));
  EXPECT_EQ(f.polygon.size(), 4u);
  EXPECT_NEAR(f.threshold, 130, 60) << "Otsu between 40 and 220";
  cv::Mat empty(480, 640, CV_8UC1, cv::Scalar(40));
  EXPECT_FALSE(fx.extract(empty, FeatureParams(), f));
  EXPECT_FALSE(f.found);
  p = FeatureParams();
  p.min_area_px = 200 * 200;
  EXPECT_FALSE(fx.extract(img, p, f)) << "smaller than min_area_px";
}

TEST(Planner, RectangleTwoFingersOnlyAcrossOppositeSides) {
  ObjectFeatures f = features_from_polygon(rect(100, 100, 140, 80));
  std::vector<GraspCandidate> g;
  PlannerParams p;
  p.mu = 0.3;
  plan_grasps(f, p, g);
  ASSERT_FALSE(g.empty());
  for (const auto& c : g) {
    int a = c.regions[0], b = c.regions[1];
    EXPECT_EQ((a + 2) % 4, b) << "only opposite sides";
    EXPECT_NEAR(c.theta, 0.0, 1e-12);
  }
  // best: through the centre of mass, perpendicular to the sides
  EXPECT_NEAR(g[0].com_distance, 0.0, 1e-9);
  EXPECT_NEAR(g[0].quality, 1.0, 1e-9);
  for (size_t i = 1; i < g.size(); ++i) EXPECT_GE(g[i - 1].quality, g[i].quality) << "ranked";
}

TEST(Planner, ZeroFrictionAdmitsOnlyExactlyOpposedContacts) {
  PlannerParams p;
  p.mu = 0.0;
  std::vector<GraspCandidate> g;
  plan_grasps(features_from_polygon(rect(100, 100, 140, 80)), p, g);
  ASSERT_FALSE(g.empty());
  for (const auto& c : g) {
    cv::Point2d d = c.points[1] - c.points[0];
    EXPECT_TRUE(std::abs(d.x) < 1e-9 || std::abs(d.y) < 1e-9) << "grasp line along a side normal";
  }
  // a trapezoid whose slanted sides lean 5.71 degrees each way (11.4 off parallel): none with mu = 0 ...
  std::vector<cv::Point2d> trap = {{100, 100}, {240, 100}, {250, 200}, {90, 200}};
  ObjectFeatures tf = features_from_polygon(trap);
  plan_grasps(tf, p, g);
  for (const auto& c : g) EXPECT_TRUE((c.regions[0] == 0 && c.regions[1] == 2)) << "only the parallel pair";
  // ... and the slanted pair becomes valid exactly when alpha = atan(mu) reaches 5.71 deg (mu = 0.1)
  auto slanted = [&](double mu) {
    p.mu = mu;
    plan_grasps(tf, p, g);
    bool any = false;
    for (const auto& c : g) any |= (c.regions[0] == 1 && c.regions[1] == 3);
    return any;
  };
  EXPECT_FALSE(slanted(0.099));
  EXPECT_TRUE(slanted(0.101));
}

TEST(Planner, DiskBestGraspIsADiameter) {
  ObjectFeatures f = features_from_polygon(ngon({300, 240}, 50, 64));
  PlannerParams p;
  p.mu = 0.2;
  std::vector<GraspCandidate> g;
  plan_grasps(f, p, g);
  ASSERT_FALSE(g.empty());
  EXPECT_LT(g[0].com_distance, 1.0);
  EXPECT_NEAR(cv::norm(g[0].points[0] - g[0].points[1]), 100.0, 1.0);
  EXPECT_GT(g[0].quality, 0.95);
}

TEST(Planner, TriangleNeedsFrictionForTwoFingersButNotForThree) {
  ObjectFeatures f = features_from_polygon(ngon({300, 240}, 60, 3, -CV_PI / 2));
  PlannerParams p;
  std::vector<GraspCandidate> g;
  p.mu = 0.5;  // alpha = 26.6 deg; the normals of any two sides are 60 deg off opposed
  plan_grasps(f, p, g);
  EXPECT_TRUE(g.empty());
  p.mu = 0.7;  // alpha = 35 deg > 30 deg
  plan_grasps(f, p, g);
  EXPECT_FALSE(g.empty());
  // three fingers, no friction: the side normals through the mid points meet at the centre
  p.fingers = 3;
  p.mu = 0.0;
  plan_grasps(f, p, g);
  ASSERT_FALSE(g.empty());
  EXPECT_EQ(g[0].k, 3);
  EXPECT_LT(g[0].com_distance, 1e-6);
  EXPECT_NEAR(g[0].quality, 1.0, 1e-6);
  // with friction, off-centre contacts qualify too, ranked below the concurrent ones
  p.mu = 0.3;
  plan_grasps(f, p, g);
  ASSERT_GT(g.size(), 1u);
  EXPECT_GT(g[0].quality, g.back().quality);
}

TEST(Planner, NonConvexShapesNeverGraspAcrossTheNotch) {
  for (const auto& poly : {kL, std::vector<cv::Point2d>{{100, 100}, {260, 100}, {260, 220}, {210, 220}, {210, 150}, {150, 150}, {150, 220}, {100, 220}}}) {
    ObjectFeatures f = features_from_polygon(poly);
    for (int k : {2, 3}) {
      PlannerParams p;
      p.fingers = k;
      p.mu = 0.3;
      std::vector<GraspCandidate> g;
      plan_grasps(f, p, g);
      ASSERT_FALSE(g.empty()) << k;
      for (const auto& c : g) {
        if (k == 2) {
          EXPECT_TRUE(segment_inside(poly, c.points[0], c.points[1]));
        }
        for (int i = 0; k == 3 && i < 3; ++i) EXPECT_TRUE(segment_inside(poly, c.points[i], c.focus));
      }
    }
  }
}

TEST(Planner, PlansOnExtractedFeatures) {
  FeatureExtractor fx;
  ObjectFeatures f;
  ASSERT_TRUE(fx.extract(render(kL), FeatureParams(), f));
  PlannerParams p;
  p.mu = 0.3;
  std::vector<GraspCandidate> g;
  plan_grasps(f, p, g);
  ASSERT_FALSE(g.empty());
  EXPECT_GT(g[0].quality, 0.6);
}
