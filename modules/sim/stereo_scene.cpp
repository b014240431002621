#include "sim/stereo_scene.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <thread>

#include "mca/thread.h"

namespace mca::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Smooth value noise in [-1, 1]: hashed lattice values, bilinear with a smoothstep.
double lattice(int x, int y) {
  uint32_t h = uint32_t(x) * 374761393u + uint32_t(y) * 668265263u;
  h = (h ^ (h >> 13)) * 1274126177u;
  return double(h ^ (h >> 16)) / 4294967295.0 * 2.0 - 1.0;
}
double value_noise(double x, double y) {
  int xi = int(std::floor(x)), yi = int(std::floor(y));
  double fx = x - xi, fy = y - yi;
  fx = fx * fx * (3 - 2 * fx);
  fy = fy * fy * (3 - 2 * fy);
  double a = lattice(xi, yi), b = lattice(xi + 1, yi), c = lattice(xi, yi + 1), d = lattice(xi + 1, yi + 1);
  return (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
}
double texture(double x, double y, double amp) {
  if (amp <= 0) return 1.0;
  // two octaves, features of about 8 mm and 3 mm
  double n = 0.65 * value_noise(x * 125.0, y * 125.0) + 0.35 * value_noise(x * 330.0 + 17.0, y * 330.0 - 5.0);
  return 1.0 + amp * n;
}

bool inside(const std::vector<cv::Point2d>& poly, double x, double y) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const cv::Point2d &a = poly[i], &b = poly[j];
    if ((a.y > y) != (b.y > y) && x < (b.x - a.x) * (y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

double signed_area(const std::vector<cv::Point2d>& p) {
  double s = 0;
  for (size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) s += p[j].x * p[i].y - p[i].x * p[j].y;
  return 0.5 * s;
}

}  // namespace

StereoScene::StereoScene(SceneSpec spec) : spec_(std::move(spec)) {
  const HeadSpec& h = spec_.head;
  if (Status size = SceneSpec::check_size(h.size, spec_.supersampling); !size) throw std::invalid_argument(size.message());
  const double f = h.focal_mm * 1e-3 / (h.pixel_um * 1e-6);
  const cv::Point2d c((h.size.width - 1) / 2.0, (h.size.height - 1) / 2.0);
  if (spec_.use_rig) {
    rig_ = spec_.rig;
    rig_.derive();
    if (rig_.image_size.width > 0 && rig_.image_size != h.size)
      throw std::invalid_argument("the calibration's image size differs from the scene head's");
    rig_.image_size = h.size;
  } else {
    rig_ = vision::StereoRig::from_head(h.size, f, c, h.baseline_m, -h.vergence_deg * kPi / 180.0, h.distortion);
  }
  // Left camera: looks at the table origin from distance D at the elevation angle.
  const double el = h.elevation_deg * kPi / 180.0, D = h.distance_m;
  cv::Vec3d C(0, -D * std::cos(el), D * std::sin(el));
  cv::Vec3d zc(0, std::cos(el), -std::sin(el)), xc(1, 0, 0);
  cv::Vec3d yc = zc.cross(xc);
  R_wl_ = cv::Matx33d(xc[0], xc[1], xc[2], yc[0], yc[1], yc[2], zc[0], zc[1], zc[2]);
  t_wl_ = -(R_wl_ * C);
  for (auto& o : spec_.objects)
    if (signed_area(o.polygon) < 0) std::reverse(o.polygon.begin(), o.polygon.end());  // counter-clockwise
  spec_.light = cv::normalize(spec_.light);
  prepare();
  render(0);
  render(1);
  if (spec_.blur_px > 0)  // defocus: a Gaussian point spread of blur_px (sigma)
    for (cv::Mat& c : clean_) cv::GaussianBlur(c, c, cv::Size(), spec_.blur_px, spec_.blur_px, cv::BORDER_REPLICATE);
  std::mt19937 rng(12345);
  std::normal_distribution<float> n(0.f, 1.f);
  noise_.resize(1 << 16);
  for (auto& v : noise_) v = n(rng);
}

double StereoScene::shade(const cv::Vec3d& o, const cv::Vec3d& d) const {
  double best_t = std::numeric_limits<double>::infinity();
  double value = 0;
  if (d[2] < 0) {  // the table
    best_t = -o[2] / d[2];
    cv::Vec3d p = o + best_t * d;
    double lambert = spec_.ambient + (1 - spec_.ambient) * std::max(0.0, spec_.light[2]);
    value = spec_.table_albedo * lambert * texture(p[0], p[1], spec_.table_texture);
    if (spec_.table_stripes > 0) value *= 1.0 + spec_.table_stripes * std::sin(2 * kPi * p[0] / spec_.stripe_period_m);
  }
  for (size_t oi = 0; oi < spec_.objects.size(); ++oi) {
    const SceneObject& ob = spec_.objects[oi];
    const Prepared& pr = prepared_[oi];
    const double cs = pr.cs, sn = pr.sn;
    auto to_obj = [&](const cv::Vec3d& p) { double x = p[0] - ob.x, y = p[1] - ob.y; return cv::Point2d(cs * x + sn * y, -sn * x + cs * y); };
    // top face
    if (std::abs(d[2]) > 1e-12) {
      double t = (ob.height - o[2]) / d[2];
      if (t > 0 && t < best_t) {
        cv::Vec3d p = o + t * d;
        cv::Point2d q = to_obj(p);
        if (inside(ob.polygon, q.x, q.y)) {
          best_t = t;
          double lambert = spec_.ambient + (1 - spec_.ambient) * std::max(0.0, spec_.light[2]);
          value = ob.albedo * lambert * texture(q.x + 3.1, q.y - 1.7, ob.texture);
        }
      }
    }
    // side faces: vertical quads over each outline edge
    for (const Face& f : pr.faces) {
      const cv::Vec3d& A = f.a;
      const cv::Vec3d& e = f.e;
      const cv::Vec3d& n = f.n;
      const double len = f.len;
      double denom = n.dot(d);
      if (denom >= 0) continue;  // back face
      double t = n.dot(A - o) / denom;
      if (!(t > 0 && t < best_t)) continue;
      cv::Vec3d p = o + t * d;
      double s = (p - A).dot(e) / (len * len);
      if (s < 0 || s > 1 || p[2] < 0 || p[2] > ob.height) continue;
      best_t = t;
      double lambert = spec_.ambient + (1 - spec_.ambient) * std::max(0.0, n.dot(spec_.light));
      value = ob.albedo * lambert;
    }
  }
  return value;
}

void StereoScene::prepare() {
  prepared_.clear();
  for (const SceneObject& ob : spec_.objects) {
    Prepared pr;
    pr.cs = std::cos(ob.yaw);
    pr.sn = std::sin(ob.yaw);
    const double cs = pr.cs, sn = pr.sn;
    const auto& P = ob.polygon;
    for (size_t i = 0; i < P.size(); ++i) {
      const cv::Point2d a = P[i], b = P[(i + 1) % P.size()];
      // edge in table coordinates
      cv::Vec3d A(ob.x + cs * a.x - sn * a.y, ob.y + sn * a.x + cs * a.y, 0);
      cv::Vec3d B(ob.x + cs * b.x - sn * b.y, ob.y + sn * b.x + cs * b.y, 0);
      cv::Vec3d e = B - A;
      cv::Vec3d n(e[1], -e[0], 0);  // outward for a counter-clockwise outline
      double len = cv::norm(e);
      if (len <= 0) continue;
      n /= len;
      pr.faces.push_back(Face{A, e, n, len});
    }
    prepared_.push_back(std::move(pr));
  }
}

void StereoScene::render(int cam) {
  const int H = spec_.head.size.height;
  cv::Mat img(H, spec_.head.size.width, CV_8UC1);
  const int threads = int(std::clamp(std::thread::hardware_concurrency(), 1u, 8u));
  const int block = (H + threads - 1) / threads;
  std::vector<std::thread> workers;
  for (int v0 = block; v0 < H; v0 += block) {  // the first block on this thread
    const int v1 = std::min(H, v0 + block);
    try {
      workers.push_back(start_named_thread("mca:render", [this, cam, v0, v1, &img] { render_rows(cam, v0, v1, img); }));
    } catch (const std::exception&) {  // no thread to be had: this one renders the block
      render_rows(cam, v0, v1, img);
    }
  }
  render_rows(cam, 0, std::min(H, block), img);
  for (auto& w : workers) w.join();
  clean_[cam] = img;
}

void StereoScene::render_rows(int cam, int v0, int v1, cv::Mat& img) const {
  const HeadSpec& h = spec_.head;
  const int W = h.size.width, s = std::max(1, spec_.supersampling);
  const cv::Matx33d& K = cam == 0 ? rig_.M1 : rig_.M2;
  const cv::Mat& D = cam == 0 ? rig_.D1 : rig_.D2;
  // camera -> table rotation and the camera centre in the table frame
  cv::Matx33d R_wc = cam == 0 ? R_wl_ : rig_.R * R_wl_;
  cv::Vec3d t_wc = cam == 0 ? t_wl_ : rig_.R * t_wl_ + rig_.T;
  cv::Matx33d R_cw = R_wc.t();
  cv::Vec3d C = -(R_cw * t_wc);
  std::vector<cv::Point2d> samples, ideal;
  const bool distorted = !D.empty() && cv::countNonZero(D != 0) > 0;
  for (int v = v0; v < v1; ++v) {
    samples.clear();
    for (int u = 0; u < W; ++u)
      for (int j = 0; j < s; ++j)
        for (int i = 0; i < s; ++i) samples.emplace_back(u + (i + 0.5) / s - 0.5, v + (j + 0.5) / s - 0.5);
    if (distorted) cv::undistortPoints(samples, ideal, cv::Mat(K), D);  // normalised coordinates
    uchar* row = img.ptr<uchar>(v);
    for (int u = 0; u < W; ++u) {
      double acc = 0;
      for (int k = 0; k < s * s; ++k) {
        const size_t idx = size_t(u) * size_t(s * s) + size_t(k);
        double x, y;
        if (distorted) {
          x = ideal[idx].x;
          y = ideal[idx].y;
        } else {
          y = (samples[idx].y - K(1, 2)) / K(1, 1);
          x = (samples[idx].x - K(0, 2) - K(0, 1) * y) / K(0, 0);
        }
        cv::Vec3d d = R_cw * cv::Vec3d(x, y, 1.0);
        acc += shade(C, d);
      }
      row[u] = cv::saturate_cast<uchar>(255.0 * acc / (s * s));
    }
  }
}

void StereoScene::frame(cv::Mat& left, cv::Mat& right, uint64_t frame_index) const {
  cv::Mat* out[2] = {&left, &right};
  for (int cam = 0; cam < 2; ++cam) {
    const cv::Mat& src = clean_[cam];
    out[cam]->create(src.size(), CV_8UC1);  // no-op when preallocated
    if (spec_.noise_sigma <= 0) {
      src.copyTo(*out[cam]);
      continue;
    }
    const size_t mask = noise_.size() - 1;
    uint64_t state = (frame_index + 1) * 0x9E3779B97F4A7C15ull + uint64_t(cam) * 0xBF58476D1CE4E5B9ull;
    for (int v = 0; v < src.rows; ++v) {
      state ^= state >> 31;
      state *= 0x94D049BB133111EBull;
      size_t offset = size_t(state >> 20);
      const uchar* a = src.ptr<uchar>(v);
      uchar* b = out[cam]->ptr<uchar>(v);
      for (int u = 0; u < src.cols; ++u)
        b[u] = cv::saturate_cast<uchar>(a[u] + spec_.noise_sigma * noise_[(offset + size_t(u) * 7) & mask]);
    }
  }
}

std::vector<cv::Point3d> StereoScene::top_outline(size_t i) const {
  const SceneObject& ob = spec_.objects.at(i);
  std::vector<cv::Point3d> out;
  const double cs = std::cos(ob.yaw), sn = std::sin(ob.yaw);
  for (const auto& a : ob.polygon) {
    cv::Vec3d w(ob.x + cs * a.x - sn * a.y, ob.y + sn * a.x + cs * a.y, ob.height);
    cv::Vec3d c = R_wl_ * w + t_wl_;
    out.emplace_back(c[0], c[1], c[2]);
  }
  return out;
}

cv::Point3d StereoScene::centroid_top(size_t i) const {
  const SceneObject& ob = spec_.objects.at(i);
  // area centroid of the outline
  double a = 0, cx = 0, cy = 0;
  const auto& P = ob.polygon;
  for (size_t k = 0, j = P.size() - 1; k < P.size(); j = k++) {
    double cr = P[j].x * P[k].y - P[k].x * P[j].y;
    a += cr;
    cx += (P[j].x + P[k].x) * cr;
    cy += (P[j].y + P[k].y) * cr;
  }
  cx /= 3 * a;
  cy /= 3 * a;
  const double cs = std::cos(ob.yaw), sn = std::sin(ob.yaw);
  cv::Vec3d w(ob.x + cs * cx - sn * cy, ob.y + sn * cx + cs * cy, ob.height);
  cv::Vec3d c = R_wl_ * w + t_wl_;
  return {c[0], c[1], c[2]};
}

cv::Point3d StereoScene::on_top_plane(size_t i, cv::Point2d l) const {
  const SceneObject& ob = spec_.objects.at(i);
  const cv::Matx33d& K = rig_.M1;
  cv::Vec3d d_c((l.x - K(0, 2)) / K(0, 0), (l.y - K(1, 2)) / K(1, 1), 1.0);
  // plane z_table = h in the camera frame: n_c . X = n_c . P0 with n_c = R_wl (0,0,1)
  cv::Vec3d n_c = R_wl_ * cv::Vec3d(0, 0, 1);
  cv::Vec3d p0 = R_wl_ * cv::Vec3d(0, 0, ob.height) + t_wl_;
  double t = n_c.dot(p0) / n_c.dot(d_c);
  cv::Vec3d X = t * d_c;
  return {X[0], X[1], X[2]};
}

static cv::Point3d ray_plane(const cv::Matx33d& R_wl, const cv::Vec3d& t_wl, const cv::Matx33d& K, cv::Point2d l, double z) {
  cv::Vec3d d_c((l.x - K(0, 2)) / K(0, 0), (l.y - K(1, 2)) / K(1, 1), 1.0);
  cv::Vec3d n_c = R_wl * cv::Vec3d(0, 0, 1);
  cv::Vec3d p0 = R_wl * cv::Vec3d(0, 0, z) + t_wl;
  double t = n_c.dot(p0) / n_c.dot(d_c);
  cv::Vec3d X = t * d_c;
  return {X[0], X[1], X[2]};
}

cv::Point3d StereoScene::on_table(cv::Point2d l) const { return ray_plane(R_wl_, t_wl_, rig_.M1, l, 0.0); }

cv::Point3d StereoScene::silhouette_point(size_t i, cv::Point2d l, double* distance) const {
  const SceneObject& ob = spec_.objects.at(i);
  const double cs = std::cos(ob.yaw), sn = std::sin(ob.yaw);
  cv::Point3d best;
  double best_d = 1e300;
  for (double z : {0.0, ob.height}) {
    cv::Point3d X = ray_plane(R_wl_, t_wl_, rig_.M1, l, z);
    cv::Vec3d w = R_wl_.t() * (cv::Vec3d(X.x, X.y, X.z) - t_wl_);  // table frame
    double x = w[0] - ob.x, y = w[1] - ob.y;
    cv::Point2d q(cs * x + sn * y, -sn * x + cs * y);
    const auto& P = ob.polygon;
    for (size_t k = 0; k < P.size(); ++k) {
      cv::Point2d a = P[k], b = P[(k + 1) % P.size()], e = b - a;
      double t = std::clamp((q - a).dot(e) / e.dot(e), 0.0, 1.0);
      double d = cv::norm(q - (a + t * e));
      if (d < best_d) {
        best_d = d;
        best = X;
      }
    }
  }
  if (distance) *distance = best_d;
  return best;
}

}  // namespace mca::sim
