#include "vision/stereo_rig.h"

#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>

#include "mca/paths.h"
#include "mca/error.h"
#include "vision/file_storage.h"
#include "vision/input_limits.h"

namespace mca::vision {

namespace {

cv::Matx33d skew(const cv::Vec3d& t) { return {0, -t[2], t[1], t[2], 0, -t[0], -t[1], t[0], 0}; }

cv::Vec3d null_vector(const cv::Matx33d& A) {
  cv::SVD svd(cv::Mat(A), cv::SVD::FULL_UV);
  cv::Mat v = svd.vt.row(2).t();
  cv::Vec3d e(v.at<double>(0), v.at<double>(1), v.at<double>(2));
  if (std::abs(e[2]) > 1e-12) e /= e[2];
  return e;
}

cv::Vec3d normalise_line(const cv::Vec3d& l) {
  double n = std::hypot(l[0], l[1]);
  return n > 0 ? l / n : l;
}

[[noreturn]] void fail(const std::string& file, int line, const std::string& key, const std::string& what) {
  throw ConfigError(SourceLocation{file, line, 0}, "calibration key '" + key + "': " + what);
}

// the line of `key` in the file (0 when absent), for messages
int line_of(const StorageNode& root, const std::string& key) {
  const StorageNode* n = root.find(key);
  return n ? n->line : 0;
}

// A matrix from the calibration file, CV_64F rows x cols; empty when absent and not required.
// Calibration matrices are 3x3, 3x1 or up to 1x14 (distortion).
cv::Mat read_matrix(const StorageNode& root, const std::string& file, const std::string& key, bool required) {
  const StorageNode* n = root.find(key);
  if (!n) {
    if (required) fail(file, 0, key, "missing (a calibration file has M1, D1, M2, D2, R, T)");
    return {};
  }
  StorageMatrix s = read_storage_matrix(*n, file, key, 16);
  cv::Mat m(s.rows, s.cols, CV_64F);
  for (size_t i = 0; i < s.data.size(); ++i) {
    if (!std::isfinite(s.data[i])) fail(file, n->line, key, "contains a value that is not finite");
    m.ptr<double>()[i] = s.data[i];
  }
  return m;
}

constexpr double kMinFocalPx = 1, kMaxFocalPx = 1e6, kMaxDistortion = 1e3, kMaxBaseline = 1e6;

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

std::string shape(const cv::Mat& m) { return std::to_string(m.rows) + "x" + std::to_string(m.cols); }

cv::Matx33d camera_matrix(const cv::Mat& m, const std::string& file, int line, const std::string& key) {
  if (m.rows != 3 || m.cols != 3) fail(file, line, key, "expected a 3x3 camera matrix, got " + shape(m));
  cv::Matx33d K(m);
  if (!(K(0, 0) > 0 && K(1, 1) > 0)) fail(file, line, key, "focal lengths fx, fy must be > 0");
  if (K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || std::abs(K(2, 2) - 1) > 1e-9)
    fail(file, line, key, "expected [fx s cx; 0 fy cy; 0 0 1]");
  // sane ranges: degenerate matrices give NaN epipolar lines and unbounded searches
  const double fx = K(0, 0), fy = K(1, 1);
  if (fx < kMinFocalPx || fy < kMinFocalPx || fx > kMaxFocalPx || fy > kMaxFocalPx)
    fail(file, line, key, "focal lengths fx = " + num(fx) + ", fy = " + num(fy) + " px are outside the sane range [1, 1e6] px");
  if (fx / fy > 100 || fy / fx > 100) fail(file, line, key, "fx / fy = " + num(fx / fy) + " is ill-conditioned (expected 0.01 .. 100)");
  if (std::abs(K(0, 1)) > fx) fail(file, line, key, "skew " + num(K(0, 1)) + " is larger than fx");
  if (std::abs(K(0, 2)) > kMaxFocalPx || std::abs(K(1, 2)) > kMaxFocalPx)
    fail(file, line, key, "principal point (" + num(K(0, 2)) + ", " + num(K(1, 2)) + ") is far outside any image");
  cv::Mat w;
  cv::SVD::compute(cv::Mat(K), w, cv::SVD::NO_UV);
  if (!(w.at<double>(2) > 0) || w.at<double>(0) / w.at<double>(2) > 1e12) fail(file, line, key, "camera matrix is ill-conditioned");
  return K;
}

cv::Mat distortion(const cv::Mat& m, const std::string& file, int line, const std::string& key) {
  if (m.empty()) return {};
  cv::Mat d = m.reshape(1, 1);
  if (m.rows != 1 && m.cols != 1) fail(file, line, key, "expected a 1xN distortion vector, got " + shape(m));
  int n = d.cols;
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
    fail(file, line, key, "expected 4, 5, 8, 12 or 14 distortion coefficients, got " + std::to_string(n));
  for (int i = 0; i < n; ++i)
    if (std::abs(d.at<double>(i)) > kMaxDistortion)
      fail(file, line, key, "coefficient " + std::to_string(i + 1) + " = " + num(d.at<double>(i)) + " is outside the sane range |d| <= 1000");
  return d.clone();
}

void check_extrinsics(StereoRig& rig, const cv::Mat& R, const cv::Mat& T, const std::string& file, int line_r, int line_t) {
  if (R.rows != 3 || R.cols != 3) fail(file, line_r, "R", "expected a 3x3 rotation matrix, got " + shape(R));
  rig.R = cv::Matx33d(R);
  cv::Matx33d should_be_eye = rig.R * rig.R.t();
  if (cv::norm(should_be_eye - cv::Matx33d::eye()) > 1e-6 || cv::determinant(rig.R) < 0)
    fail(file, line_r, "R", "not a rotation (R R^T != I or det(R) < 0)");
  if (T.total() != 3) fail(file, line_t, "T", "expected a 3-vector, got " + shape(T));
  rig.T = cv::Vec3d(T.ptr<double>()[0], T.ptr<double>()[1], T.ptr<double>()[2]);
  if (cv::norm(rig.T) < 1e-9) fail(file, line_t, "T", "baseline is zero");
  if (cv::norm(rig.T) > kMaxBaseline) fail(file, line_t, "T", "baseline " + num(cv::norm(rig.T)) + " is too large (at most 1e6)");
}

// The image size, 0x0 when the file does not give it; present sizes must be sane.
cv::Size read_size(const StorageNode& root, const std::string& file) {
  double w = 0, h = 0;
  auto get = [&](const char* key, double& v) {
    const StorageNode* n = root.find(key);
    if (n && !n->number(v)) throw ConfigError(SourceLocation{file, n->line, 0}, std::string("calibration key '") + key + "': expected a number");
  };
  get("image_width", w);
  get("image_height", h);
  const char* key = "image_width";
  int line = line_of(root, key);
  if (const StorageNode* n = root.find("imageSize")) {
    key = "imageSize";
    line = n->line;
    if (!n->is_seq() || n->elements.size() != 2 || !n->elements[0].number(w) || !n->elements[1].number(h))
      throw ConfigError(SourceLocation{file, n->line, 0}, "calibration key 'imageSize': expected [width, height]");
  }
  if (w == 0 && h == 0) return {0, 0};
  if (!(w >= 1 && h >= 1) || w != std::floor(w) || h != std::floor(h))
    fail(file, line, key, "image size " + num(w) + "x" + num(h) + " must be whole numbers >= 1");
  if (w > limits::kMaxImageSide || h > limits::kMaxImageSide)
    fail(file, line, key, "image size " + num(w) + "x" + num(h) + " is larger than the limit of " + std::to_string(limits::kMaxImageSide) + " px a side");
  return {int(w), int(h)};
}

// The principal point must lie inside the image or near it (within half the image).
void check_principal_point(const cv::Matx33d& K, cv::Size s, const std::string& file, int line, const std::string& key) {
  if (s.width <= 0) return;
  const double cx = K(0, 2), cy = K(1, 2);
  if (cx < -0.5 * s.width || cx > 1.5 * s.width || cy < -0.5 * s.height || cy > 1.5 * s.height)
    fail(file, line, key, "principal point (" + num(cx) + ", " + num(cy) + ") is far outside the " + std::to_string(s.width) + "x" +
                        std::to_string(s.height) + " image");
}

// Parsed by our own reader (file_storage.h), never by cv::FileStorage: OpenCV 4.6's parser
// crashes or hangs on some malformed text (fuzzing, tests/fuzz/crashes/calibration).
StorageNode open(const std::string& path) {
  StorageNode root = read_storage(path, "calibration file");
  if (!root.is_map())  // a list or a scalar at the top: no M1 ... T to look up
    throw ConfigError(SourceLocation{path, root.line, 0}, "a calibration file is a mapping (M1, D1, M2, D2, R, T, image size) at its top level");
  return root;
}

}  // namespace

void StereoRig::derive() {
  E = skew(T) * R;                                   // eq. 7 (general form)
  F = M2.inv().t() * E * M1.inv();                   // eq. 6
  double n = cv::norm(F);
  if (n > 0) F *= 1.0 / n;
  if (F(2, 2) < 0) F *= -1.0;
  P1 = cv::Matx34d(M1(0, 0), M1(0, 1), M1(0, 2), 0, M1(1, 0), M1(1, 1), M1(1, 2), 0, M1(2, 0), M1(2, 1), M1(2, 2), 0);
  cv::Matx34d Rt(R(0, 0), R(0, 1), R(0, 2), T[0], R(1, 0), R(1, 1), R(1, 2), T[1], R(2, 0), R(2, 1), R(2, 2), T[2]);
  P2 = M2 * Rt;
  epipole_left = null_vector(F);
  epipole_right = null_vector(F.t());
}

bool StereoRig::has_distortion() const {
  auto nz = [](const cv::Mat& d) { return !d.empty() && cv::countNonZero(d != 0) > 0; };
  return nz(D1) || nz(D2);
}

StereoRig StereoRig::from_head(cv::Size size, double f, cv::Point2d c, double b, double beta, const cv::Mat& dist) {
  StereoRig r;
  r.image_size = size;
  r.M1 = r.M2 = cv::Matx33d(f, 0, c.x, 0, f, c.y, 0, 0, 1);
  if (!dist.empty()) {
    r.D1 = dist.clone();
    r.D2 = dist.clone();
  }
  // R_y(beta) as written in eq. 7; the right camera centre sits at (b, 0, 0) in the left frame.
  r.R = cv::Matx33d(std::cos(beta), 0, -std::sin(beta), 0, 1, 0, std::sin(beta), 0, std::cos(beta));
  r.T = -(r.R * cv::Vec3d(b, 0, 0));  // T = (t_x, 0, t_z)
  r.derive();
  return r;
}

// Intrinsics from one file, extrinsics from another (or the same), validated the same way.
static StereoRig read_rig(const StorageNode& fi, const std::string& intrinsics, const StorageNode& fe,
                          const std::string& extrinsics) {
  StereoRig r;
  r.M1 = camera_matrix(read_matrix(fi, intrinsics, "M1", true), intrinsics, line_of(fi, "M1"), "M1");
  r.M2 = camera_matrix(read_matrix(fi, intrinsics, "M2", true), intrinsics, line_of(fi, "M2"), "M2");
  r.D1 = distortion(read_matrix(fi, intrinsics, "D1", false), intrinsics, line_of(fi, "D1"), "D1");
  r.D2 = distortion(read_matrix(fi, intrinsics, "D2", false), intrinsics, line_of(fi, "D2"), "D2");
  check_extrinsics(r, read_matrix(fe, extrinsics, "R", true), read_matrix(fe, extrinsics, "T", true), extrinsics, line_of(fe, "R"),
                   line_of(fe, "T"));
  r.image_size = read_size(fi, intrinsics);
  check_principal_point(r.M1, r.image_size, intrinsics, line_of(fi, "M1"), "M1");
  check_principal_point(r.M2, r.image_size, intrinsics, line_of(fi, "M2"), "M2");
  r.derive();
  bool finite = true;
  for (int i = 0; i < 9; ++i) finite = finite && std::isfinite(r.F.val[i]);
  if (!finite || cv::norm(r.F) < 1e-300) fail(extrinsics, line_of(fe, "T"), "T", "the calibration is degenerate (no finite fundamental matrix)");
  return r;
}

StereoRig StereoRig::load(const std::string& path) {
  StorageNode fs = open(path);
  return read_rig(fs, path, fs, path);
}

StereoRig StereoRig::load(const std::string& intrinsics, const std::string& extrinsics) {
  StorageNode fi = open(intrinsics), fe = open(extrinsics);
  return read_rig(fi, intrinsics, fe, extrinsics);
}

StereoRig load_calibration(const std::string& spec, const std::string& base_dir) {
  size_t comma = spec.find(',');
  if (comma == std::string::npos) return StereoRig::load(resolve_relative(spec, base_dir));
  auto trim = [](std::string t) {
    size_t a = t.find_first_not_of(" \t"), b = t.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
  };
  return StereoRig::load(resolve_relative(trim(spec.substr(0, comma)), base_dir),
                         resolve_relative(trim(spec.substr(comma + 1)), base_dir));
}

void StereoRig::save(const std::string& path) const {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) throw std::runtime_error("cannot write calibration file '" + path + "'");
  fs << "image_width" << image_size.width << "image_height" << image_size.height;
  fs << "M1" << cv::Mat(M1) << "D1" << (D1.empty() ? cv::Mat::zeros(1, 5, CV_64F) : D1);
  fs << "M2" << cv::Mat(M2) << "D2" << (D2.empty() ? cv::Mat::zeros(1, 5, CV_64F) : D2);
  fs << "R" << cv::Mat(R) << "T" << cv::Mat(T) << "E" << cv::Mat(E) << "F" << cv::Mat(F);
}

// Inverse of the distortion model by fixed-point iteration (as OpenCV does), without
// allocating; rational and thin-prism models (more than 5 coefficients) use OpenCV.
static cv::Point2d undistort(cv::Point2d p, const cv::Matx33d& K, const cv::Mat& D) {
  if (D.empty()) return p;
  const double* d = D.ptr<double>();
  if (D.cols > 5) {
    std::vector<cv::Point2d> in{p}, out;
    cv::undistortPoints(in, out, cv::Mat(K), D, cv::noArray(), cv::Mat(K));
    return out[0];
  }
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = D.cols > 4 ? d[4] : 0;
  if (k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0) return p;
  const double y0 = (p.y - K(1, 2)) / K(1, 1);
  const double x0 = (p.x - K(0, 2) - K(0, 1) * y0) / K(0, 0);
  double x = x0, y = y0;
  for (int i = 0; i < 20; ++i) {
    double r2 = x * x + y * y;
    double icdist = 1.0 / (1 + ((k3 * r2 + k2) * r2 + k1) * r2);
    double dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    double dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    x = (x0 - dx) * icdist;
    y = (y0 - dy) * icdist;
  }
  return {K(0, 0) * x + K(0, 1) * y + K(0, 2), K(1, 1) * y + K(1, 2)};
}

cv::Point2d StereoRig::undistort_left(cv::Point2d p) const { return undistort(p, M1, D1); }
cv::Point2d StereoRig::undistort_right(cv::Point2d p) const { return undistort(p, M2, D2); }

cv::Vec3d StereoRig::line_in_right(cv::Point2d l) const { return normalise_line(F * cv::Vec3d(l.x, l.y, 1)); }
cv::Vec3d StereoRig::line_in_left(cv::Point2d r) const { return normalise_line(F.t() * cv::Vec3d(r.x, r.y, 1)); }

cv::Point3d StereoRig::triangulate(cv::Point2d l, cv::Point2d r) const {
  // Linear triangulation (DLT): the null vector of the 4x4 system from both projections
  // (fixed-size Eigen: no allocation in the loop).
  Eigen::Matrix4d A;
  for (int j = 0; j < 4; ++j) {
    A(0, j) = l.x * P1(2, j) - P1(0, j);
    A(1, j) = l.y * P1(2, j) - P1(1, j);
    A(2, j) = r.x * P2(2, j) - P2(0, j);
    A(3, j) = r.y * P2(2, j) - P2(1, j);
  }
  Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  Eigen::Vector4d X = svd.matrixV().col(3);
  return {X(0) / X(3), X(1) / X(3), X(2) / X(3)};
}

static cv::Point2d project(const cv::Point3d& p, const cv::Matx33d& K, const cv::Mat& D) {
  if (!D.empty() && D.cols > 5) {  // rational / thin-prism models: OpenCV's full model
    std::vector<cv::Point3d> in{p};
    std::vector<cv::Point2d> out;
    cv::projectPoints(in, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(K), D, out);
    return out[0];
  }
  double x = p.x / p.z, y = p.y / p.z;
  if (!D.empty()) {
    const double* d = D.ptr<double>();
    int n = D.cols;
    double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = n > 4 ? d[4] : 0;
    double r2 = x * x + y * y;
    double radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
    double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    x = xd;
    y = yd;
  }
  return {K(0, 0) * x + K(0, 1) * y + K(0, 2), K(1, 1) * y + K(1, 2)};
}

cv::Point2d StereoRig::project_left(const cv::Point3d& p) const { return project(p, M1, D1); }
cv::Point2d StereoRig::project_right(const cv::Point3d& p) const {
  cv::Vec3d q = R * cv::Vec3d(p.x, p.y, p.z) + T;
  return project({q[0], q[1], q[2]}, M2, D2);
}

}  // namespace mca::vision

namespace mca::vision {
static cv::Point2d distort(cv::Point2d u, const cv::Matx33d& K, const cv::Mat& D) {
  if (D.empty()) return u;
  double y = (u.y - K(1, 2)) / K(1, 1);
  double x = (u.x - K(0, 2) - K(0, 1) * y) / K(0, 0);
  return project({x, y, 1.0}, K, D);
}
cv::Point2d StereoRig::distort_left(cv::Point2d u) const { return distort(u, M1, D1); }
cv::Point2d StereoRig::distort_right(cv::Point2d u) const { return distort(u, M2, D2); }
}  // namespace mca::vision
