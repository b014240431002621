// The stereo rig: F from eqs. 6-8 against OpenCV, epipolar lines (eq. 11), deviations
// (eq. 12), triangulation, and calibration files with their errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <random>

#include "mca/error.h"
#include "vision/stereo_rig.h"

using namespace mca::vision;
namespace fs = std::filesystem;

namespace {
StereoRig paper_like_rig(bool distorted = false) {
  cv::Mat d;
  if (distorted) d = (cv::Mat_<double>(1, 5) << -0.12, 0.05, 0.001, -0.0005, 0.0);
  return StereoRig::from_head({640, 480}, 800.0, {319.5, 239.5}, 0.09, -3.0 * CV_PI / 180.0, d);
}

std::vector<cv::Point3d> random_points(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-0.15, 0.15), z(0.5, 1.0);
  std::vector<cv::Point3d> p;
  for (int i = 0; i < n; ++i) p.emplace_back(xy(rng), xy(rng), z(rng));
  return p;
}

cv::Matx33d unit(const cv::Matx33d& F) {
  cv::Matx33d G = F * (1.0 / cv::norm(F));
  return G(2, 2) < 0 ? G * -1.0 : G;
}
}  // namespace

TEST(StereoRig, FundamentalMatrixFromCalibrationMatchesOpenCV) {
  StereoRig rig = paper_like_rig();
  // OpenCV's F from 60 exact correspondences (8-point algorithm): the same matrix up to scale.
  std::vector<cv::Point2d> l, r;
  for (const auto& p : random_points(60, 3)) {
    l.push_back(rig.project_left(p));
    r.push_back(rig.project_right(p));
  }
  cv::Matx33d F_cv(cv::findFundamentalMat(l, r, cv::FM_8POINT));
  EXPECT_LT(cv::norm(unit(F_cv) - unit(rig.F)), 1e-6) << cv::Mat(rig.F) << "\n" << cv::Mat(F_cv);
  // eq. 7's structure: T = (t_x, 0, t_z), R = R_y(beta)
  EXPECT_NEAR(rig.T[1], 0.0, 1e-15);
  EXPECT_NEAR(rig.baseline(), 0.09, 1e-12);
  EXPECT_NEAR(cv::determinant(rig.F), 0.0, 1e-12) << "rank 2";
  // epipoles: F e_l = 0, F^T e_r = 0; e_l is the right camera centre seen from the left
  EXPECT_LT(cv::norm(rig.F * rig.epipole_left), 1e-9);
  EXPECT_LT(cv::norm(rig.F.t() * rig.epipole_right), 1e-9);
}

TEST(StereoRig, EpipolarLinesAndDeviations) {
  StereoRig rig = paper_like_rig();
  for (const auto& p : random_points(50, 7)) {
    cv::Point2d l = rig.project_left(p), r = rig.project_right(p);
    cv::Vec3d Lr = rig.line_in_right(l), Ll = rig.line_in_left(r);
    EXPECT_NEAR(std::hypot(Lr[0], Lr[1]), 1.0, 1e-12);
    EXPECT_LT(line_distance(Lr, r), 1e-6) << "the right point lies on L_r = F G_l (eq. 11)";
    EXPECT_LT(line_distance(Ll, l), 1e-6);
    // a point moved by 2 px perpendicular to the line deviates by 2 px (eq. 12)
    cv::Point2d off = r + 2.0 * cv::Point2d(Lr[0], Lr[1]);
    EXPECT_NEAR(line_distance(Lr, off), 2.0, 1e-6);
  }
}

TEST(StereoRig, TriangulationRecoversPointsWithAndWithoutDistortion) {
  for (bool distorted : {false, true}) {
    StereoRig rig = paper_like_rig(distorted);
    EXPECT_EQ(rig.has_distortion(), distorted);
    for (const auto& p : random_points(40, 11)) {
      cv::Point2d l = rig.undistort_left(rig.project_left(p)), r = rig.undistort_right(rig.project_right(p));
      cv::Point3d q = rig.triangulate(l, r);
      EXPECT_LT(cv::norm(q - p), 1e-6) << (distorted ? "distorted" : "pinhole");
    }
  }
}

namespace {
struct TmpFile {
  std::string path;
  explicit TmpFile(const std::string& name, const std::string& text = "") {
    path = (fs::temp_directory_path() / ("mca_rig_" + std::to_string(getpid()) + "_" + name)).string();
    if (!text.empty()) std::ofstream(path) << text;
  }
  ~TmpFile() { fs::remove(path); }
};
std::string load_error(const std::string& text) {
  TmpFile f("bad.yml", text);
  try {
    StereoRig::load(f.path);
    return "";
  } catch (const mca::ConfigError& e) {
    return e.what();
  }
}
}  // namespace

TEST(StereoRig, SaveLoadRoundTripAndTheStereoCalibPair) {
  StereoRig rig = paper_like_rig(true);
  TmpFile f("rig.yml");
  rig.save(f.path);
  StereoRig back = StereoRig::load(f.path);
  EXPECT_EQ(back.image_size, cv::Size(640, 480));
  EXPECT_LT(cv::norm(back.F - rig.F), 1e-12);
  EXPECT_LT(cv::norm(back.D1 - rig.D1), 1e-15);
  // the stereo_calib sample writes intrinsics.yml + extrinsics.yml
  TmpFile in("intrinsics.yml"), ex("extrinsics.yml");
  {
    cv::FileStorage a(in.path, cv::FileStorage::WRITE);
    a << "M1" << cv::Mat(rig.M1) << "D1" << rig.D1 << "M2" << cv::Mat(rig.M2) << "D2" << rig.D2;
    cv::FileStorage b(ex.path, cv::FileStorage::WRITE);
    b << "R" << cv::Mat(rig.R) << "T" << cv::Mat(rig.T);
  }
  StereoRig pair = StereoRig::load(in.path, ex.path);
  EXPECT_LT(cv::norm(pair.F - rig.F), 1e-12);
}

TEST(StereoRig, BadCalibrationFilesNameFileAndKey) {
  const std::string ok_m = "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [800, 0, 320, 0, 800, 240, 0, 0, 1]\n";
  const std::string R = "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n";
  const std::string T = "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [-0.09, 0, 0]\n";
  const std::string head = "%YAML:1.0\n---\n";
  EXPECT_EQ(load_error(head + "M1: " + ok_m + "M2: " + ok_m + R + T), "");
  std::string m = load_error(head + "M1: " + ok_m + R + T);
  EXPECT_NE(m.find("mca_rig_"), std::string::npos) << m;
  EXPECT_NE(m.find("calibration key 'M2': missing"), std::string::npos) << m;
  m = load_error(head + "M1: " + ok_m + "M2: !!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n   data: [1, 0, 0, 1]\n" + R + T);
  EXPECT_NE(m.find("'M2': expected a 3x3 camera matrix, got 2x2"), std::string::npos) << m;
  m = load_error(head + "M1: " + ok_m + "M2: " + ok_m +
                 "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [1, 0.2, 0, 0, 1, 0, 0, 0, 1]\n" + T);
  EXPECT_NE(m.find("'R': not a rotation"), std::string::npos) << m;
  m = load_error(head + "M1: " + ok_m + "M2: " + ok_m + R +
                 "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [0, 0, 0]\n");
  EXPECT_NE(m.find("'T': baseline is zero"), std::string::npos) << m;
  m = load_error(head + "M1: " + ok_m + "M2: " + ok_m + "D1: !!opencv-matrix\n   rows: 1\n   cols: 3\n   dt: d\n   data: [0, 0, 0]\n" + R + T);
  EXPECT_NE(m.find("'D1': expected 4, 5, 8, 12 or 14 distortion coefficients, got 3"), std::string::npos) << m;
  m = load_error(head + "M1: [broken\n");
  EXPECT_NE(m.find("cannot parse calibration file"), std::string::npos) << m;
  try {
    StereoRig::load("/nonexistent/calib.yml");
    FAIL();
  } catch (const mca::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/calib.yml: cannot read calibration file"), std::string::npos) << e.what();
  }
}
