#include "vision/stereo_matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vision/bilinear.h"
#include "vision/input_limits.h"

namespace mca::vision {

const char* to_string(MatchStatus s) {
  switch (s) {
    case MatchStatus::kOk: return "ok";
    case MatchStatus::kOutsideImage: return "epipolar line outside the image";
    case MatchStatus::kNoRegion: return "no matching grasp region";
    case MatchStatus::kLowScore: return "correlation below min_score";
    case MatchStatus::kLeftRightMismatch: return "left-right check failed";
    case MatchStatus::kDeviation: return "deviation above threshold";
    case MatchStatus::kBehind: return "no part of the epipolar line in front of both cameras";
    case MatchStatus::kOutsideRange: return "no part of the epipolar line in the depth range";
    case MatchStatus::kNoTexture: return "left window without texture";
    case MatchStatus::kAmbiguous: return "ambiguous: another peak scores nearly as well";
  }
  return "?";
}

const char* reason(MatchStatus s) {
  switch (s) {
    case MatchStatus::kOk: return "ok";
    case MatchStatus::kOutsideImage: return "outside image";
    case MatchStatus::kNoRegion: return "no region";
    case MatchStatus::kLowScore: return "low score";
    case MatchStatus::kLeftRightMismatch: return "left-right";
    case MatchStatus::kDeviation: return "deviation above t";
    case MatchStatus::kBehind: return "behind";
    case MatchStatus::kOutsideRange: return "outside range";
    case MatchStatus::kNoTexture: return "no texture";
    case MatchStatus::kAmbiguous: return "ambiguous";
  }
  return "?";
}

namespace {
// Zero-mean, unit-norm window so that NCC is a dot product. Returns the window's standard
// deviation before (grey levels); 0 when flat (then `v` is only made zero-mean).
double normalise(std::vector<double>& v) {
  double m = 0;
  for (double x : v) m += x;
  m /= double(v.size());
  double ss = 0;
  for (double& x : v) {
    x -= m;
    ss += x * x;
  }
  if (ss < 1e-9) return 0;
  double inv = 1.0 / std::sqrt(ss);
  for (double& x : v) x *= inv;
  return std::sqrt(ss / double(v.size()));
}
}  // namespace

bool StereoMatcher::sample(const cv::Mat& img, cv::Point2d c, int w, std::vector<double>& out) const {
  const int h = w / 2;
  if (c.x - h < 0 || c.y - h < 0 || c.x + h >= img.cols - 1 || c.y + h >= img.rows - 1) return false;
  out.resize(size_t(w) * size_t(w));
  size_t k = 0;
  for (int j = -h; j <= h; ++j)
    for (int i = -h; i <= h; ++i) out[k++] = bilinear(img, c.x + i, c.y + j);
  return true;
}

const StereoMatcher::Box& StereoMatcher::image_box(bool right_camera, cv::Size size) {
  Box& b = box_[right_camera];
  if (box_size_[right_camera] == size) return b;
  box_size_[right_camera] = size;
  const double w = size.width - 1, h = size.height - 1;
  b = Box{0, 0, w, h};
  if ((right_camera ? rig_.D2 : rig_.D1).empty()) return b;
  // the border, every 4 px, undistorted
  Box u{1e300, 1e300, -1e300, -1e300};
  auto add = [&](double x, double y) {
    const cv::Point2d q = right_camera ? rig_.undistort_right({x, y}) : rig_.undistort_left({x, y});
    if (!std::isfinite(q.x) || !std::isfinite(q.y)) return;
    u.x0 = std::min(u.x0, q.x), u.y0 = std::min(u.y0, q.y), u.x1 = std::max(u.x1, q.x), u.y1 = std::max(u.y1, q.y);
  };
  for (double x = 0; x < w; x += 4) add(x, 0), add(x, h);
  for (double y = 0; y < h; y += 4) add(0, y), add(w, y);
  add(w, 0), add(w, h);
  if (!(u.x1 > u.x0 && u.y1 > u.y0)) return b;  // nothing finite: the image's own rectangle
  b = Box{std::clamp(std::min(u.x0, 0.0), -w, 0.0), std::clamp(std::min(u.y0, 0.0), -h, 0.0),
          std::clamp(std::max(u.x1, w), w, 2 * w), std::clamp(std::max(u.y1, h), h, 2 * h)};
  return b;
}

bool StereoMatcher::clip(const cv::Vec3d& l, const Box& box, cv::Point2d& base, cv::Point2d& dir, double& lo,
                         double& hi) const {
  // the line as base + s * dir, |dir| = 1, base the foot of the box centre; a line that
  // is not finite (a degenerate calibration) or not normalised misses the image
  if (!std::isfinite(l[0]) || !std::isfinite(l[1]) || !std::isfinite(l[2]) || std::abs(std::hypot(l[0], l[1]) - 1) > 1e-6)
    return false;
  dir = cv::Point2d(-l[1], l[0]);
  cv::Point2d c((box.x0 + box.x1) / 2, (box.y0 + box.y1) / 2);
  double dist = l[0] * c.x + l[1] * c.y + l[2];
  base = c - dist * cv::Point2d(l[0], l[1]);
  lo = -1e9, hi = 1e9;
  auto bound = [&](double b, double d, double min, double max) {
    if (std::abs(d) < 1e-12) return b >= min && b <= max;
    double s1 = (min - b) / d, s2 = (max - b) / d;
    lo = std::max(lo, std::min(s1, s2));
    hi = std::min(hi, std::max(s1, s2));
    return true;
  };
  if (!bound(base.x, dir.x, box.x0, box.x1) || !bound(base.y, dir.y, box.y0, box.y1)) return false;
  return std::isfinite(lo) && std::isfinite(hi) && hi > lo;
}

void StereoMatcher::set_rig(const StereoRig& rig) {
  rig_ = rig;
  box_size_[0] = box_size_[1] = cv::Size();  // the boxes again, for these cameras
  M1inv_ = rig_.M1.inv();  // C_l^-1, C_r^-1 of eq. 8: pixel -> ray
  M2inv_ = rig_.M2.inv();
  // the windows at their largest now, so that no later call allocates for them (a path
  // taken for the first time, such as the first left-right check, must not allocate)
  const size_t most = size_t(limits::kMaxWindowPx) * size_t(limits::kMaxWindowPx);
  tmpl_.reserve(most);
  back_tmpl_.reserve(most);
  affine_.reserve(limits::kMaxWindowPx + 4);  // its window is 4 px wider
}

bool StereoMatcher::depth_interval(const cv::Vec3d& o, const cv::Vec3d& v, bool right_camera, double zmin, double zmax,
                                   cv::Point2d base, cv::Point2d dir, double& lo, double& hi) const {
  // X(lambda) = o + lambda v, lambda > 0 the depth along the fixed camera's ray. Every
  // condition is linear in lambda: a + lambda b >= c (or <= c) narrows [l0, l1].
  constexpr double kFront = 1e-6;  // m: "in front" means at least a micrometre deep
  double l0 = kFront, l1 = 1e6;    // at a million metres the point is at the vanishing point
  auto bound = [&](double a, double b, double c, bool at_least) {
    if (!std::isfinite(a) || !std::isfinite(b)) return false;
    if (std::abs(b) < 1e-15) return at_least ? a >= c : a <= c;
    const double l = (c - a) / b;
    if ((b > 0) == at_least) l0 = std::max(l0, l);
    else l1 = std::min(l1, l);
    return true;
  };
  const cv::Vec3d ro = rig_.R * o + rig_.T, rv = rig_.R * v;
  // cheirality: in front of the left camera (z) and of the right one (z of R X + T)
  if (!bound(o[2], v[2], kFront, true) || !bound(ro[2], rv[2], kFront, true)) return false;
  if (zmin > 0 && !bound(o[2], v[2], zmin, true)) return false;
  if (zmax > 0 && !bound(o[2], v[2], zmax, false)) return false;
  if (!(l1 >= l0)) return false;
  // both ends into the searched image (undistorted pixels); between them the projection of
  // the ray runs monotonically along the epipolar line, as its depth there stays positive
  double s[2];
  for (int k = 0; k < 2; ++k) {
    const double l = k ? l1 : l0;
    const cv::Vec3d q = right_camera ? rig_.M2 * (ro + l * rv) : rig_.M1 * (o + l * v);
    s[k] = (cv::Point2d(q[0] / q[2], q[1] / q[2]) - base).dot(dir);
  }
  if (!std::isfinite(s[0]) || !std::isfinite(s[1])) return false;
  lo = std::max(lo, std::min(s[0], s[1]));
  hi = std::min(hi, std::max(s[0], s[1]));
  return hi >= lo;
}

MatchStatus StereoMatcher::edge_status(const Hit& hit, double lo, double hi, double clo, double chi) {
  if ((hit.edge_lo && lo > clo + 1e-9) || (hit.edge_hi && hi < chi - 1e-9)) return MatchStatus::kOutsideRange;
  return MatchStatus::kOutsideImage;
}

MatchStatus StereoMatcher::segment(cv::Point2d ul, const Box& rbox, const MatchParams& p, cv::Point2d& base, cv::Point2d& dir,
                                   double& lo, double& hi, double& flo, double& fhi) const {
  // L_r = F G_l (eq. 11), in undistorted pixels, clipped to the right image
  if (!clip(rig_.line_in_right(ul), rbox, base, dir, lo, hi)) return MatchStatus::kOutsideImage;
  // the left ray through G_l, X = lambda C_l^-1 G_l (eq. 8): where on L_r its points lie
  // in front of both cameras, and where in the depth range
  const cv::Vec3d ray = M1inv_ * cv::Vec3d(ul.x, ul.y, 1.0), origin(0, 0, 0);
  const cv::Vec3d v = ray * (1.0 / ray[2]);
  flo = lo, fhi = hi;
  if (!depth_interval(origin, v, true, 0, 0, base, dir, flo, fhi)) return MatchStatus::kBehind;
  if (!depth_interval(origin, v, true, p.zmin, p.zmax, base, dir, lo, hi)) return MatchStatus::kOutsideRange;
  return MatchStatus::kOk;
}

void StereoMatcher::check_point(PointMatch& m, const MatchParams& p) const {
  if (!m.accepted) return;
  // the triangulated point itself: in front of both cameras and in the range
  const cv::Vec3d X(m.X.x, m.X.y, m.X.z);
  const double zr = (rig_.R * X + rig_.T)[2];
  if (!(m.X.z > 0) || !(zr > 0)) m.status = MatchStatus::kBehind;
  else if ((p.zmin > 0 && m.X.z < p.zmin) || (p.zmax > 0 && m.X.z > p.zmax)) m.status = MatchStatus::kOutsideRange;
  m.accepted = m.status == MatchStatus::kOk;
}

PointMatch StereoMatcher::match_window(const cv::Mat& L, const cv::Mat& R, cv::Point2d left_px, const MatchParams& p) {
  PointMatch m;
  m.left = left_px;
  // scores for the longest line of either image: the back search, which may run for the
  // first time long after the first call, then does not allocate
  const Box& lbox = image_box(false, L.size());
  const Box& rbox = image_box(true, R.size());
  const size_t longest = size_t(std::max(lbox.diagonal(), rbox.diagonal())) + 3;
  if (scores_.capacity() < longest) scores_.reserve(longest);
  const int w = std::clamp(p.window_px | 1, 3, limits::kMaxWindowPx);
  if (!sample(L, left_px, w, tmpl_)) {
    m.status = MatchStatus::kOutsideImage;
    return m;
  }
  const double texture = normalise(tmpl_);
  if (!(texture > 0) || texture < p.min_texture) {
    m.status = MatchStatus::kNoTexture;
    return m;
  }
  const cv::Point2d ul = rig_.undistort_left(left_px);
  cv::Point2d base, dir;
  double lo, hi, flo, fhi;
  m.status = segment(ul, rbox, p, base, dir, lo, hi, flo, fhi);
  if (m.status != MatchStatus::kOk) return m;
  Hit hit = search(R, true, base, dir, lo, hi, tmpl_, w);
  if (std::isnan(hit.s)) {
    m.status = MatchStatus::kOutsideImage;
    return m;
  }
  m.second = hit.second;
  // Two peaks close in NCC (a repeating pattern, a surface seen under different angles): the
  // affine alignment of each (affine_refiner.h) decides when it prefers one by more than the
  // uniqueness margin; that one is then refined already. pick: 0 NCC alone, 1 the best, 2
  // the runner-up.
  const int n_aligned = w + 4;
  const double reach = band(p) + 1;
  int pick = 0;
  cv::Point2d aligned[2];
  bool paired = false, ok0 = false;  // both peaks aligned; the best's alignment succeeded
  if (p.affine && !hit.edge && hit.second_inner && hit.second >= p.min_score && hit.score - hit.second <= kAffineMargin) {
    paired = true;
    aligned[0] = rig_.distort_right(hit.q);
    aligned[1] = rig_.distort_right(base + hit.s_second * dir);
    double a0 = -2, a1 = -2;
    ok0 = affine_.refine(L, left_px, R, aligned[0], n_aligned, reach, a0);
    const bool ok1 = affine_.refine(L, left_px, R, aligned[1], n_aligned, reach, a1);
    if (ok1 && a1 > a0 + p.uniqueness) pick = 2;
    else if (ok0 && a0 > a1 + p.uniqueness) pick = 1;
  }
  if (pick == 2) {
    std::swap(hit.score, hit.second);
    hit.s = hit.s0 = hit.s_second;
    hit.peak = hit.score;
  }
  if (hit.score < p.min_score) m.status = MatchStatus::kLowScore;
  else if (pick == 0 && hit.second > -2 && hit.score - hit.second <= p.uniqueness) m.status = MatchStatus::kAmbiguous;
  else if (pick == 0 && hit.edge) m.status = edge_status(hit, lo, hi, flo, fhi);
  else if (pick == 0) refine(R, true, base, dir, tmpl_, w, band(p), p.uniqueness, hit);
  if (hit.beyond) m.status = MatchStatus::kDeviation;
  m.score = hit.peak;
  m.right = pick ? aligned[pick - 1] : rig_.distort_right(hit.q);
  if (!pick && p.affine && m.status == MatchStatus::kOk) {
    // the best's alignment from where the band left it (already done when it stayed put)
    double a = -2;
    if (paired && !hit.moved) {
      if (ok0) m.right = aligned[0], pick = 1;
    } else if (affine_.refine(L, left_px, R, m.right, n_aligned, reach, a)) {
      pick = 1;
    }
  }
  bool off_line = hit.moved;
  const cv::Point2d ur = pick ? settle_aligned(ul, m, off_line) : hit.q;
  if (p.lr_check && m.status == MatchStatus::kOk) check_back(L, R, ur, lbox, w, p, off_line, m);
  finish(m, p);
  check_point(m, p);
  return m;
}

cv::Point2d StereoMatcher::settle_aligned(cv::Point2d ul, PointMatch& m, bool& off_line) const {
  // Aligned, G_r may leave L_r by the calibration's error, and the search back then follows
  // it off L_l. Less than kOnLinePx off is no evidence against the calibration (the
  // alignment's own noise is a few hundredths of a pixel): G_r then goes to its foot on L_r.
  cv::Point2d ur = rig_.undistort_right(m.right);
  const cv::Vec3d l = rig_.line_in_right(ul);  // a x + b y + c = 0 with a^2 + b^2 = 1
  const double d = l[0] * ur.x + l[1] * ur.y + l[2];
  if (std::abs(d) < kOnLinePx) {
    ur -= cv::Point2d(l[0] * d, l[1] * d);
    m.right = rig_.distort_right(ur);
  } else {
    off_line = true;
  }
  return ur;
}

void StereoMatcher::check_back(const cv::Mat& L, const cv::Mat& R, cv::Point2d ur, const Box& lbox, int w,
                               const MatchParams& p, bool off_line, PointMatch& m) {
  // back along L_l = F^T G_r (eq. 11) over the same depth interval, now on the right ray
  // through G_r: X = -R^T T + lambda R^T C_r^-1 G_r
  std::vector<double>& rt = back_tmpl_;
  if (sample(R, m.right, w, rt) && normalise(rt) > 0) {
    cv::Point2d b2, d2;
    double lo2, hi2;
    const cv::Vec3d rray = M2inv_ * cv::Vec3d(ur.x, ur.y, 1.0);
    const cv::Vec3d o2 = -(rig_.R.t() * rig_.T), v2 = rig_.R.t() * (rray * (1.0 / rray[2]));
    Hit back;
    if (clip(rig_.line_in_left(ur), lbox, b2, d2, lo2, hi2) &&
        depth_interval(o2, v2, false, p.zmin, p.zmax, b2, d2, lo2, hi2)) {
      back = search(L, false, b2, d2, lo2, hi2, rt, w);
      // G_r off L_r: L_l misses G_l by about d_l, so the peak back is followed off L_l too
      if (off_line && !back.edge) refine(L, false, b2, d2, rt, w, band(p), p.uniqueness, back);
    }
    if (std::isnan(back.s) || back.beyond) {
      m.status = MatchStatus::kLeftRightMismatch;
    } else {
      cv::Point2d bp = rig_.distort_left(back.q);
      m.lr_error = std::hypot(bp.x - m.left.x, bp.y - m.left.y);
      if (m.lr_error > p.lr_tolerance) m.status = MatchStatus::kLeftRightMismatch;
      else if (back.second > -2 && back.score - back.second <= p.uniqueness) m.status = MatchStatus::kAmbiguous;
    }
  }
}

PointMatch StereoMatcher::match_contour(const ObjectFeatures& lf, const ObjectFeatures& rf, cv::Point2d left_px,
                                        int left_region, const MatchParams& p) {
  PointMatch m;
  m.left = left_px;
  if (!rf.found || left_region < 0 || left_region >= int(lf.regions.size())) {
    m.status = MatchStatus::kNoRegion;
    return m;
  }
  const GraspRegion& gl = lf.regions[size_t(left_region)];
  const cv::Point2d ul = rig_.undistort_left(left_px);
  // the part of L_r in front of both cameras and in the depth range, as in window mode
  // (the regions lie in the image, so the line is only clipped to a box far around it)
  const Box far{-1e5, -1e5, 1e5, 1e5};
  cv::Point2d base, dir;
  double lo, hi, flo, fhi;
  const MatchStatus line = segment(ul, far, p, base, dir, lo, hi, flo, fhi);
  if (line != MatchStatus::kOk) {
    m.status = line == MatchStatus::kOutsideImage ? MatchStatus::kNoRegion : line;
    return m;
  }
  const cv::Vec3d Lr = rig_.line_in_right(ul);
  double best = std::numeric_limits<double>::infinity();
  bool in_front = false, some = false;  // of the regions that match: any in front, any at all
  for (size_t i = 0; i < rf.regions.size(); ++i) {
    const GraspRegion& g = rf.regions[i];
    double turn = std::acos(std::clamp(g.normal.dot(gl.normal), -1.0, 1.0));
    if (turn > p.max_region_angle) continue;
    // the region in undistorted coordinates; where does L_r meet it?
    cv::Point2d a = rig_.undistort_right(g.p0), b = rig_.undistort_right(g.p1);
    double da = Lr[0] * a.x + Lr[1] * a.y + Lr[2], db = Lr[0] * b.x + Lr[1] * b.y + Lr[2];
    cv::Point2d hit;
    double miss;
    if (da * db <= 0 && da != db) {
      hit = a + (da / (da - db)) * (b - a);
      miss = 0;
    } else {
      hit = std::abs(da) < std::abs(db) ? a : b;
      miss = std::min(std::abs(da), std::abs(db));
    }
    // where along L_r: only the searched part of it (half a pixel of slack at its ends)
    const double s = (hit - base).dot(dir);
    some = true;
    if (!(s >= flo - 0.5 && s <= fhi + 0.5)) continue;
    in_front = true;
    if (!(s >= lo - 0.5 && s <= hi + 0.5)) continue;
    double dphi = std::abs(std::remainder(g.phi - gl.phi, 2 * CV_PI));
    double cost = miss + 0.1 * turn + 0.05 * dphi;  // the line must reach the region first
    if (cost < best) {
      best = cost;
      m.right = rig_.distort_right(hit);
      m.right_region = int(i);
      m.score = 1.0 - turn / CV_PI;
    }
  }
  if (m.right_region < 0) {
    m.status = !some ? MatchStatus::kNoRegion : in_front ? MatchStatus::kOutsideRange : MatchStatus::kBehind;
    return m;
  }
  finish(m, p);
  check_point(m, p);
  return m;
}

void StereoMatcher::finish(PointMatch& m, const MatchParams& p) const {
  if (m.status == MatchStatus::kOutsideImage || m.status == MatchStatus::kNoRegion) {
    m.accepted = false;
    return;
  }
  const cv::Point2d ul = rig_.undistort_left(m.left), ur = rig_.undistort_right(m.right);
  m.d_r = line_distance(rig_.line_in_right(ul), ur);  // eq. 12
  m.d_l = line_distance(rig_.line_in_left(ur), ul);
  m.cost = m.d_l * m.d_l + m.d_r * m.d_r;             // eq. 13
  if (m.status == MatchStatus::kOk && (m.d_l > p.max_deviation_px || m.d_r > p.max_deviation_px)) m.status = MatchStatus::kDeviation;
  m.accepted = m.status == MatchStatus::kOk;
  m.X = rig_.triangulate(ul, ur);
}

}  // namespace mca::vision
