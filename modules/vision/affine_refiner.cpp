#include "vision/affine_refiner.h"

#include <array>
#include <cmath>

namespace mca::vision {

namespace {

constexpr int kParams = 8;  // d11 d12 d21 d22 tx ty (the warp), a b (gain, bias)
constexpr int kIterations = 30;

bool inside(const cv::Mat& img, double x, double y) { return x >= 1 && y >= 1 && x < img.cols - 2 && y < img.rows - 2; }

double at(const cv::Mat& img, double x, double y) {
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  const uchar* r0 = img.ptr<uchar>(y0);
  const uchar* r1 = img.ptr<uchar>(y0 + 1);
  return (r0[x0] * (1 - fx) + r0[x0 + 1] * fx) * (1 - fy) + (r1[x0] * (1 - fx) + r1[x0 + 1] * fx) * fy;
}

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

}  // namespace

bool AffineRefiner::refine(const cv::Mat& left, cv::Point2d lp, const cv::Mat& right, cv::Point2d& rp, int n, double max_shift,
                           double& ncc) {
  ncc = -2;
  const int h = n / 2;
  const size_t count = size_t(n) * size_t(n);
  if (tmpl_.capacity() < count) tmpl_.reserve(count), warped_.reserve(count);
  tmpl_.clear();
  for (int j = -h; j <= h; ++j)
    for (int i = -h; i <= h; ++i) {
      if (!inside(left, lp.x + i, lp.y + j)) return false;
      tmpl_.push_back(at(left, lp.x + i, lp.y + j));
    }
  // p: d11 d12 d21 d22 tx ty a b
  std::array<double, kParams> p{0, 0, 0, 0, 0, 0, 1, 0};
  auto sample = [&](const std::array<double, kParams>& q) {
    warped_.clear();
    for (int j = -h; j <= h; ++j)
      for (int i = -h; i <= h; ++i) {
        const double x = rp.x + q[4] + (1 + q[0]) * i + q[1] * j, y = rp.y + q[5] + q[2] * i + (1 + q[3]) * j;
        if (!inside(right, x - 0.5, y - 0.5) || !inside(right, x + 0.5, y + 0.5)) return false;
        warped_.push_back(at(right, x, y));
      }
    return true;
  };
  if (!sample(p)) return false;
  const double before = ncc = zncc(tmpl_, warped_);
  {  // the gain and bias that match the windows' means and spreads
    double mt = 0, mw = 0, st = 0, sw = 0;
    for (size_t k = 0; k < count; ++k) mt += tmpl_[k], mw += warped_[k];
    mt /= double(count), mw /= double(count);
    for (size_t k = 0; k < count; ++k) st += (tmpl_[k] - mt) * (tmpl_[k] - mt), sw += (warped_[k] - mw) * (warped_[k] - mw);
    if (!(sw > 1e-9) || !(st > 1e-9)) return false;
    p[6] = std::sqrt(st / sw), p[7] = mt - p[6] * mw;
  }
  bool converged = false;
  for (int it = 0; it < kIterations && !converged; ++it) {
    std::array<double, kParams * kParams> H{};
    std::array<double, kParams> g{};
    size_t k = 0;
    for (int j = -h; j <= h; ++j)
      for (int i = -h; i <= h; ++i, ++k) {
        const double x = rp.x + p[4] + (1 + p[0]) * i + p[1] * j, y = rp.y + p[5] + p[2] * i + (1 + p[3]) * j;
        if (!inside(right, x - 0.5, y - 0.5) || !inside(right, x + 0.5, y + 0.5)) return false;
        const double v = at(right, x, y);
        const double gx = p[6] * (at(right, x + 0.5, y) - at(right, x - 0.5, y));
        const double gy = p[6] * (at(right, x, y + 0.5) - at(right, x, y - 0.5));
        const std::array<double, kParams> J{gx * i, gx * j, gy * i, gy * j, gx, gy, v, 1.0};
        const double e = tmpl_[k] - (p[6] * v + p[7]);
        for (int a = 0; a < kParams; ++a) {
          g[size_t(a)] += J[size_t(a)] * e;
          for (int b = a; b < kParams; ++b) H[size_t(a * kParams + b)] += J[size_t(a)] * J[size_t(b)];
        }
      }
    for (int a = 0; a < kParams; ++a)
      for (int b = 0; b < a; ++b) H[size_t(a * kParams + b)] = H[size_t(b * kParams + a)];
    if (!solve(H, g)) return false;
    for (int a = 0; a < kParams; ++a) p[size_t(a)] += g[size_t(a)];
    if (!(std::hypot(p[4], p[5]) <= max_shift)) return false;
    const double det = (1 + p[0]) * (1 + p[3]) - p[1] * p[2];
    if (!(det > 0.25 && det < 4) || std::abs(p[0]) > 1 || std::abs(p[3]) > 1 || std::abs(p[1]) > 1 || std::abs(p[2]) > 1) return false;
    converged = std::hypot(g[4], g[5]) < 1e-3 && std::abs(g[0]) + std::abs(g[1]) + std::abs(g[2]) + std::abs(g[3]) < 1e-4;
  }
  if (!converged || !sample(p)) return false;
  const double after = zncc(tmpl_, warped_);
  if (!(after >= before)) return false;
  rp = cv::Point2d(rp.x + p[4], rp.y + p[5]);
  ncc = after;
  return true;
}

}  // namespace mca::vision
