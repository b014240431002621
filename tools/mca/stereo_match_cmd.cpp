// `mca stereo-match`: matches any points of an image pair along their epipolar lines and
// writes a CSV row per point with the reason of each rejection.
#include <algorithm>
#include <boost/program_options.hpp>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "commands.h"
#include "stereo_files.h"
#include "stereo_options.h"
#include "mca/config.h"
#include "vision/input_limits.h"
#include "vision/stereo_matcher.h"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace mca::tool {

namespace {

// --depth-range ZMIN:ZMAX (metres) into p.zmin, p.zmax; false unless 0 < ZMIN < ZMAX.
bool parse_depth_range(const std::string& depth, vision::MatchParams& p) {
  size_t c = depth.find(':');
  char* end = nullptr;
  if (c == std::string::npos || c == 0) return false;
  p.zmin = std::strtod(depth.c_str(), &end);
  if (end != depth.c_str() + c) return false;
  p.zmax = std::strtod(depth.c_str() + c + 1, &end);
  if (*end != '\0' || end == depth.c_str() + c + 1) return false;
  // finite (no nan, inf) and at most 10 km
  return p.zmin > 0 && p.zmax > p.zmin && p.zmax <= 1e4;
}

// The `n` strongest corners of the image, refined to sub-pixel.
std::vector<cv::Point2d> detect_corners(const cv::Mat& image, int n) {
  std::vector<cv::Point2d> pts;
  std::vector<cv::Point2f> c;
  cv::goodFeaturesToTrack(image, c, n, 0.01, 10);
  if (!c.empty()) cv::cornerSubPix(image, c, {5, 5}, {-1, -1}, {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01});
  for (auto& q : c) pts.emplace_back(q.x, q.y);
  std::cerr << "detected " << pts.size() << " corners\n";
  return pts;
}

// The pair must have one size, the calibration's when it gives one; without one, the
// principal points must lie in or near the images.
void check_images(const vision::StereoRig& rig, cv::Size l, cv::Size r, const std::string& left, const std::string& right) {
  auto text = [](cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); };
  if (l != r)
    throw std::runtime_error("the left image '" + left + "' is " + text(l) + " but the right image '" + right + "' is " + text(r));
  if (rig.image_size.width > 0 && rig.image_size != l)
    throw std::runtime_error("the images are " + text(l) + " but the calibration is for " + text(rig.image_size) + " images");
  for (const cv::Matx33d* K : {&rig.M1, &rig.M2}) {
    const double cx = (*K)(0, 2), cy = (*K)(1, 2);
    if (cx < -0.5 * l.width || cx > 1.5 * l.width || cy < -0.5 * l.height || cy > 1.5 * l.height)
      throw std::runtime_error("the calibration's principal point (" + std::to_string(cx) + ", " + std::to_string(cy) +
                               ") is far outside the " + text(l) + " images");
  }
}

// Matches every point in window mode, writes a CSV row per point in input order (with the
// reason of each rejection) and prints the summary: accepted, rejected by reason, and the
// disparity and depth ranges of the accepted points.
void match_points(vision::StereoMatcher& m, const cv::Mat& L, const cv::Mat& R, const std::vector<cv::Point2d>& pts,
                  const vision::MatchParams& p, const std::string& csv) {
  std::ofstream out(csv);
  if (!out) throw std::runtime_error("cannot write '" + csv + "'");
  out << "ul,vl,ur,vr,d_l,d_r,cost,score,accepted,X,Y,Z,reason\n" << std::setprecision(10);
  int accepted = 0;
  int by_reason[vision::kMatchStatusCount] = {};
  std::vector<double> dl, dr;
  double disp[2] = {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  double depth[2] = {disp[0], disp[1]};
  for (const auto& q : pts) {
    vision::PointMatch r = m.match_window(L, R, q, p);
    out << q.x << ',' << q.y << ',' << r.right.x << ',' << r.right.y << ',' << r.d_l << ',' << r.d_r << ',' << r.cost << ','
        << r.score << ',' << (r.accepted ? 1 : 0) << ',' << r.X.x << ',' << r.X.y << ',' << r.X.z << ','
        << vision::reason(r.status) << '\n';
    ++by_reason[int(r.status)];
    if (r.accepted) {
      ++accepted;
      dl.push_back(r.d_l);
      dr.push_back(r.d_r);
      // disparity u_l - u_r of the undistorted points
      const double d = m.rig().undistort_left(q).x - m.rig().undistort_right(r.right).x;
      disp[0] = std::min(disp[0], d), disp[1] = std::max(disp[1], d);
      depth[0] = std::min(depth[0], r.X.z), depth[1] = std::max(depth[1], r.X.z);
    }
  }
  if (!out.flush()) throw std::runtime_error("cannot write '" + csv + "'");
  std::cout << pts.size() << " points, " << accepted << " accepted (t = " << p.max_deviation_px << " px), median d_l "
            << quantile(dl, 0.5) << " px, median d_r " << quantile(dr, 0.5) << " px; wrote " << csv << "\n";
  std::cout << "rejected " << pts.size() - size_t(accepted) << ":";
  const char* sep = " ";
  for (vision::MatchStatus s : {vision::MatchStatus::kBehind, vision::MatchStatus::kOutsideRange, vision::MatchStatus::kNoTexture,
                                vision::MatchStatus::kAmbiguous, vision::MatchStatus::kLeftRightMismatch, vision::MatchStatus::kLowScore,
                                vision::MatchStatus::kDeviation, vision::MatchStatus::kOutsideImage}) {
    std::cout << sep << by_reason[int(s)] << " " << vision::reason(s);
    sep = ", ";
  }
  std::cout << "\n";
  if (accepted > 0)
    std::cout << "accepted: disparity " << disp[0] << " .. " << disp[1] << " px, depth Z " << depth[0] << " .. " << depth[1]
              << " m (searched " << p.zmin << " .. " << p.zmax << " m)\n";
}

}  // namespace

int stereo_match(int argc, char** argv) {
  const char* cmd = "mca stereo-match";
  po::options_description opts("Options");
  std::string calib, left, right, points, csv, depth = "0.2:10";
  int detect = 0, window = 7;
  double threshold = 2.0, min_score = 0.5, uniqueness = 0.02, min_texture = 2.0, lr_tolerance = 1.0, band = 2.0;
  opts.add_options()("help,h", "show this help")("calib", po::value(&calib), "stereo calibration file (M1 D1 M2 D2 R T), or intrinsics.yml,extrinsics.yml")(
      "left", po::value(&left), "left image")("right", po::value(&right), "right image")(
      "points", po::value(&points), "file with one 'u v' per line (left image pixels)")(
      "detect", po::value(&detect), "instead of --points: the N strongest corners of the left image")(
      "window", po::value(&window), "NCC window size, odd (default 7)")(
      "depth-range", po::value(&depth), "ZMIN:ZMAX in metres: the part of the epipolar line searched (default 0.2:10)")(
      "threshold", po::value(&threshold), "t: largest accepted deviation d_l, d_r in px (default 2)")(
      "min-score", po::value(&min_score), "lowest accepted NCC (default 0.5)")(
      "uniqueness", po::value(&uniqueness),
      "reject as ambiguous when the best NCC beats the best one outside its peak by at most this margin (default 0.02; 0: only ties)")(
      "min-texture", po::value(&min_texture), "reject left windows whose standard deviation is below this, grey levels (default 2)")(
      "lr-tolerance", po::value(&lr_tolerance), "left-right check: largest distance of the search back from G_l, px (default 1)")(
      "no-lr-check", "skip the left-right check")(
      "no-affine", "keep the NCC peak: no affine refinement of G_r (nor its choice between two close peaks)")(
      "band", po::value(&band),
      "epipolar band: seek G_r up to this far from L_r, px (default 2; 0: on L_r); a peak farther off is a deviation")(
      "csv", po::value(&csv), "output CSV: ul,vl,ur,vr,d_l,d_r,cost,score,accepted,X,Y,Z,reason, a row per point in input order");
  po::variables_map vm;
  if (!parse_args(argc, argv, opts, nullptr, nullptr, vm, cmd)) return 2;
  if (vm.count("help")) {
    std::cout << "Usage: " << cmd << " --calib FILE --left IMG --right IMG (--points FILE | --detect N) --csv OUT [options]\n"
              << "Matches left-image points along their epipolar lines L_r = F G_l (eq. 11) by normalised\n"
              << "cross-correlation with sub-pixel refinement and a left-right check; reports the deviations\n"
              << "d_l, d_r (eq. 12), the cost C = d_l^2 + d_r^2 (eq. 13) and the triangulated 3-D point\n"
              << "(left camera frame, m). Only the part of L_r in front of both cameras and within --depth-range\n"
              << "is searched. Rejected points keep their row with accepted = 0 and the reason: behind, outside\n"
              << "range, no texture, ambiguous, left-right, low score, deviation above t, outside image.\n\n"
              << opts;
    return 0;
  }
  if (calib.empty() || left.empty() || right.empty() || csv.empty() || (points.empty() == (detect <= 0))) {
    std::cerr << cmd << ": need --calib, --left, --right, --csv and one of --points FILE or --detect N\n";
    return 2;
  }
  if (window < 3 || window % 2 == 0 || window > vision::limits::kMaxWindowPx) {
    std::cerr << cmd << ": --window must be odd, >= 3 and <= " << vision::limits::kMaxWindowPx << "\n";
    return 2;
  }
  if (detect > 100000) {
    std::cerr << cmd << ": --detect " << detect << " is too large (at most 100000 corners)\n";
    return 2;
  }
  if (!check_option(cmd, "threshold", threshold, 0, 1e4) || !check_option(cmd, "min-score", min_score, -1, 1) ||
      !check_option(cmd, "uniqueness", uniqueness, 0, 2) || !check_option(cmd, "min-texture", min_texture, 0, 255) ||
      !check_option(cmd, "lr-tolerance", lr_tolerance, 0, 1e4) || !check_option(cmd, "band", band, 0, vision::kMaxBandPx))
    return 2;
  vision::MatchParams p;
  p.mode = vision::MatchMode::kWindow;
  p.window_px = window;
  p.max_deviation_px = threshold;
  p.min_score = min_score;
  p.uniqueness = uniqueness;
  p.min_texture = min_texture;
  p.lr_tolerance = lr_tolerance;
  p.band_px = band;
  p.lr_check = !vm.count("no-lr-check");
  p.affine = !vm.count("no-affine");
  if (!parse_depth_range(depth, p)) {
    std::cerr << cmd << ": --depth-range must be ZMIN:ZMAX with 0 < ZMIN < ZMAX (metres), got '" << depth << "'\n";
    return 2;
  }
  return guarded(cmd, [&] {
    vision::StereoMatcher m;
    m.set_rig(vision::load_calibration(calib));
    check_output(csv, "the CSV file");
    cv::Mat L = read_gray(left), R = read_gray(right);
    check_images(m.rig(), L.size(), R.size(), left, right);
    const std::vector<cv::Point2d> pts = points.empty() ? detect_corners(L, detect) : read_points(points, L.size());
    match_points(m, L, R, pts, p, csv);
    return 0;
  });
}

}  // namespace mca::tool
