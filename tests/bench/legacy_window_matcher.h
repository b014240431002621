// The window-mode search of vision::StereoMatcher as it was before its constraints (commit
// 1218a73): the whole clipped epipolar line (or a depth range widened by w px either side),
// no cheirality, uniqueness or texture checks, and a search back in a band of +-4 w around
// G_l. Kept only as the benchmark's baseline for the constrained search; not used elsewhere.
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

#include "vision/input_limits.h"
#include "vision/stereo_matcher.h"

namespace mca::bench {

class LegacyWindowMatcher {
 public:
  void set_rig(const vision::StereoRig& rig) { rig_ = rig; }

  // (right point, NCC score, accepted) as the old match_window computed them
  struct Result {
    cv::Point2d right;
    double score = 0;
    bool ok = false;
    double z = 0;
  };

  Result match(const cv::Mat& L, const cv::Mat& R, cv::Point2d left_px, const vision::MatchParams& p) {
    Result m;
    const int w = std::clamp(p.window_px | 1, 3, vision::limits::kMaxWindowPx);
    if (!sample(L, left_px, w, tmpl_) || !normalise(tmpl_)) return m;
    const cv::Point2d ul = rig_.undistort_left(left_px);
    const cv::Vec3d Lr = rig_.line_in_right(ul);
    double s_lo = -1e9, s_hi = 1e9;
    cv::Point2d base, dir;
    if (p.zmax > p.zmin && p.zmin > 0) {
      double lo, hi;
      if (!clip(Lr, R.size(), base, dir, lo, hi)) return m;
      cv::Vec3d ray = rig_.M1.inv() * cv::Vec3d(ul.x, ul.y, 1.0);
      double s[2];
      for (int k = 0; k < 2; ++k) {
        double z = k ? p.zmax : p.zmin;
        cv::Vec3d X = ray * (z / ray[2]);
        cv::Vec3d q = rig_.M2 * (rig_.R * X + rig_.T);
        s[k] = (cv::Point2d(q[0] / q[2], q[1] / q[2]) - base).dot(dir);
      }
      s_lo = std::min(s[0], s[1]) - w;
      s_hi = std::max(s[0], s[1]) + w;
    }
    double score = 0;
    double s = search(R, Lr, true, s_lo, s_hi, tmpl_, w, score, base, dir);
    if (std::isnan(s)) return m;
    const cv::Point2d ur = base + s * dir;
    m.right = rig_.distort_right(ur);
    m.score = score;
    m.ok = score >= p.min_score;
    if (p.lr_check && m.ok && sample(R, m.right, w, back_) && normalise(back_)) {
      const cv::Vec3d Ll = rig_.line_in_left(ur);
      double sc2 = 0, lo2, hi2;
      cv::Point2d b2, d2;
      if (!clip(Ll, L.size(), b2, d2, lo2, hi2)) b2 = d2 = cv::Point2d(std::nan(""), std::nan(""));
      double s0 = (ul - b2).dot(d2);
      double s2 = search(L, Ll, false, s0 - 4 * w, s0 + 4 * w, back_, w, sc2, b2, d2);
      if (std::isnan(s2)) {
        m.ok = false;
      } else {
        cv::Point2d back = rig_.distort_left(b2 + s2 * d2);
        m.ok = std::hypot(back.x - left_px.x, back.y - left_px.y) <= p.lr_tolerance;
      }
    }
    m.z = rig_.triangulate(ul, ur).z;
    return m;
  }

 private:
  static bool normalise(std::vector<double>& v) {
    double mean = 0;
    for (double x : v) mean += x;
    mean /= double(v.size());
    double ss = 0;
    for (double& x : v) {
      x -= mean;
      ss += x * x;
    }
    if (ss < 1e-9) return false;
    const double inv = 1.0 / std::sqrt(ss);
    for (double& x : v) x *= inv;
    return true;
  }
  static double bilinear(const cv::Mat& img, double x, double y) {
    int x0 = int(std::floor(x)), y0 = int(std::floor(y));
    double fx = x - x0, fy = y - y0;
    const uchar* r0 = img.ptr<uchar>(y0);
    const uchar* r1 = img.ptr<uchar>(y0 + 1);
    return (r0[x0] * (1 - fx) + r0[x0 + 1] * fx) * (1 - fy) + (r1[x0] * (1 - fx) + r1[x0 + 1] * fx) * fy;
  }
  static bool sample(const cv::Mat& img, cv::Point2d c, int w, std::vector<double>& out) {
    const int h = w / 2;
    if (c.x - h < 0 || c.y - h < 0 || c.x + h >= img.cols - 1 || c.y + h >= img.rows - 1) return false;
    out.resize(size_t(w) * size_t(w));
    size_t k = 0;
    for (int j = -h; j <= h; ++j)
      for (int i = -h; i <= h; ++i) out[k++] = bilinear(img, c.x + i, c.y + j);
    return true;
  }
  static bool clip(const cv::Vec3d& l, cv::Size size, cv::Point2d& base, cv::Point2d& dir, double& lo, double& hi) {
    if (!std::isfinite(l[0]) || !std::isfinite(l[1]) || !std::isfinite(l[2]) || std::abs(std::hypot(l[0], l[1]) - 1) > 1e-6)
      return false;
    dir = cv::Point2d(-l[1], l[0]);
    cv::Point2d c(size.width / 2.0, size.height / 2.0);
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
    if (!bound(base.x, dir.x, 0, size.width - 1) || !bound(base.y, dir.y, 0, size.height - 1)) return false;
    return std::isfinite(lo) && std::isfinite(hi) && hi > lo;
  }
  double search(const cv::Mat& img, const cv::Vec3d& line, bool right_camera, double s_lo, double s_hi,
                const std::vector<double>& tmpl, int w, double& score, cv::Point2d& base, cv::Point2d& dir) {
    double lo, hi;
    if (!clip(line, img.size(), base, dir, lo, hi)) return std::nan("");
    if (std::isfinite(s_lo)) lo = std::max(lo, s_lo);
    if (std::isfinite(s_hi)) hi = std::min(hi, s_hi);
    if (!(hi >= lo)) return std::nan("");
    const double diagonal = std::hypot(double(img.cols), double(img.rows));
    const int n = int(std::floor(std::min(hi - lo, diagonal + 1))) + 1;
    scores_.assign(size_t(n), -2.0);
    int best = -1;
    const int h = w / 2;
    const double count = double(w) * double(w);
    for (int k = 0; k < n; ++k) {
      cv::Point2d q = base + (lo + k) * dir;
      cv::Point2d qd = right_camera ? rig_.distort_right(q) : rig_.distort_left(q);
      if (qd.x - h < 0 || qd.y - h < 0 || qd.x + h >= img.cols - 1 || qd.y + h >= img.rows - 1) continue;
      const int x0 = int(std::floor(qd.x)) - h, y0 = int(std::floor(qd.y)) - h;
      const double fx = qd.x - std::floor(qd.x), fy = qd.y - std::floor(qd.y);
      const double w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
      double stc = 0, sc = 0, scc = 0;
      size_t i = 0;
      for (int j = 0; j < w; ++j) {
        const uchar* r0 = img.ptr<uchar>(y0 + j) + x0;
        const uchar* r1 = r0 + img.step[0];
        for (int u = 0; u < w; ++u, ++i) {
          const double c = w00 * r0[u] + w01 * r0[u + 1] + w10 * r1[u] + w11 * r1[u + 1];
          stc += tmpl[i] * c;
          sc += c;
          scc += c * c;
        }
      }
      const double var = scc - sc * sc / count;
      if (var < 1e-9) continue;
      const double s = stc / std::sqrt(var);
      scores_[size_t(k)] = s;
      if (best < 0 || s > scores_[size_t(best)]) best = k;
    }
    if (best < 0) return std::nan("");
    score = scores_[size_t(best)];
    double delta = 0;
    if (best > 0 && best + 1 < n && scores_[size_t(best - 1)] > -2 && scores_[size_t(best + 1)] > -2) {
      double a = scores_[size_t(best - 1)], b = scores_[size_t(best)], c = scores_[size_t(best + 1)];
      double den = a - 2 * b + c;
      if (den < 0) delta = std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
    }
    return lo + best + delta;
  }

  vision::StereoRig rig_;
  std::vector<double> tmpl_, back_, scores_;
};

}  // namespace mca::bench
