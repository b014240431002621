// Bilinear interpolation of an 8-bit grey image, shared by the matcher's windows, the affine
// refinement and the edge profiles of the feature extractor.
#pragma once
#include <cmath>
#include <opencv2/core.hpp>

namespace mca::vision {

// The grey level of `img` (CV_8U) at (x, y); the caller keeps x in [0, cols - 1) and y in
// [0, rows - 1).
inline double bilinear(const cv::Mat& img, double x, double y) {
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  const uchar* r0 = img.ptr<uchar>(y0);
  const uchar* r1 = img.ptr<uchar>(y0 + 1);
  return (r0[x0] * (1 - fx) + r0[x0 + 1] * fx) * (1 - fy) + (r1[x0] * (1 - fx) + r1[x0 + 1] * fx) * fy;
}

}  // namespace mca::vision
