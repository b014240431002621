#include "vision/affine_refiner.h"

#include <array>
#include <cmath>

#include "vision/bilinear.h"

namespace mca::vision {

namespace {

constexpr int kParams = 6;  // the warp's step: d11 d12 d21 d22 (of I + D), tx ty
constexpr int kIterations = 20;
constexpr double kStepPx = 0.01;  // converged: the last step moved the centre less than this

bool inside(const cv::Mat& img, double x, double y) { return x >= 1 && y >= 1 && x < img.cols - 2 && y < img.rows - 2; }

// Solves the symmetric system h x = g in place by Gaussian elimination with partial
// pivoting; false when it is singular.
bool solve(std::array<double, kParams * kParams>& h, std::array<double, kParams>& g) {
  for (int c = 0; c < kParams; ++c) {
    int piv = c;
    for (int r = c + 1; r < kParams; ++r)
      if (std::abs(h[size_t(r * kParams + c)]) > std::abs(h[size_t(piv * kParams + c)])) piv = r;
    if (!(std::abs(h[size_t(piv * kParams + c)]) > 1e-12)) return false;
    if (piv != c) {
      for (int k = 0; k < kParams; ++k) std::swap(h[size_t(c * kParams + k)], h[size_t(piv * kParams + k)]);
      std::swap(g[size_t(c)], g[size_t(piv)]);
    }
    for (int r = c + 1; r < kParams; ++r) {
      const double f = h[size_t(r * kParams + c)] / h[size_t(c * kParams + c)];
      for (int k = c; k < kParams; ++k) h[size_t(r * kParams + k)] -= f * h[size_t(c * kParams + k)];
      g[size_t(r)] -= f * g[size_t(c)];
    }
  }
  for (int r = kParams - 1; r >= 0; --r) {
    double s = g[size_t(r)];
    for (int k = r + 1; k < kParams; ++k) s -= h[size_t(r * kParams + k)] * g[size_t(k)];
    g[size_t(r)] = s / h[size_t(r * kParams + r)];
  }
  return true;
}

// Zero-mean NCC of two equally long windows (-2 when either is flat).
double zncc(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= double(a.size()), mb /= double(b.size());
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double x = a[i] - ma, y = b[i] - mb;
    sab += x * y, saa += x * x, sbb += y * y;
  }
  return saa > 1e-9 && sbb > 1e-9 ? sab / std::sqrt(saa * sbb) : -2;
}

// The window of `img` around p (the template) and its gradient by central differences; false
// when it does not fit.
bool sample_template(const cv::Mat& img, cv::Point2d p, int h, std::vector<double>& t, std::vector<double>& gx,
                     std::vector<double>& gy) {
  t.clear(), gx.clear(), gy.clear();
  for (int j = -h; j <= h; ++j)
    for (int i = -h; i <= h; ++i) {
      const double x = p.x + i, y = p.y + j;
      if (!inside(img, x - 0.5, y - 0.5) || !inside(img, x + 0.5, y + 0.5)) return false;
      t.push_back(bilinear(img, x, y));
      gx.push_back(bilinear(img, x + 0.5, y) - bilinear(img, x - 0.5, y));
      gy.push_back(bilinear(img, x, y + 0.5) - bilinear(img, x, y - 0.5));
    }
  return true;
}

using Normal = std::array<double, kParams * kParams>;

// The normal matrix of the steepest descent images sd = (gx i, gx j, gy i, gy j, gx, gy).
Normal normal_matrix(const std::vector<double>& gx, const std::vector<double>& gy, int h) {
  Normal H{};
  size_t k = 0;
  for (int j = -h; j <= h; ++j)
    for (int i = -h; i <= h; ++i, ++k) {
      const std::array<double, kParams> sd{gx[k] * i, gx[k] * j, gy[k] * i, gy[k] * j, gx[k], gy[k]};
      for (int a = 0; a < kParams; ++a)
        for (int b = a; b < kParams; ++b) H[size_t(a * kParams + b)] += sd[size_t(a)] * sd[size_t(b)];
    }
  for (int a = 0; a < kParams; ++a)
    for (int b = 0; b < a; ++b) H[size_t(a * kParams + b)] = H[size_t(b * kParams + a)];
  return H;
}

}  // namespace

bool AffineRefiner::refine(const cv::Mat& left, cv::Point2d lp, const cv::Mat& right, cv::Point2d& rp, int n, double max_shift,
                           double& ncc) {
  // Inverse compositional (Baker and Matthews): the template's gradients, its steepest
  // descent images and their normal matrix are computed once; each iteration samples the
  // right image once per pixel under the current warp W(x) = rp + t + A x, fits the gain and
  // bias that map it onto the template (least squares), and composes W with the inverse of
  // the step that aligns the template with it.
  ncc = -2;
  const int h = n / 2;
  const size_t count = size_t(n) * size_t(n);
  if (tmpl_.capacity() < count) reserve(n);
  if (!sample_template(left, lp, h, tmpl_, gx_, gy_)) return false;
  const Normal H0 = normal_matrix(gx_, gy_, h);
  double a11 = 1, a12 = 0, a21 = 0, a22 = 1, tx = 0, ty = 0;
  auto sample = [&] {
    warped_.clear();
    for (int j = -h; j <= h; ++j)
      for (int i = -h; i <= h; ++i) {
        const double x = rp.x + tx + a11 * i + a12 * j, y = rp.y + ty + a21 * i + a22 * j;
        if (!inside(right, x, y)) return false;
        warped_.push_back(bilinear(right, x, y));
      }
    return true;
  };
  if (!sample()) return false;
  const double before = ncc = zncc(tmpl_, warped_);
  double mt = 0;
  for (double v : tmpl_) mt += v;
  mt /= double(count);
  bool converged = false;
  for (int it = 0; it < kIterations && !converged; ++it) {
    if (it > 0 && !sample()) return false;
    // gain and bias: warped -> template, least squares
    double mw = 0, sww = 0, swt = 0;
    for (size_t k = 0; k < count; ++k) mw += warped_[k];
    mw /= double(count);
    for (size_t k = 0; k < count; ++k) {
      const double dw = warped_[k] - mw;
      sww += dw * dw, swt += dw * (tmpl_[k] - mt);
    }
    if (!(sww > 1e-9)) return false;
    const double gain = swt / sww;
    std::array<double, kParams> g{};
    size_t k = 0;
    for (int j = -h; j <= h; ++j)
      for (int i = -h; i <= h; ++i, ++k) {
        const double e = mt + gain * (warped_[k] - mw) - tmpl_[k];
        const double ex = gx_[k] * e, ey = gy_[k] * e;
        g[0] += ex * i, g[1] += ex * j, g[2] += ey * i, g[3] += ey * j, g[4] += ex, g[5] += ey;
      }
    Normal H = H0;
    if (!solve(H, g)) return false;
    // W <- W o (x -> (I + dD) x + dt)^-1: A <- A M^-1, t <- t - A M^-1 dt
    const double m11 = 1 + g[0], m12 = g[1], m21 = g[2], m22 = 1 + g[3], det_m = m11 * m22 - m12 * m21;
    if (!(std::abs(det_m) > 1e-6)) return false;
    const double i11 = m22 / det_m, i12 = -m12 / det_m, i21 = -m21 / det_m, i22 = m11 / det_m;
    const double b11 = a11 * i11 + a12 * i21, b12 = a11 * i12 + a12 * i22, b21 = a21 * i11 + a22 * i21, b22 = a21 * i12 + a22 * i22;
    tx -= b11 * g[4] + b12 * g[5], ty -= b21 * g[4] + b22 * g[5];
    a11 = b11, a12 = b12, a21 = b21, a22 = b22;
    if (!(std::hypot(tx, ty) <= max_shift)) return false;
    const double det = a11 * a22 - a12 * a21;
    if (!(det > 0.25 && det < 4) || std::abs(a11 - 1) > 1 || std::abs(a22 - 1) > 1 || std::abs(a12) > 1 || std::abs(a21) > 1) return false;
    converged = std::hypot(g[4], g[5]) < kStepPx && std::abs(g[0]) + std::abs(g[1]) + std::abs(g[2]) + std::abs(g[3]) < kStepPx / 10;
  }
  if (!converged || !sample()) return false;
  const double after = zncc(tmpl_, warped_);
  if (!(after >= before)) return false;
  rp = cv::Point2d(rp.x + tx, rp.y + ty);
  ncc = after;
  return true;
}

}  // namespace mca::vision
