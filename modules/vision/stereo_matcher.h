// Stereo correspondence of grasp points, C_l to C_r (paper sections 3.1 and 4.3).
// For a left grasp point G_l: the epipolar line L_r = F G_l (eq. 11); the right point G_r
// either
//   - contour mode (the paper's scheme): where L_r meets the right image's contour in the
//     grasp region that matches G_l's region (same orientation relative to the centre of
//     mass); G_r is the meeting point, or the region's nearest end when L_r misses it; or
//   - window mode: the best normalised cross-correlation of a w x w window (7 x 7 by
//     default) along L_r, refined to sub-pixel by a parabola. Only the part of L_r whose
//     points triangulate in front of both cameras, at a depth z in [zmin, zmax] (0.2 m to
//     10 m by default), is searched (clipped to where the image lies in undistorted
//     pixels). A left window without texture (standard deviation below min_texture), a
//     best score that is not clearly better than the best one outside its own peak
//     (uniqueness), and a match that the search back along L_l = F^T G_r (over the same
//     depth interval) does not bring back, unambiguously, to within lr_tolerance of G_l
//     are rejected, each with its reason, and so is a best score at an end of the searched
//     part of L_r (its peak may lie beyond: outside range at a depth limit, else outside
//     image). No calibration is exact, so the peak is then sought in a band either side of
//     L_r (band_px): G_r leaves L_r for the 2-D peak there when that scores clearly
//     better, and a peak beyond the band is rejected as a deviation above t.
// Then the deviations d_l, d_r of each point from the other's epipolar line (eq. 12), the
// cost C = d_l^2 + d_r^2 (eq. 13), acceptance when d_l <= t and d_r <= t, and the 3-D
// point in the head frame by triangulation. In both modes d_l and d_r measure how well the
// images agree with the calibration, which is what Table 1 reports: window mode by the
// peak's distance from L_r, contour mode by where the right contour meets it.
// Contour mode takes only a region that L_r meets in front of both cameras and in the depth
// range, and checks the triangulated point as window mode does.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "vision/affine_refiner.h"
#include "vision/features.h"
#include "vision/stereo_rig.h"

namespace mca::vision {

constexpr int kMaxBandPx = 5;  // the widest epipolar band (px either side of L_r)
// Two peaks along L_r within this NCC margin are told apart by their affine alignment.
constexpr double kAffineMargin = 0.1;
// An aligned G_r closer to L_r than this (px) is put on L_r (stereo_matcher.cpp).
constexpr double kOnLinePx = 0.5;

enum class MatchMode { kContour = 0, kWindow = 1 };

enum class MatchStatus {
  kOk = 0,
  kOutsideImage,       // the window does not fit, or the epipolar line misses the image
  kNoRegion,           // contour mode: no right grasp region matches
  kLowScore,           // best NCC below min_score
  kLeftRightMismatch,  // the search back does not land within lr_tolerance of G_l
  kDeviation,          // d_l or d_r above t (eq. 12)
  kBehind,             // no part of L_r in the image lies in front of both cameras
  kOutsideRange,       // no part of L_r in the image lies in the depth range
  kNoTexture,          // the left window's standard deviation is below min_texture
  kAmbiguous,          // another peak along L_r scores nearly as well (uniqueness)
};
constexpr int kMatchStatusCount = 10;
const char* to_string(MatchStatus s);  // a sentence, for reports
const char* reason(MatchStatus s);     // a short name, for CSV columns: "ok", "behind", ...

struct MatchParams {
  MatchMode mode = MatchMode::kWindow;
  int window_px = 7;              // NCC window size (odd)
  double max_deviation_px = 2.0;  // t: largest accepted deviation d_l, d_r (eq. 12)
  bool lr_check = true;
  double lr_tolerance = 1.0;      // px
  // Depth range (m, z in the left camera frame) of the searched part of L_r; the search is
  // always limited to points in front of both cameras. zmin <= 0: no near limit, zmax <= 0:
  // no far limit.
  double zmin = 0.2, zmax = 10.0;
  double min_score = 0.5;         // lowest accepted NCC
  // Uniqueness: with s1 the best NCC and s2 the best one outside s1's peak (the samples
  // around s1 down to where the score rises again, at least 1 px either side), a match is
  // ambiguous when s1 - s2 <= uniqueness (an NCC margin; 0: only ties). The search back
  // from G_r must be unambiguous in the same sense.
  double uniqueness = 0.02;
  double min_texture = 2.0;       // grey levels: lowest standard deviation of the left window
  // Epipolar band (window mode): a calibration is never exact, so G_r is sought up to
  // band_px either side of L_r: it leaves L_r for the 2-D NCC peak there when that beats
  // the best on L_r by more than the uniqueness margin, and d_r (eq. 12) then measures the
  // calibration's error instead of being 0. A peak farther than band_px from L_r is
  // rejected as a deviation. The search back does the same about L_l when G_r left L_r
  // (then L_l misses G_l). 0: G_r on L_r;
  // at most kMaxBandPx.
  double band_px = 2.0;
  // Affine refinement (window mode, affine_refiner.h): the accepted peak is refined by
  // aligning a window 4 px wider than window_px under an affine warp with gain and bias; it
  // may move up to band_px + 1 px. false: the NCC peak as it is.
  bool affine = true;
  double max_region_angle = 0.6;  // rad: contour mode, normals of matching regions
};

struct PointMatch {
  cv::Point2d left, right;  // image pixels (as in the images, distorted)
  double d_l = 0, d_r = 0, cost = 0;
  double score = 0;         // NCC (window) or 1 - region mismatch (contour)
  double second = -2;       // window mode: the best NCC outside the peak of `score` (-2: none)
  double lr_error = 0;
  bool accepted = false;
  MatchStatus status = MatchStatus::kOk;
  int right_region = -1;
  cv::Point3d X;            // head frame, m
};

class StereoMatcher {
 public:
  void set_rig(const StereoRig& rig);
  const StereoRig& rig() const { return rig_; }
  PointMatch match_window(const cv::Mat& left, const cv::Mat& right, cv::Point2d left_px, const MatchParams& p);
  PointMatch match_contour(const ObjectFeatures& left, const ObjectFeatures& right, cv::Point2d left_px,
                           int left_region, const MatchParams& p);

 private:
  // The best NCC of `tmpl` along the line base + s dir (undistorted coordinates) of `img`,
  // for s in [lo, hi]: the sub-pixel arc position (NaN when no window fits), its score and
  // the best score outside its peak.
  // edge: the best sample has no scored neighbour on one side (at an end of [lo, hi], or
  // where windows stop fitting); edge_lo / edge_hi: that end is the end of [lo, hi].
  // s0: the best sample's arc position; q: the peak (undistorted), base + s dir unless
  // refine() moved it off the line, by `off` (signed, px across the line) to the score
  // `peak`; beyond: the 2-D peak lies farther than the band from the line.
  // s_second: the runner-up's sub-pixel arc position, when it has scored neighbours on both
  // sides (second_inner).
  struct Hit {
    double s = std::numeric_limits<double>::quiet_NaN(), s0 = 0, s_second = 0;
    bool second_inner = false;
    double score = -2, second = -2, peak = -2, off = 0;
    cv::Point2d q;
    bool edge = false, edge_lo = false, edge_hi = false, moved = false, beyond = false;
  };
  Hit search(const cv::Mat& img, bool right_camera, cv::Point2d base, cv::Point2d dir, double lo, double hi,
             const std::vector<double>& tmpl, int w);
  // The epipolar band: the NCC on a 1 px grid along and across the line around hit's best
  // sample, out to one step beyond `band` px from the line; where its best beats the line's
  // by more than `margin`, the hit moves to that 2-D peak (sub-pixel by a quadratic fit).
  void refine(const cv::Mat& img, bool right_camera, cv::Point2d base, cv::Point2d dir, const std::vector<double>& tmpl,
              int w, double band, double margin, Hit& hit);
  // NCC of the zero-mean, unit-norm `tmpl` with the window of `img` around the undistorted
  // point q; -2 when the window does not fit or is flat.
  double ncc(const cv::Mat& img, bool right_camera, cv::Point2d q, const std::vector<double>& tmpl, int w) const;
  bool sample(const cv::Mat& img, cv::Point2d c, int w, std::vector<double>& out) const;
  void finish(PointMatch& m, const MatchParams& p) const;
  // Where an image lies in undistorted pixels: the bounding box of its undistorted border
  // (beyond the image's own rectangle under barrel distortion), at most one image size
  // outside it. Computed when a camera's image size first appears (or changes).
  struct Box {
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    double diagonal() const { return std::hypot(x1 - x0, y1 - y0); }
  };
  const Box& image_box(bool right_camera, cv::Size size);
  bool clip(const cv::Vec3d& line, const Box& box, cv::Point2d& base, cv::Point2d& dir, double& lo, double& hi) const;
  // Narrows [lo, hi] on the line base + s dir of one image to the points whose rays meet
  // the ray o + lambda v (head frame, from the other camera) in front of both cameras, with
  // a left depth in [zmin, zmax] (no limit where <= 0). false when nothing is left.
  bool depth_interval(const cv::Vec3d& o, const cv::Vec3d& v, bool right_camera, double zmin, double zmax,
                      cv::Point2d base, cv::Point2d dir, double& lo, double& hi) const;
  // The left-right check of m (matched at undistorted right point ur): the search back along
  // the left epipolar line must land within lr_tolerance of m.left, and be unique. off_line:
  // ur left L_r in the band, so the search back is refined in the band about L_l as well.
  void check_back(const cv::Mat& L, const cv::Mat& R, cv::Point2d ur, const Box& lbox, int w, const MatchParams& p,
                  bool off_line, PointMatch& m);
  // The searched part of L_r for the undistorted left point ul: base + s dir for s in
  // [lo, hi] (image, front of both cameras, depth range) and [flo, fhi] (image and front
  // only); kOk, or why nothing is left.
  MatchStatus segment(cv::Point2d ul, const Box& rbox, const MatchParams& p, cv::Point2d& base, cv::Point2d& dir, double& lo,
                      double& hi, double& flo, double& fhi) const;
  // An aligned G_r (m.right): undistorted, and put on L_r of the undistorted left point ul
  // when it lies within kOnLinePx of it, else off_line is set (the search back follows it).
  cv::Point2d settle_aligned(cv::Point2d ul, PointMatch& m, bool& off_line) const;
  // An accepted m whose triangulated point is behind a camera or outside the depth range
  // is rejected with that reason.
  void check_point(PointMatch& m, const MatchParams& p) const;
  // The edge status of a hit on [lo, hi] that the depth range narrowed from [clo, chi].
  static MatchStatus edge_status(const Hit& hit, double lo, double hi, double clo, double chi);
  static double band(const MatchParams& p) { return std::min(p.band_px, double(kMaxBandPx)); }

  StereoRig rig_;
  AffineRefiner affine_;
  cv::Matx33d M1inv_ = cv::Matx33d::eye(), M2inv_ = cv::Matx33d::eye();
  std::vector<double> tmpl_, back_tmpl_, scores_;
  std::array<double, size_t(2 * kMaxBandPx + 3) * size_t(2 * kMaxBandPx + 3)> grid_{};
  Box box_[2];
  cv::Size box_size_[2];
};

}  // namespace mca::vision
