#include "grasp/similarity.h"

#include <cmath>
#include <stdexcept>

namespace mca::grasp {

Similarity2 Similarity2::inverse() const {
  Similarity2 r;
  r.s = 1.0 / s;
  r.alpha = -alpha;
  cv::Point2d t = r.apply_vector({-tx, -ty});
  r.tx = t.x;
  r.ty = t.y;
  return r;
}

cv::Matx33d Similarity2::matrix() const {
  const double c = s * std::cos(alpha), n = s * std::sin(alpha);
  return {c, -n, tx, n, c, ty, 0, 0, 1};
}

Similarity2 estimate_similarity(const std::vector<cv::Point2d>& from, const std::vector<cv::Point2d>& to) {
  if (from.size() != to.size()) throw std::invalid_argument("estimate_similarity: the point lists differ in length");
  return estimate_similarity(from.data(), to.data(), from.size());
}

Similarity2 estimate_similarity(const cv::Point2d* from, const cv::Point2d* to, size_t n) {
  if (n < 2) throw std::invalid_argument("estimate_similarity: need >= 2 point pairs");
  cv::Point2d mf, mt;
  for (size_t i = 0; i < n; ++i) mf += from[i], mt += to[i];
  mf *= 1.0 / double(n);
  mt *= 1.0 / double(n);
  // complex least squares: (to - mt) = z (from - mf), z = s e^{i alpha}
  double re = 0, im = 0, nn = 0;
  for (size_t i = 0; i < n; ++i) {
    cv::Point2d a = from[i] - mf, b = to[i] - mt;
    re += a.x * b.x + a.y * b.y;
    im += a.x * b.y - a.y * b.x;
    nn += a.x * a.x + a.y * a.y;
  }
  if (nn < 1e-18) throw std::invalid_argument("estimate_similarity: the source points coincide");
  Similarity2 r;
  r.s = std::hypot(re, im) / nn;
  r.alpha = std::atan2(im, re);
  cv::Point2d t = mt - r.apply_vector(mf);
  r.tx = t.x;
  r.ty = t.y;
  return r;
}

Similarity2 tactile_to_image(const Eigen::Isometry3d& T, const cv::Matx33d& K) {
  auto proj = [&](double x_mm, double y_mm) {
    Eigen::Vector3d p = T * Eigen::Vector3d(x_mm * 1e-3, y_mm * 1e-3, 0.0);
    return cv::Point2d(K(0, 0) * p.x() / p.z() + K(0, 2), K(1, 1) * p.y() / p.z() + K(1, 2));
  };
  const cv::Point2d from[5] = {{0, 0}, {10, 0}, {0, 10}, {-10, 0}, {0, -10}};
  cv::Point2d to[5];
  for (int i = 0; i < 5; ++i) to[i] = proj(from[i].x, from[i].y);
  return estimate_similarity(from, to, 5);
}

}  // namespace mca::grasp
