#include "grasp/hausdorff.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mca::grasp {

namespace {
double d2(cv::Point2d a, cv::Point2d b) {
  double x = a.x - b.x, y = a.y - b.y;
  return x * x + y * y;
}
// The smallest squared distance from s to V (infinity for none), in four independent minima:
// one running minimum makes the loop wait on each comparison before the next.
double nearest2(cv::Point2d s, const cv::Point2d* V, size_t nv) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double b0 = kInf, b1 = kInf, b2 = kInf, b3 = kInf;
  size_t j = 0;
  for (; j + 4 <= nv; j += 4) {
    b0 = std::min(b0, d2(s, V[j]));
    b1 = std::min(b1, d2(s, V[j + 1]));
    b2 = std::min(b2, d2(s, V[j + 2]));
    b3 = std::min(b3, d2(s, V[j + 3]));
  }
  for (; j < nv; ++j) b0 = std::min(b0, d2(s, V[j]));
  return std::min(std::min(b0, b1), std::min(b2, b3));
}
}  // namespace

double directed_hausdorff(const cv::Point2d* S, size_t ns, const cv::Point2d* V, size_t nv, cv::Point2d off) {
  if (ns == 0) return 0;
  if (nv == 0) return std::numeric_limits<double>::infinity();
  double worst = 0;  // squared
  for (size_t i = 0; i < ns; ++i) {
    const cv::Point2d s = S[i] + off;
    double best = std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < nv; ++j) {
      double d = d2(s, V[j]);
      if (d < best) {
        best = d;
        if (best <= worst) break;  // early exit: this s cannot raise the maximum
      }
    }
    worst = std::max(worst, best);
  }
  return std::sqrt(worst);
}

double hausdorff(const cv::Point2d* S, size_t ns, const cv::Point2d* V, size_t nv, cv::Point2d off) {
  return std::max(directed_hausdorff(S, ns, V, nv, off), directed_hausdorff(V, nv, S, ns, -off));
}

static double directed_mean(const cv::Point2d* S, size_t ns, const cv::Point2d* V, size_t nv, cv::Point2d off) {
  if (ns == 0) return 0;
  if (nv == 0) return std::numeric_limits<double>::infinity();
  double sum = 0;
  for (size_t i = 0; i < ns; ++i) sum += std::sqrt(nearest2(S[i] + off, V, nv));
  return sum / double(ns);
}

double mean_hausdorff(const cv::Point2d* S, size_t ns, const cv::Point2d* V, size_t nv, cv::Point2d off) {
  return std::max(directed_mean(S, ns, V, nv, off), directed_mean(V, nv, S, ns, -off));
}

double partial_directed_hausdorff(const cv::Point2d* S, size_t ns, const cv::Point2d* V, size_t nv, double fraction,
                                  double* scratch, cv::Point2d off) {
  if (ns == 0) return 0;
  if (nv == 0) return std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < ns; ++i) scratch[i] = nearest2(S[i] + off, V, nv);
  size_t k = size_t(std::ceil(std::clamp(fraction, 0.0, 1.0) * double(ns)));
  k = std::clamp<size_t>(k, 1, ns);
  std::nth_element(scratch, scratch + (k - 1), scratch + ns);
  return std::sqrt(scratch[k - 1]);
}

OffsetMatch search_offset(const cv::Point2d* S, size_t ns, const cv::Point2d* V, size_t nv, int half, double step,
                          HausdorffMetric metric) {
  auto hausdorff = [metric](const cv::Point2d* a, size_t na, const cv::Point2d* b, size_t nb, cv::Point2d off) {
    return metric == HausdorffMetric::kMean ? mean_hausdorff(a, na, b, nb, off) : grasp::hausdorff(a, na, b, nb, off);
  };
  OffsetMatch best;
  best.distance = std::numeric_limits<double>::infinity();
  int bi = 0, bj = 0;
  for (int j = -half; j <= half; ++j)
    for (int i = -half; i <= half; ++i) {
      cv::Point2d off(i * step, j * step);
      double h = hausdorff(S, ns, V, nv, off);
      if (h < best.distance - 1e-12) {
        best.distance = h;
        best.offset = off;
        bi = i, bj = j;
      }
    }
  best.at_border = std::abs(bi) == half || std::abs(bj) == half;
  // refine around the best grid offset: 5 x 5 at half steps, then 5 x 5 at eighth steps
  for (double sub : {step / 2, step / 8}) {
    const cv::Point2d c = best.offset;
    for (int j = -2; j <= 2; ++j)
      for (int i = -2; i <= 2; ++i) {
        if (!i && !j) continue;
        cv::Point2d off = c + cv::Point2d(i * sub, j * sub);
        double h = hausdorff(S, ns, V, nv, off);
        if (h < best.distance - 1e-12) {
          best.distance = h;
          best.offset = off;
        }
      }
  }
  return best;
}

}  // namespace mca::grasp
