#include "vision/features.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "vision/bilinear.h"

namespace mca::vision {

void ObjectFeatures::reserve(size_t contour_points, size_t vertices) {
  contour.reserve(contour_points);
  polygon.reserve(vertices);
  regions.reserve(vertices);
}

void ObjectFeatures::clear() {
  found = false;
  bbox = cv::Rect();
  area = 0;
  com = cv::Point2d();
  contour.clear();
  polygon.clear();
  regions.clear();
}

double polygon_area(const std::vector<cv::Point2d>& p) {
  double s = 0;
  for (size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) s += p[j].x * p[i].y - p[i].x * p[j].y;
  return 0.5 * s;
}

bool point_in_polygon(const std::vector<cv::Point2d>& p, cv::Point2d q) {
  bool in = false;
  for (size_t i = 0, j = p.size() - 1; i < p.size(); j = i++)
    if ((p[i].y > q.y) != (p[j].y > q.y) && q.x < (p[j].x - p[i].x) * (q.y - p[i].y) / (p[j].y - p[i].y) + p[i].x) in = !in;
  return in;
}

// Grasp regions from the polygon: one per edge of at least `min_len` pixels (eq. 1's glist).
static void make_regions(ObjectFeatures& f, double min_len) {
  f.regions.clear();
  const auto& P = f.polygon;
  const size_t n = P.size();
  const double s = polygon_area(P) > 0 ? 1.0 : -1.0;  // orientation of the vertex order
  for (size_t i = 0; i < n; ++i) {
    const cv::Point2d a = P[i], b = P[(i + 1) % n];
    cv::Point2d e = b - a;
    double len = std::hypot(e.x, e.y);
    if (len < min_len || len <= 0) continue;
    GraspRegion g;
    g.p0 = a;
    g.p1 = b;
    g.mid = 0.5 * (a + b);
    g.length = len;
    // for a positively oriented (shoelace > 0) vertex order, (e_y, -e_x) points outwards
    g.normal = s * cv::Point2d(e.y, -e.x) * (1.0 / len);
    g.phi = std::atan2(g.mid.y - f.com.y, g.mid.x - f.com.x);
    f.regions.push_back(g);
  }
}

ObjectFeatures features_from_polygon(const std::vector<cv::Point2d>& polygon, double min_region_px) {
  ObjectFeatures f;
  f.polygon = polygon;
  double a = 0, cx = 0, cy = 0;
  for (size_t k = 0, j = polygon.size() - 1; k < polygon.size(); j = k++) {
    double cr = polygon[j].x * polygon[k].y - polygon[k].x * polygon[j].y;
    a += cr;
    cx += (polygon[j].x + polygon[k].x) * cr;
    cy += (polygon[j].y + polygon[k].y) * cr;
  }
  f.area = std::abs(a / 2);
  f.com = cv::Point2d(cx / (3 * a), cy / (3 * a));
  double minx = 1e300, miny = 1e300, maxx = -1e300, maxy = -1e300;
  for (auto& p : polygon) {
    minx = std::min(minx, p.x), miny = std::min(miny, p.y), maxx = std::max(maxx, p.x), maxy = std::max(maxy, p.y);
  }
  f.bbox = cv::Rect(int(std::floor(minx)), int(std::floor(miny)), int(std::ceil(maxx - minx)), int(std::ceil(maxy - miny)));
  f.found = true;
  make_regions(f, min_region_px);
  return f;
}

int FeatureExtractor::otsu(const cv::Mat& g) {
  // four partial histograms: consecutive equal pixels do not wait on each other's counts
  int h4[4][256] = {{0}};
  for (int v = 0; v < g.rows; ++v) {
    const uchar* r = g.ptr<uchar>(v);
    int u = 0;
    for (; u + 4 <= g.cols; u += 4) {
      ++h4[0][r[u]];
      ++h4[1][r[u + 1]];
      ++h4[2][r[u + 2]];
      ++h4[3][r[u + 3]];
    }
    for (; u < g.cols; ++u) ++h4[0][r[u]];
  }
  int hist[256];
  for (int i = 0; i < 256; ++i) hist[i] = h4[0][i] + h4[1][i] + h4[2][i] + h4[3][i];
  double total = double(g.total()), sum = 0;
  for (int i = 0; i < 256; ++i) sum += i * double(hist[i]);
  double wb = 0, sb = 0, best = -1;
  int first = 128, last = 128;
  for (int t = 0; t < 256; ++t) {
    wb += hist[t];
    if (wb == 0) continue;
    double wf = total - wb;
    if (wf == 0) break;
    sb += t * double(hist[t]);
    double mb = sb / wb, mf = (sum - sb) / wf;
    double between = wb * wf * (mb - mf) * (mb - mf);
    if (between > best * (1 + 1e-12)) {
      best = between;
      first = last = t;
    } else if (between >= best * (1 - 1e-12)) {
      last = t;  // a plateau (empty bins between the modes): take its middle
    }
  }
  return (first + last) / 2;
}

// Douglas-Peucker on a closed chain: indices of the kept points, in order.
void FeatureExtractor::simplify(const std::vector<cv::Point>& c, double eps, std::vector<int>& keep) {
  const int n = int(c.size());
  keep.clear();
  marks_.assign(size_t(n), 0);
  // split the closed chain at the point farthest from point 0
  int far = 0;
  double best = -1;
  for (int i = 0; i < n; ++i) {
    double d = double(c[i].x - c[0].x) * (c[i].x - c[0].x) + double(c[i].y - c[0].y) * (c[i].y - c[0].y);
    if (d > best) best = d, far = i;
  }
  marks_[0] = marks_[size_t(far)] = 1;
  dp_stack_.clear();
  dp_stack_.push_back(0), dp_stack_.push_back(far);
  dp_stack_.push_back(far), dp_stack_.push_back(n);  // n stands for index 0 again
  while (!dp_stack_.empty()) {
    int b = dp_stack_.back();
    dp_stack_.pop_back();
    int a = dp_stack_.back();
    dp_stack_.pop_back();
    const cv::Point pa = c[size_t(a)], pb = c[size_t(b % n)];
    double dx = pb.x - pa.x, dy = pb.y - pa.y, len = std::hypot(dx, dy);
    int idx = -1;
    double dmax = 0;
    for (int i = a + 1; i < b; ++i) {
      double d = len > 0 ? std::abs(dy * (c[size_t(i)].x - pa.x) - dx * (c[size_t(i)].y - pa.y)) / len
                         : std::hypot(c[size_t(i)].x - pa.x, c[size_t(i)].y - pa.y);
      if (d > dmax) dmax = d, idx = i;
    }
    if (idx >= 0 && dmax > eps) {
      marks_[size_t(idx)] = 1;
      dp_stack_.push_back(a), dp_stack_.push_back(idx);
      dp_stack_.push_back(idx), dp_stack_.push_back(b);
    }
  }
  for (int i = 0; i < n; ++i)
    if (marks_[size_t(i)]) keep.push_back(i);
}

namespace {

// Pixel count, coordinate sums and bounding box of one 4-connected component.
struct Component {
  double area = 0, sx = 0, sy = 0;
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

// Flood fill (4-connected) from `seed` over the pixels of img equal to it, setting them to
// `set_to`; `stack` has room for every pixel of img.
void flood(cv::Mat& img, int seed, uchar set_to, int* stack, Component& c) {
  const int W = img.cols, H = img.rows;
  size_t top = 0;
  stack[top++] = seed;
  uchar* d = img.data;
  const uchar want = d[seed];
  d[seed] = set_to;
  c.area = c.sx = c.sy = 0;
  c.x0 = c.x1 = seed % W, c.y0 = c.y1 = seed / W;
  while (top) {
    const int i = stack[--top];
    const int x = i % W, y = i / W;
    c.area += 1, c.sx += x, c.sy += y;
    if (x < c.x0) c.x0 = x;
    if (x > c.x1) c.x1 = x;
    if (y < c.y0) c.y0 = y;
    if (y > c.y1) c.y1 = y;
    if (x + 1 < W && d[i + 1] == want) d[i + 1] = set_to, stack[top++] = i + 1;
    if (x > 0 && d[i - 1] == want) d[i - 1] = set_to, stack[top++] = i - 1;
    if (y + 1 < H && d[i + W] == want) d[i + W] = set_to, stack[top++] = i + W;
    if (y > 0 && d[i - W] == want) d[i - W] = set_to, stack[top++] = i - W;
  }
}

// Where the grey level along the outward normal `nrm` through q crosses half-way between
// the inside and outside levels: a profile from 3 px inside to 3 px outside in 0.25 px steps
// (bilinear). False when the profile leaves the image or shows no clear edge.
bool edge_crossing(const cv::Mat& gray, cv::Point2d q, cv::Point2d nrm, bool dark_object, cv::Point2d& crossing) {
  const int W = gray.cols, H = gray.rows;
  double prof[25];
  for (int o = 0; o < 25; ++o) {
    cv::Point2d r = q + (-3.0 + 0.25 * o) * nrm;
    if (r.x < 0 || r.y < 0 || r.x >= W - 1 || r.y >= H - 1) return false;
    prof[o] = bilinear(gray, r.x, r.y);
  }
  const double mid_level = 0.5 * (0.5 * (prof[0] + prof[1]) + 0.5 * (prof[23] + prof[24]));
  const double sign = dark_object ? -1.0 : 1.0;
  if (sign * (prof[0] - prof[24]) < 8) return false;  // no clear edge here
  for (int o = 1; o < 25; ++o) {
    double g0 = sign * (prof[o - 1] - mid_level), g1 = sign * (prof[o] - mid_level);
    if (g0 > 0 && g1 <= 0) {
      double f = g0 / (g0 - g1);
      crossing = q + (-3.0 + 0.25 * (o - 1 + f)) * nrm;
      return true;
    }
  }
  return false;
}

// The line (a, b, c: a u + b v + c = 0) of the polygon edge from `a` to `b`, fitted to the
// grey-level crossings at samples along the edge, away from the corners (total least
// squares); the edge itself when fewer than two crossings are found. `s` is the
// orientation of the vertex order (polygon_area's sign).
cv::Vec3d fit_edge_line(const cv::Mat& gray, cv::Point2d a, cv::Point2d b, double s, bool dark_object) {
  cv::Point2d e = b - a;
  double len = std::hypot(e.x, e.y);
  cv::Point2d t = e * (1.0 / len), nrm = s * cv::Point2d(t.y, -t.x);  // outward
  double sw = 0, su = 0, sv = 0, suu = 0, svv = 0, suv = 0;
  int samples = std::max(2, int(len / 2));
  for (int k = 0; k < samples; ++k) {
    double tt = 0.2 + 0.6 * (k + 0.5) / samples;
    cv::Point2d c;
    if (!edge_crossing(gray, a + tt * e, nrm, dark_object, c)) continue;
    sw += 1, su += c.x, sv += c.y, suu += c.x * c.x, svv += c.y * c.y, suv += c.x * c.y;
  }
  if (sw >= 2) {
    // total least squares line through the crossings
    double mu = su / sw, mv = sv / sw;
    double cuu = suu / sw - mu * mu, cvv = svv / sw - mv * mv, cuv = suv / sw - mu * mv;
    double ang = 0.5 * std::atan2(2 * cuv, cuu - cvv);  // direction of the line
    cv::Point2d dir(std::cos(ang), std::sin(ang));
    if (dir.dot(t) < 0) dir = -dir;
    cv::Point2d nn(-dir.y, dir.x);
    return cv::Vec3d(nn.x, nn.y, -(nn.x * mu + nn.y * mv));
  }
  cv::Point2d nn(-t.y, t.x);
  return cv::Vec3d(nn.x, nn.y, -(nn.x * a.x + nn.y * a.y));
}

}  // namespace

bool FeatureExtractor::extract(const cv::Mat& gray, const FeatureParams& p, ObjectFeatures& out) {
  CV_Assert(gray.type() == CV_8UC1);
  out.clear();
  const int thr = p.grey_threshold > 0 ? p.grey_threshold : otsu(gray);
  out.threshold = thr;
  if (!segment(gray, thr, p, out)) return false;            // 1. threshold, connected components
  if (!trace_boundary(out)) return false;                    // 2. Moore boundary tracing
  if (!make_polygon(p.epsilon_px, out)) return false;        // 3. Douglas-Peucker polygon
  if (p.refine) refine_edges(gray, p.dark_object, out);      // 4. sub-pixel edges
  make_regions(out, p.min_region_px);
  out.found = true;
  return true;
}

// 1. threshold and connected components (4-connected); keep the largest. The flood fill
//    clears the pixels it visits in binary_, so no label image is needed; the winner is
//    flooded once more into mask_, where the object is 2. Fills area, bbox and com; false
//    when there is no object of at least min_area_px.
bool FeatureExtractor::segment(const cv::Mat& gray, int thr, const FeatureParams& p, ObjectFeatures& out) {
  const int W = gray.cols, H = gray.rows;
  const int type = p.dark_object ? cv::THRESH_BINARY_INV : cv::THRESH_BINARY;
  cv::threshold(gray, binary_, thr, 1, type);
  stack_.resize(size_t(W) * size_t(H));
  double best_score = 0;
  int best_seed = -1;
  CV_Assert(binary_.isContinuous());
  Component c;
  for (int v = 0; v < H; ++v) {
    const uchar* row = binary_.ptr<uchar>(v);
    for (int u = 0; u < W; ++u) {
      // skip background eight pixels at a time
      uint64_t word;
      while (u + 8 <= W && (std::memcpy(&word, row + u, 8), word == 0)) u += 8;
      if (u >= W) break;
      if (!row[u]) continue;
      const int seed = v * W + u;
      flood(binary_, seed, 0, stack_.data(), c);
      // objects touching the image border are clipped: prefer those that do not
      bool border = c.x0 == 0 || c.y0 == 0 || c.x1 == W - 1 || c.y1 == H - 1;
      double score = border ? c.area * 1e-3 : c.area;
      if (score > best_score) best_score = score, best_seed = seed;
    }
  }
  if (best_seed < 0) return false;
  cv::threshold(gray, mask_, thr, 1, type);
  flood(mask_, best_seed, 2, stack_.data(), c);  // the object is 2 in mask_
  if (c.area < p.min_area_px) return false;
  out.area = c.area;
  out.bbox = cv::Rect(c.x0, c.y0, c.x1 - c.x0 + 1, c.y1 - c.y0 + 1);
  out.com = cv::Point2d(c.sx / c.area, c.sy / c.area);
  return true;
}

// 2. Moore boundary tracing of the object in mask_ from the top-left pixel of the component,
//    into out.contour; false when the contour has fewer than 3 pixels.
bool FeatureExtractor::trace_boundary(ObjectFeatures& out) {
  const int W = mask_.cols, H = mask_.rows;
  const int bx0 = out.bbox.x, bx1 = out.bbox.x + out.bbox.width - 1, by0 = out.bbox.y;
  auto is_obj = [&](int x, int y) { return x >= 0 && y >= 0 && x < W && y < H && mask_.data[y * W + x] == 2; };
  int sx = -1, sy = by0;
  for (int x = bx0; x <= bx1; ++x)
    if (is_obj(x, by0)) {
      sx = x;
      break;
    }
  // 8 directions clockwise on screen starting east: E, SE, S, SW, W, NW, N, NE. Moore
  // tracing keeps the background on the left (clockwise on screen); after a step in
  // direction d the search starts next to the back-tracked neighbour, at d + 5. It stops
  // when the start pixel is about to be left the same way as the first time (Jacob's rule).
  static const int dx[8] = {1, 1, 0, -1, -1, -1, 0, 1}, dy[8] = {0, 1, 1, 1, 0, -1, -1, -1};
  int cx = sx, cy = sy, dir = 0;
  int first_x = -1, first_y = -1;
  const size_t limit = size_t(W) * size_t(H);
  out.contour.emplace_back(cx, cy);
  for (;;) {
    int k = 0, d = 0;
    for (; k < 8; ++k) {
      d = (dir + 5 + k) % 8;
      if (is_obj(cx + dx[d], cy + dy[d])) break;
    }
    if (k == 8) break;  // a single pixel
    int nx = cx + dx[d], ny = cy + dy[d];
    if (first_x < 0) {
      first_x = nx, first_y = ny;
    } else if (cx == sx && cy == sy && nx == first_x && ny == first_y) {
      out.contour.pop_back();  // the start pixel is already the first entry
      break;
    }
    cx = nx, cy = ny, dir = d;
    out.contour.emplace_back(cx, cy);
    if (out.contour.size() > limit) break;
  }
  return out.contour.size() >= 3;
}

// 3. polygon: Douglas-Peucker on the traced chain, into out.polygon; false when it has
//    fewer than 3 vertices. Its buffers are sized for the longest contour seen so far, with
//    room to spare, so that noise-driven length changes do not reallocate every other frame.
bool FeatureExtractor::make_polygon(double epsilon_px, ObjectFeatures& out) {
  const size_t room = std::max<size_t>(out.contour.capacity(), 2 * out.contour.size());
  if (marks_.capacity() < room) {
    marks_.reserve(room);
    keep_.reserve(room);
    dp_stack_.reserve(2 * room);
    lines_.reserve(room);  // refine_edges: one line per vertex, and a polygon has at most `room`
  }
  simplify(out.contour, epsilon_px, keep_);
  for (int i : keep_) out.polygon.emplace_back(out.contour[size_t(i)].x, out.contour[size_t(i)].y);
  return out.polygon.size() >= 3;
}

// 4. sub-pixel edges: fit each edge to where the grey level crosses the threshold, then
//    intersect neighbouring edge lines for the vertices
void FeatureExtractor::refine_edges(const cv::Mat& gray, bool dark_object, ObjectFeatures& out) {
  const size_t n = out.polygon.size();
  lines_.resize(n);
  const double s = polygon_area(out.polygon) > 0 ? 1.0 : -1.0;
  for (size_t i = 0; i < n; ++i) lines_[i] = fit_edge_line(gray, out.polygon[i], out.polygon[(i + 1) % n], s, dark_object);
  for (size_t i = 0; i < n; ++i) {
    const cv::Vec3d &l0 = lines_[(i + n - 1) % n], &l1 = lines_[i];
    cv::Vec3d x = l0.cross(l1);
    cv::Point2d old = out.polygon[i];
    if (std::abs(x[2]) > 1e-9) {
      cv::Point2d v(x[0] / x[2], x[1] / x[2]);
      if (std::hypot(v.x - old.x, v.y - old.y) < 3.0) out.polygon[i] = v;  // nearly parallel edges: keep
    }
  }
}

}  // namespace mca::vision
