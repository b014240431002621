// StereoRig: the calibrated stereo head. Intrinsics M1, M2 (the paper's C_l, C_r, eq. 8),
// distortion D1, D2, and the pose of the right camera relative to the left one,
// x_r = R x_l + T (OpenCV's stereoCalibrate convention). The head frame (HCS) is the left
// camera frame: x right, y down, z forward, in metres.
//
// Convention for F: x_r^T F x_l = 0 (OpenCV's), so that L_r = F G_l (eq. 11) is the epipolar
// line of a left point in the right image. The paper's eq. 4 writes the transpose; eqs. 6
// and 11 match this convention.
#pragma once
#include <opencv2/core.hpp>
#include <string>

namespace mca::vision {

struct StereoRig {
  cv::Size image_size;  // 0x0 when the file does not say
  cv::Matx33d M1 = cv::Matx33d::eye(), M2 = cv::Matx33d::eye();
  cv::Mat D1, D2;  // 1xN CV_64F, N in {4, 5, 8, 12, 14}; empty = no distortion
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Vec3d T{0, 0, 0};

  // Derived by derive():
  cv::Matx33d E, F;          // essential and fundamental matrices, ||F|| = 1, F(2,2) >= 0
  cv::Matx34d P1, P2;        // projection matrices of undistorted pixels, left camera frame
  cv::Vec3d epipole_left;    // F e_l = 0, homogeneous, w = 1 unless at infinity
  cv::Vec3d epipole_right;   // F^T e_r = 0

  // E = [T]x R (eq. 7 for T = (t_x, 0, t_z), R = R_y(beta)); F = M2^-T E M1^-1 (eq. 6).
  void derive();
  bool has_distortion() const;
  double baseline() const { return cv::norm(T); }

  // A head like the paper's: baseline b along x, the right camera turned by beta about y
  // (eq. 7), the same pinhole (focal length in pixels, principal point) for both cameras.
  static StereoRig from_head(cv::Size size, double focal_px, cv::Point2d principal, double baseline_m,
                             double beta_rad, const cv::Mat& distortion = cv::Mat());

  // OpenCV FileStorage (YAML or XML) with M1 D1 M2 D2 R T and image_width/image_height
  // (or imageSize). Validates shapes and values; throws mca::ConfigError naming file and key.
  static StereoRig load(const std::string& path);
  // The stereo_calib sample's pair: intrinsics.yml (M1 D1 M2 D2) + extrinsics.yml (R T).
  static StereoRig load(const std::string& intrinsics, const std::string& extrinsics);
  void save(const std::string& path) const;

  // Undistorted pixel coordinates (same camera matrix), for points of either image.
  cv::Point2d undistort_left(cv::Point2d p) const;
  cv::Point2d undistort_right(cv::Point2d p) const;
  // Eq. 11 on undistorted pixels: lines (a, b, c) with a^2 + b^2 = 1.
  cv::Vec3d line_in_right(cv::Point2d left_undistorted) const;
  cv::Vec3d line_in_left(cv::Point2d right_undistorted) const;
  // Triangulates undistorted pixels to a point in the head (left camera) frame.
  cv::Point3d triangulate(cv::Point2d left_undistorted, cv::Point2d right_undistorted) const;
  // Undistorted pixel -> pixel of the (distorted) image, for either camera.
  cv::Point2d distort_left(cv::Point2d undistorted) const;
  cv::Point2d distort_right(cv::Point2d undistorted) const;
  // Projects a head-frame point into either image, with distortion.
  cv::Point2d project_left(const cv::Point3d& p) const;
  cv::Point2d project_right(const cv::Point3d& p) const;
};

// A calibration parameter's value: one file or "intrinsics.yml,extrinsics.yml", relative
// paths taken against `base_dir` ("" = the current directory; a module passes its
// parameter's base_dir(), the directory of the config file that set it).
StereoRig load_calibration(const std::string& spec, const std::string& base_dir = "");

// Distance of a point from a line (a, b, c) normalised to a^2 + b^2 = 1: the deviation
// d of eq. 12.
inline double line_distance(const cv::Vec3d& l, cv::Point2d p) { return std::abs(l[0] * p.x + l[1] * p.y + l[2]); }

}  // namespace mca::vision
