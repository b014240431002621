// Tactile features on analytic blobs: moments, centre of gravity, orientation,
// eccentricity, area, force; no contact gives zeros.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tactile/moments.h"

using namespace mca::tactile;

namespace {
// An anisotropic Gaussian blob centred at (cx, cy) with axes sa, sb, major axis at angle th.
std::vector<double> blob(int rows, int cols, double cx, double cy, double sa, double sb, double th, double peak) {
  std::vector<double> c(size_t(rows * cols));
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      double dx = x - cx, dy = y - cy;
      double u = std::cos(th) * dx + std::sin(th) * dy, v = -std::sin(th) * dx + std::cos(th) * dy;
      c[size_t(y * cols + x)] = peak * std::exp(-0.5 * (u * u / (sa * sa) + v * v / (sb * sb)));
    }
  return c;
}
}  // namespace

TEST(TactileFeatures, MomentsByDefinition) {
  std::vector<double> c(7 * 8, 0.0);
  c[2 * 8 + 3] = 100;  // (x = 3, y = 2)
  c[4 * 8 + 6] = 300;  // (x = 6, y = 4)
  TactileParams p;
  p.threshold = 10;
  p.newton_per_count = 0.01;
  TactileFeatures f = compute_features(c.data(), 7, 8, p);
  EXPECT_TRUE(f.contact);
  EXPECT_DOUBLE_EQ(f.m00, 400);
  EXPECT_DOUBLE_EQ(f.m10, 100 * 3 + 300 * 6);
  EXPECT_DOUBLE_EQ(f.m01, 100 * 2 + 300 * 4);
  EXPECT_DOUBLE_EQ(f.m20, 100 * 9 + 300 * 36);
  EXPECT_DOUBLE_EQ(f.m02, 100 * 4 + 300 * 16);
  EXPECT_DOUBLE_EQ(f.m11, 100 * 6 + 300 * 24) << "y^q, not the paper's y^p";
  EXPECT_DOUBLE_EQ(f.cog_x, 2100.0 / 400);
  EXPECT_DOUBLE_EQ(f.cog_y, 1400.0 / 400);
  EXPECT_DOUBLE_EQ(f.cog_x_mm, 2100.0 / 400 * 3.8);
  EXPECT_DOUBLE_EQ(f.force, 4.0);
  EXPECT_EQ(f.contact_cells, 2);
  EXPECT_DOUBLE_EQ(f.contact_area_mm2, 2 * 3.8 * 3.8);
  // two points: a line, eccentricity 1, along the direction (3, 2)
  EXPECT_NEAR(f.eccentricity, 1.0, 1e-9);
  EXPECT_NEAR(f.orientation, std::atan2(2.0, 3.0), 1e-9);
}

TEST(TactileFeatures, GaussianBlobsGiveTheirParameters) {
  for (double th : {0.0, 0.4, -0.9, 1.3}) {
    // big enough pad that the blob is not clipped; threshold 0 to keep the whole blob
    auto c = blob(40, 40, 19.3, 20.6, 4.0, 2.0, th, 1000);
    TactileParams p;
    p.threshold = 0;
    TactileFeatures f = compute_features(c.data(), 40, 40, p);
    EXPECT_NEAR(f.cog_x, 19.3, 1e-3);
    EXPECT_NEAR(f.cog_y, 20.6, 1e-3);
    EXPECT_NEAR(std::remainder(f.orientation - th, M_PI), 0.0, 1e-3) << th;
    EXPECT_NEAR(f.eccentricity, std::sqrt(1 - 4.0 / 16.0), 1e-3) << "variances 16 and 4";
    EXPECT_NEAR(f.m00, 1000 * 2 * M_PI * 4 * 2, 1.0);
  }
  auto round = blob(40, 40, 20, 20, 3, 3, 0, 1000);
  TactileParams p;
  p.threshold = 0;
  EXPECT_NEAR(compute_features(round.data(), 40, 40, p).eccentricity, 0.0, 1e-6);
}

TEST(TactileFeatures, NoContactIsDefinedNotNaN) {
  std::vector<double> c(56, 20.0);  // noise floor below the threshold
  TactileFeatures f = compute_features(c.data(), 7, 8, TactileParams());
  EXPECT_FALSE(f.contact);
  for (double v : {f.force, f.cog_x, f.cog_y, f.cog_x_mm, f.orientation, f.eccentricity, f.contact_area_mm2}) {
    EXPECT_FALSE(std::isnan(v));
    EXPECT_EQ(v, 0.0);
  }
  EXPECT_EQ(f.peak, 20.0);
}

TEST(TactileFeatures, ThresholdSelectsTheContactArea) {
  auto c = blob(7, 8, 3.5, 3.0, 1.2, 1.2, 0, 4000);
  TactileParams p;
  p.threshold = 4000 * std::exp(-0.5);  // cells within one sigma
  TactileFeatures f = compute_features(c.data(), 7, 8, p);
  int expect = 0;
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 8; ++x) expect += (x - 3.5) * (x - 3.5) + (y - 3.0) * (y - 3.0) < 1.44;
  EXPECT_EQ(f.contact_cells, expect);
  EXPECT_NEAR(f.cog_x, 3.5, 1e-9);
  EXPECT_NEAR(f.cog_y, 3.0, 1e-9);
}
