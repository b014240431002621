// The searches of StereoMatcher (stereo_matcher.h): NCC along an epipolar line with its
// sub-pixel peak, and the refinement of that peak off the line within the epipolar band.
#include <algorithm>
#include <cmath>

#include "vision/stereo_matcher.h"

namespace mca::vision {

double StereoMatcher::ncc(const cv::Mat& img, bool right_camera, cv::Point2d q, const std::vector<double>& tmpl,
                          int w) const {
  const int h = w / 2;
  const cv::Point2d qd = right_camera ? rig_.distort_right(q) : rig_.distort_left(q);
  if (!(qd.x - h >= 0 && qd.y - h >= 0 && qd.x + h < img.cols - 1 && qd.y + h < img.rows - 1)) return -2;
  // one pass: the template is zero-mean and unit-norm, so NCC = sum(t c) / sqrt(var(c) * n)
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
  const double var = scc - sc * sc / (double(w) * double(w));
  return var < 1e-9 ? -2 : stc / std::sqrt(var);
}

namespace {
// The vertex offset of the parabola through (-1, a), (0, b), (1, c), within half a step; 0
// when b is not a maximum of the three or a neighbour is missing (-2).
double vertex(double a, double b, double c) {
  if (a <= -2 || c <= -2) return 0;
  const double den = a - 2 * b + c;
  return den < 0 ? std::clamp(0.5 * (a - c) / den, -0.5, 0.5) : 0;
}
}  // namespace

StereoMatcher::Hit StereoMatcher::search(const cv::Mat& img, bool right_camera, cv::Point2d base, cv::Point2d dir,
                                         double lo, double hi, const std::vector<double>& tmpl, int w) {
  Hit hit;
  // the clipped line is at most the diagonal of the image's box long: never more samples
  const double diagonal = image_box(right_camera, img.size()).diagonal();
  const int n = int(std::floor(std::min(hi - lo, diagonal + 1))) + 1;
  scores_.assign(size_t(n), -2.0);  // within the capacity match_window reserved
  int best = -1;
  for (int k = 0; k < n; ++k) {
    const double s = ncc(img, right_camera, base + (lo + k) * dir, tmpl, w);
    scores_[size_t(k)] = s;
    if (s > -2 && (best < 0 || s > scores_[size_t(best)])) best = k;
  }
  if (best < 0) return hit;
  // the peak of the best: down both flanks while the score keeps falling, at least 1 px;
  // the runner-up is the best score outside it
  int a = best, b = best;
  while (a > 0 && scores_[size_t(a - 1)] > -2 && scores_[size_t(a - 1)] <= scores_[size_t(a)]) --a;
  while (b + 1 < n && scores_[size_t(b + 1)] > -2 && scores_[size_t(b + 1)] <= scores_[size_t(b)]) ++b;
  a = std::min(a, best - 1);
  b = std::max(b, best + 1);
  int runner = -1;
  for (int k = 0; k < n; ++k)
    if ((k < a || k > b) && scores_[size_t(k)] > hit.second) hit.second = scores_[size_t(k)], runner = k;
  if (runner > 0 && runner + 1 < n && scores_[size_t(runner - 1)] > -2 && scores_[size_t(runner + 1)] > -2) {
    hit.s_second = lo + runner + vertex(scores_[size_t(runner - 1)], hit.second, scores_[size_t(runner + 1)]);
    hit.second_inner = true;
  }
  hit.score = scores_[size_t(best)];
  hit.edge_lo = best == 0;
  hit.edge_hi = best + 1 == n;
  hit.edge = hit.edge_lo || hit.edge_hi || scores_[size_t(best - 1)] <= -2 || scores_[size_t(best + 1)] <= -2;
  // the parabola through the best and its neighbours: the sub-pixel peak
  const double delta = hit.edge ? 0 : vertex(scores_[size_t(best - 1)], hit.score, scores_[size_t(best + 1)]);
  hit.s0 = lo + best;
  hit.peak = hit.score;
  hit.s = std::clamp(lo + best + delta, lo, hi);
  hit.q = base + hit.s * dir;
  return hit;
}

namespace {
// The peak of the quadratic f = a + b x + c y + d x^2 + e x y + g y^2 fitted (least squares)
// to the 3 x 3 samples f3[j][i] at x = i - 1, y = j - 1: its offset (dx, dy) from the
// centre. Where the fit has no maximum within a step of the centre (a ridge or a saddle),
// the parabolas along x and y on their own; where a sample is missing (-2), no offset.
void peak2d(const double f3[3][3], double& dx, double& dy) {
  dx = dy = 0;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i)
      if (f3[j][i] <= -2) return;
  double gx = 0, gy = 0, hxx = 0, hyy = 0;
  for (int k = 0; k < 3; ++k) {
    gx += f3[k][2] - f3[k][0], gy += f3[2][k] - f3[0][k];
    hxx += f3[k][2] + f3[k][0] - 2 * f3[k][1], hyy += f3[2][k] + f3[0][k] - 2 * f3[1][k];
  }
  gx /= 6, gy /= 6, hxx /= 3, hyy /= 3;
  const double hxy = (f3[2][2] - f3[2][0] - f3[0][2] + f3[0][0]) / 4, det = hxx * hyy - hxy * hxy;
  if (hxx < 0 && det > 0) {
    dx = -(hyy * gx - hxy * gy) / det;
    dy = -(hxx * gy - hxy * gx) / det;
    if (std::abs(dx) <= 1 && std::abs(dy) <= 1) return;
  }
  dx = vertex(f3[1][0], f3[1][1], f3[1][2]);
  dy = vertex(f3[0][1], f3[1][1], f3[2][1]);
}
}  // namespace

void StereoMatcher::refine(const cv::Mat& img, bool right_camera, cv::Point2d base, cv::Point2d dir,
                           const std::vector<double>& tmpl, int w, double band, double margin, Hit& hit) {
  if (!(band > 0) || std::isnan(hit.s)) return;
  // the grid: steps of 1 px along the line (i) and across it (j) around the best sample of
  // the line, out to one step beyond the band, so that a peak inside it has neighbours
  const int J = std::min(int(std::ceil(band)), kMaxBandPx) + 1, n = 2 * J + 1;
  const cv::Point2d across(-dir.y, dir.x), c0 = base + hit.s0 * dir;
  auto at = [&](int i, int j) -> double& { return grid_[size_t((j + J) * n + i + J)]; };
  for (int j = -J; j <= J; ++j)
    for (int i = -J; i <= J; ++i) at(i, j) = ncc(img, right_camera, c0 + double(i) * dir + double(j) * across, tmpl, w);
  // up the peak of the line's best sample: to the best of the eight neighbours while that is
  // higher, so that another peak within the grid is never taken for this one
  int bi = 0, bj = 0;
  double best = at(0, 0);
  for (bool up = true; up && std::abs(bi) < J && std::abs(bj) < J;) {
    up = false;
    const int ci = bi, cj = bj;
    for (int j = cj - 1; j <= cj + 1; ++j)
      for (int i = ci - 1; i <= ci + 1; ++i)
        if (at(i, j) > best) best = at(i, j), bi = i, bj = j, up = true;
  }
  // leave the line only when the images say so: an off-line peak that beats the line's best
  // by no more than the margin of a significant NCC difference (the uniqueness margin) is
  // no evidence against the calibration, and along an edge across L_r every point of the
  // edge scores alike (then L_r decides)
  if (best - hit.score <= margin) return;
  hit.moved = true;
  hit.peak = best;
  if (std::abs(bi) == J || std::abs(bj) == J) {  // still rising at the grid's border: beyond the band
    hit.beyond = true;
    hit.off = double(bj);
    hit.q = c0 + double(bi) * dir + double(bj) * across;
    return;
  }
  double f3[3][3], dx, dy;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) f3[j][i] = at(bi + i - 1, bj + j - 1);
  peak2d(f3, dx, dy);
  hit.off = bj + dy;
  hit.q = c0 + (bi + dx) * dir + hit.off * across;
  hit.beyond = std::abs(hit.off) > band;
}


}  // namespace mca::vision
