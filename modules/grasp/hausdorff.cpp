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
  OffsetSearch search;
  search.begin(S, ns, V, nv, half, step, metric);
  search.advance(std::numeric_limits<double>::infinity());
  return search.result();
}

void OffsetSearch::begin(const cv::Point2d* S, size_t ns, const cv::Point2d* V, size_t nv, int half, double step,
                         HausdorffMetric metric) {
  S_ = S, V_ = V, ns_ = ns, nv_ = nv, half_ = std::max(half, 0), step_ = step, metric_ = metric;
  stage_ = k_ = bi_ = bj_ = 0;
  best_ = OffsetMatch{};
  best_.distance = std::numeric_limits<double>::infinity();
}

double OffsetSearch::evaluate(cv::Point2d off) const {
  return metric_ == HausdorffMetric::kMean ? mean_hausdorff(S_, ns_, V_, nv_, off) : hausdorff(S_, ns_, V_, nv_, off);
}

double OffsetSearch::advance(double budget) {
  double spent = 0;
  const int n = 2 * half_ + 1;
  const double cost = std::max(pairs_per_offset(), 1.0);
  while (!done() && (spent == 0 || spent + cost <= budget)) {
    if (stage_ == 0) {  // the grid: offsets k * step, row by row
      const int i = k_ % n - half_, j = k_ / n - half_;
      const cv::Point2d off(i * step_, j * step_);
      const double h = evaluate(off);
      spent += cost;
      if (h < best_.distance - 1e-12) best_.distance = h, best_.offset = off, bi_ = i, bj_ = j;
      if (++k_ == n * n) {
        best_.at_border = std::abs(bi_) == half_ || std::abs(bj_) == half_;
        stage_ = 1, k_ = 0, centre_ = best_.offset;
      }
      continue;
    }
    // refine around the best so far: 5 x 5 at half steps, then 5 x 5 at eighth steps
    const double sub = stage_ == 1 ? step_ / 2 : step_ / 8;
    const int i = k_ % 5 - 2, j = k_ / 5 - 2;
    if (i || j) {
      const cv::Point2d off = centre_ + cv::Point2d(i * sub, j * sub);
      const double h = evaluate(off);
      spent += cost;
      if (h < best_.distance - 1e-12) best_.distance = h, best_.offset = off;
    }
    if (++k_ == 25) ++stage_, k_ = 0, centre_ = best_.offset;
  }
  return spent;
}

}  // namespace mca::grasp
