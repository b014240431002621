// Stereo correspondence of grasp points, C_l to C_r (paper sections 3.1 and 4.3).
// For a left grasp point G_l: the epipolar line L_r = F G_l (eq. 11); the right point G_r
// either
//   - contour mode (the paper's scheme): where L_r meets the right image's contour in the
//     grasp region that matches G_l's region (same orientation relative to the centre of
//     mass); G_r is the meeting point, or the region's nearest end when L_r misses it; or
//   - window mode: the best normalised cross-correlation of a w x w window (7 x 7 by
//     default) along L_r, refined to sub-pixel by a parabola, optionally bounded by a depth
//     range, and checked left-right (searching back along L_l = F^T G_r must land on G_l).
// Then the deviations d_l, d_r of each point from the other's epipolar line (eq. 12), the
// cost C = d_l^2 + d_r^2 (eq. 13), acceptance when d_l <= t and d_r <= t, and the 3-D
// point in the head frame by triangulation. Window mode puts G_r on L_r, so there d_l and
// d_r only measure the sub-pixel step; contour mode measures how well the independently
// extracted right contour agrees with the calibration, which is what Table 1 reports.
#pragma once
#include <opencv2/core.hpp>
#include <vector>

#include "vision/features.h"
#include "vision/stereo_rig.h"

namespace mca::vision {

enum class MatchMode { kContour = 0, kWindow = 1 };

enum class MatchStatus { kOk = 0, kOutsideImage, kNoRegion, kLowScore, kLeftRightMismatch, kDeviation };
const char* to_string(MatchStatus s);

struct MatchParams {
  MatchMode mode = MatchMode::kWindow;
  int window_px = 7;              // NCC window size (odd)
  double max_deviation_px = 2.0;  // t: largest accepted deviation d_l, d_r (eq. 12)
  bool lr_check = true;
  double lr_tolerance = 1.0;      // px
  double zmin = 0, zmax = 0;      // depth range (m) that bounds the search; 0 = the whole line
  double min_score = 0.5;         // lowest accepted NCC
  double max_region_angle = 0.6;  // rad: contour mode, normals of matching regions
};

struct PointMatch {
  cv::Point2d left, right;  // image pixels (as in the images, distorted)
  double d_l = 0, d_r = 0, cost = 0;
  double score = 0;         // NCC (window) or 1 - region mismatch (contour)
  double lr_error = 0;
  bool accepted = false;
  MatchStatus status = MatchStatus::kOk;
  int right_region = -1;
  cv::Point3d X;            // head frame, m
};

class StereoMatcher {
 public:
  void set_rig(const StereoRig& rig) { rig_ = rig; }
  const StereoRig& rig() const { return rig_; }
  PointMatch match_window(const cv::Mat& left, const cv::Mat& right, cv::Point2d left_px, const MatchParams& p);
  PointMatch match_contour(const ObjectFeatures& left, const ObjectFeatures& right, cv::Point2d left_px,
                           int left_region, const MatchParams& p);

 private:
  // best NCC position of `tmpl` along the line (undistorted coords) in `img`; returns the
  // sub-pixel arc position, or NaN
  double search(const cv::Mat& img, const cv::Vec3d& line, bool right_camera, double s_lo, double s_hi,
                const std::vector<double>& tmpl, int w, double& score, cv::Point2d& base, cv::Point2d& dir);
  bool sample(const cv::Mat& img, cv::Point2d c, int w, std::vector<double>& out) const;
  void finish(PointMatch& m, const MatchParams& p) const;
  bool clip(const cv::Vec3d& line, cv::Size size, cv::Point2d& base, cv::Point2d& dir, double& lo, double& hi) const;

  StereoRig rig_;
  std::vector<double> tmpl_, back_tmpl_, cand_, scores_;
};

}  // namespace mca::vision
