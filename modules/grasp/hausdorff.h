// Hausdorff distances between point sets (paper section 4.2, eq. 14, after Huttenlocher,
// Klanderman and Rucklidge 1993):
//   directed   h(S, V) = max_{s in S} min_{v in V} ||s - v||
//   symmetric  H(S, V) = max(h(S, V), h(V, S))
//   partial    h_f(S, V) = the K-th smallest of the min-distances, K = ceil(f |S|): robust to
//              a fraction 1 - f of outliers (f = 1 gives h)
// All exact by definition (with Huttenlocher's early exit, which never changes the result),
// and a search of the offset t of S over a window that minimises H(S + t, V).
#pragma once
#include <opencv2/core.hpp>
#include <vector>

namespace mca::grasp {

double directed_hausdorff(const cv::Point2d* S, size_t ns, const cv::Point2d* V, size_t nv, cv::Point2d offset = {});
double hausdorff(const cv::Point2d* S, size_t ns, const cv::Point2d* V, size_t nv, cv::Point2d offset = {});
// `scratch` must hold at least ns doubles (no allocation).
double partial_directed_hausdorff(const cv::Point2d* S, size_t ns, const cv::Point2d* V, size_t nv, double fraction,
                                  double* scratch, cv::Point2d offset = {});

// The modified Hausdorff distance (Dubuisson and Jain 1994): eq. 14 with the max over S
// replaced by the mean, in both directions, M(S, V) = max(mean_s min_v ||s - v||,
// mean_v min_s ||v - s||). Between a contact area and a contour line the max of eq. 14 is
// set by the area's width alone and stays flat along the line; the mean is not.
double mean_hausdorff(const cv::Point2d* S, size_t ns, const cv::Point2d* V, size_t nv, cv::Point2d offset = {});

enum class HausdorffMetric { kMax, kMean };  // hausdorff() or mean_hausdorff()

struct OffsetMatch {
  cv::Point2d offset;    // added to S
  double distance = 0;   // H(S + offset, V) (or M with HausdorffMetric::kMean)
  bool at_border = false;  // the best offset lies on the window's edge: the true one may be outside
};

// Tries offsets k * step for k in [-half, half] in both axes (half = 3, step = 1: the paper's
// 7 x 7 window), then refines around the best in steps of step / 2 and step / 8.
OffsetMatch search_offset(const cv::Point2d* S, size_t ns, const cv::Point2d* V, size_t nv, int half = 3, double step = 1.0,
                          HausdorffMetric metric = HausdorffMetric::kMax);

// search_offset in pieces, for a loop that must not spend a large search in one cycle:
// begin(), then advance(budget) until done(). Each advance evaluates whole offsets, in
// search_offset's order, until `budget` point pairs (one distance each) are compared, at
// least one offset; the result is search_offset's. S and V must stay in place until done.
class OffsetSearch {
 public:
  void begin(const cv::Point2d* S, size_t ns, const cv::Point2d* V, size_t nv, int half = 3, double step = 1.0,
             HausdorffMetric metric = HausdorffMetric::kMax);
  double advance(double budget_pairs);  // the pairs compared
  bool done() const { return stage_ >= 3; }
  const OffsetMatch& result() const { return best_; }
  double pairs_per_offset() const { return 2.0 * double(ns_) * double(nv_); }  // both directions

 private:
  double evaluate(cv::Point2d offset) const;
  const cv::Point2d *S_ = nullptr, *V_ = nullptr;
  size_t ns_ = 0, nv_ = 0;
  int half_ = 3;
  double step_ = 1.0;
  HausdorffMetric metric_ = HausdorffMetric::kMax;
  int stage_ = 3, k_ = 0, bi_ = 0, bj_ = 0;  // stage 0: the grid, 1: half steps, 2: eighth steps
  cv::Point2d centre_;                       // of the refinement stage
  OffsetMatch best_;
};

}  // namespace mca::grasp
