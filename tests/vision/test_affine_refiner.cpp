// The affine refinement of window matches (vision/affine_refiner.h) on images whose true
// warp is known: a random texture, and the same texture under an affine map with a gain
// and a bias.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <opencv2/imgproc.hpp>

#include "vision/affine_refiner.h"

using mca::vision::AffineRefiner;

namespace {

cv::Mat texture(int seed) {
  cv::Mat noise(240, 320, CV_8U);
  cv::RNG rng{uint64_t(seed)};
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat smooth;
  cv::GaussianBlur(noise, smooth, {0, 0}, 1.5);
  cv::normalize(smooth, smooth, 0, 255, cv::NORM_MINMAX);
  return smooth;
}

// The right image: right(A x + t) = gain * left(x) + bias, so that the left point p is seen
// at A p + t.
cv::Mat warped(const cv::Mat& left, const cv::Matx22d& A, cv::Point2d t, double gain, double bias) {
  cv::Mat M = (cv::Mat_<double>(2, 3) << A(0, 0), A(0, 1), t.x, A(1, 0), A(1, 1), t.y), right;
  cv::warpAffine(left, right, M, left.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  right.convertTo(right, CV_8U, gain, bias);
  return right;
}

}  // namespace

TEST(AffineRefiner, FindsTheTruePointOfAShearedScaledAndBrighterWindow) {
  const cv::Mat L = texture(1);
  const cv::Matx22d A(1.12, 0.08, -0.05, 0.95);
  const cv::Point2d t(-31.3, 4.6);
  const cv::Mat R = warped(L, A, t, 0.8, 30);
  AffineRefiner r;
  int n = 0;
  double worst = 0;
  for (int y = 60; y <= 180; y += 30)
    for (int x = 80; x <= 240; x += 40) {
      const cv::Point2d lp(x + 0.37, y + 0.61);
      const cv::Point2d truth = cv::Point2d(A(0, 0) * lp.x + A(0, 1) * lp.y, A(1, 0) * lp.x + A(1, 1) * lp.y) + t;
      cv::Point2d rp = truth + cv::Point2d(0.9, -0.7);  // where a shifted-window search left it
      double ncc = 0;
      ASSERT_TRUE(r.refine(L, lp, R, rp, 11, 3.0, ncc)) << lp;
      EXPECT_GT(ncc, 0.98) << lp;
      worst = std::max(worst, cv::norm(rp - truth));
      ++n;
    }
  std::cout << "[ figures  ] affine refinement, 1.12 / 0.95 scale, shear, gain 0.8: " << n << " points, worst "
            << worst << " px from the truth (started 1.14 px off)\n";
  EXPECT_LT(worst, 0.1);
}

TEST(AffineRefiner, RefusesFlatWindowsStartsTooFarAndWindowsOutsideTheImage) {
  const cv::Mat L = texture(2);
  const cv::Mat R = warped(L, cv::Matx22d(1, 0, 0, 1), {-20, 0}, 1, 0);
  AffineRefiner r;
  double ncc = 0;
  cv::Point2d rp(150, 100);
  const cv::Mat flat(240, 320, CV_8U, cv::Scalar(128));
  EXPECT_FALSE(r.refine(flat, {170, 100}, R, rp, 11, 3.0, ncc));
  EXPECT_EQ(rp, cv::Point2d(150, 100)) << "left as it was";
  EXPECT_EQ(ncc, -2);
  // the truth 6 px away, beyond the 3 px it may move: it fails and leaves rp, or finds a
  // place within 3 px, never farther
  for (int k = 0; k < 8; ++k) {
    const cv::Point2d start = cv::Point2d(150, 100) + 6.0 * cv::Point2d(std::cos(k * 0.785), std::sin(k * 0.785));
    rp = start;
    if (r.refine(L, {170, 100}, R, rp, 11, 3.0, ncc))
      EXPECT_LE(cv::norm(rp - start), 3.0 + 1e-9) << k;
    else
      EXPECT_EQ(rp, start) << k;
  }
  // the window reaches over the border
  rp = cv::Point2d(2, 100);
  EXPECT_FALSE(r.refine(L, {22, 100}, R, rp, 11, 3.0, ncc));
  // and within reach it comes back to the truth
  rp = cv::Point2d(151.2, 100.8);
  ASSERT_TRUE(r.refine(L, {170, 100}, R, rp, 11, 3.0, ncc));
  EXPECT_LT(cv::norm(rp - cv::Point2d(150, 100)), 0.05);
}
