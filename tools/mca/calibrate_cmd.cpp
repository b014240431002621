// `mca calibrate`: stereo calibration from chessboard pairs, with progress, rejected pairs
// named, and the epipolar error statistics of all corners.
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
#include "calibrate_views.h"
#include "calibrate_capture.h"
#include "mca/config.h"
#include "vision/input_limits.h"
#include "vision/stereo_matcher.h"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace mca::tool {

namespace {

std::vector<std::string> glob_files(const std::string& pattern) {
  // a '*' or '?' in the file name part; the folder is literal
  fs::path p(pattern);
  fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::string name = p.filename().string();
  std::vector<std::string> out;
  if (!fs::is_directory(dir)) return out;
  // '*' and '?' with one backtracking point: linear in the name, whatever the pattern
  auto match = [](const char* pat, const char* s) {
    const char *star = nullptr, *resume = nullptr;
    while (*s) {
      if (*pat == '?' || (*pat && *pat != '*' && *pat == *s)) {
        ++pat, ++s;
      } else if (*pat == '*') {
        star = pat++;
        resume = s;
      } else if (star) {
        pat = star + 1;
        s = ++resume;
      } else {
        return false;
      }
    }
    while (*pat == '*') ++pat;
    return !*pat;
  };
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const auto& e = *it;
    if (!match(name.c_str(), e.path().filename().string().c_str())) continue;
    if (out.size() >= vision::limits::kMaxListEntries)
      throw std::runtime_error("the glob '" + pattern + "' matches more than " + std::to_string(vision::limits::kMaxListEntries) + " files");
    out.push_back(e.path().string());  // not only regular files: those are rejected by name below
  }
  if (ec) throw std::runtime_error("cannot list '" + dir.string() + "': " + ec.message());
  std::sort(out.begin(), out.end());
  return out;
}

// The image pairs of --list FILE, or of --left GLOB --right GLOB paired in sorted order.
std::vector<std::pair<std::string, std::string>> image_pairs(const std::string& list, const std::string& left_glob,
                                                             const std::string& right_glob) {
  std::vector<std::pair<std::string, std::string>> pairs;
  if (!list.empty()) {
    pairs = read_list(list);
  } else {
    auto l = glob_files(left_glob), r = glob_files(right_glob);
    if (l.size() != r.size())
      throw std::runtime_error(std::to_string(l.size()) + " left but " + std::to_string(r.size()) + " right images match the globs");
    for (size_t i = 0; i < l.size(); ++i) pairs.emplace_back(l[i], r[i]);
  }
  if (pairs.empty()) throw std::runtime_error("no image pairs");
  return pairs;
}

// Finds the board in both images of each pair, printing progress per pair and the reason
// for each rejected pair on stderr.
BoardViews find_boards(const std::vector<std::pair<std::string, std::string>>& pairs, cv::Size board, double square,
                       const std::string& board_text) {
  BoardViews v;
  const std::vector<cv::Point3f> corners3 = board_corners(board, square);
  for (size_t k = 0; k < pairs.size(); ++k) {
    std::cerr << "pair " << k + 1 << "/" << pairs.size() << " " << fs::path(pairs[k].first).filename().string() << " "
              << fs::path(pairs[k].second).filename().string() << ": ";
    std::string why;
    std::vector<cv::Point2f> c[2];
    for (int s = 0; s < 2 && why.empty(); ++s) {
      const std::string& f = s ? pairs[k].second : pairs[k].first;
      const std::string side = s ? "right" : "left";
      if (!fs::exists(f)) {
        why = side + " image does not exist";
        continue;
      }
      Result<cv::Mat> img = vision::read_image(f, cv::IMREAD_GRAYSCALE);
      if (!img) why = side + ": " + img.message();
      else if (!v.size.empty() && img->size() != v.size) why = "image size differs from the first pair's";
      else if (!find_corners(*img, board, c[s], false)) why = side + ": no " + board_text + " chessboard found";
      else if (v.size.empty()) v.size = img->size();
    }
    if (!why.empty()) {
      std::cerr << "rejected (" << why << ")\n";
      ++v.rejected;
      continue;
    }
    std::cerr << "ok, " << c[0].size() << " corners each\n";
    v.left.push_back(c[0]);
    v.right.push_back(c[1]);
    v.object.push_back(corners3);
  }
  if (v.left.size() < 3) throw std::runtime_error("only " + std::to_string(v.left.size()) + " usable pairs; need at least 3");
  return v;
}

}  // namespace

// --board "9x6": inner corners per row x column, both in 2..kMaxBoardSide.
bool parse_board(const std::string& text, cv::Size& board) {
  int a = 0, b = 0;
  char x = 0;
  std::istringstream ss(text);
  if (!(ss >> a >> x >> b) || x != 'x' || a < 2 || b < 2 || a > kMaxBoardSide || b > kMaxBoardSide) return false;
  if (ss >> std::ws, !ss.eof()) return false;
  board = cv::Size(a, b);
  return true;
}

std::vector<cv::Point3f> board_corners(cv::Size board, double square) {
  std::vector<cv::Point3f> corners3;
  for (int j = 0; j < board.height; ++j)
    for (int i = 0; i < board.width; ++i) corners3.emplace_back(float(i * square), float(j * square), 0.f);
  return corners3;
}

bool find_corners(const cv::Mat& gray, cv::Size board, std::vector<cv::Point2f>& corners, bool fast) {
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | (fast ? cv::CALIB_CB_FAST_CHECK : 0);
  if (!cv::findChessboardCorners(gray, board, corners, flags)) return false;
  cv::cornerSubPix(gray, corners, {11, 11}, {-1, -1}, {cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01});
  return true;
}

Calibration calibrate_pair(const BoardViews& v) {
  std::cerr << "calibrating each camera ...\n";
  cv::Mat M1, D1, M2, D2, R, T, E, F;
  std::vector<cv::Mat> rv, tv;
  double rms1 = cv::calibrateCamera(v.object, v.left, v.size, M1, D1, rv, tv);
  double rms2 = cv::calibrateCamera(v.object, v.right, v.size, M2, D2, rv, tv);
  std::cerr << "  left RMS " << rms1 << " px, right RMS " << rms2 << " px\ncalibrating the pair ...\n";
  Calibration c;
  c.rms = cv::stereoCalibrate(v.object, v.left, v.right, M1, D1, M2, D2, v.size, R, T, E, F, cv::CALIB_USE_INTRINSIC_GUESS,
                              {cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6});
  vision::StereoRig& rig = c.rig;
  rig.image_size = v.size;
  rig.M1 = cv::Matx33d(M1);
  rig.M2 = cv::Matx33d(M2);
  rig.D1 = D1.reshape(1, 1).clone();
  rig.D2 = D2.reshape(1, 1).clone();
  rig.R = cv::Matx33d(R);
  rig.T = cv::Vec3d(T.at<double>(0), T.at<double>(1), T.at<double>(2));
  rig.derive();  // F from eqs. 6-8
  // F of eqs. 6-8 against stereoCalibrate's own F (both scaled to unit norm, same sign)
  cv::Matx33d Fcv(F);
  Fcv *= 1.0 / cv::norm(Fcv);
  if (Fcv(2, 2) < 0) Fcv *= -1.0;
  c.f_diff = cv::norm(Fcv - rig.F, cv::NORM_INF);
  return c;
}

// On undistorted points (eq. 12, 13).
void report_calibration(const BoardViews& v, const Calibration& c, double threshold, const std::string& out) {
  const vision::StereoRig& rig = c.rig;
  std::vector<double> dl, dr, cost, sum;
  int over = 0;
  for (size_t k = 0; k < v.left.size(); ++k)
    for (size_t i = 0; i < v.left[k].size(); ++i) {
      cv::Point2d ul = rig.undistort_left(v.left[k][i]), ur = rig.undistort_right(v.right[k][i]);
      double a = vision::line_distance(rig.line_in_left(ur), ul), b = vision::line_distance(rig.line_in_right(ul), ur);
      dl.push_back(a);
      dr.push_back(b);
      cost.push_back(a * a + b * b);
      sum.push_back(a + b);
      over += (a > threshold || b > threshold);
    }
  auto mean = [](const std::vector<double>& x) {
    double s = 0;
    for (double e : x) s += e;
    return s / double(x.size());
  };
  std::cout << std::fixed << std::setprecision(4);
  std::cout << "pairs used " << v.left.size() << ", rejected " << v.rejected << "; image size " << v.size.width << "x"
            << v.size.height << "\nRMS reprojection error " << c.rms << " px\n"
            << "average epipolar error (mean of d_l + d_r) " << mean(sum) << " px over " << sum.size() << " corners\n";
  std::cout << "            mean    median       p95       max\n";
  auto row = [&](const char* n, const std::vector<double>& x) {
    std::cout << std::setw(6) << n << std::setw(10) << mean(x) << std::setw(10) << quantile(x, 0.5) << std::setw(10)
              << quantile(x, 0.95) << std::setw(10) << *std::max_element(x.begin(), x.end()) << "\n";
  };
  row("d_l", dl);
  row("d_r", dr);
  row("C", cost);
  std::cout << over << " corners with d_l or d_r above " << threshold << " px\n";
  std::cout << std::scientific << std::setprecision(2) << "F (eqs. 6-8) vs stereoCalibrate's F: largest difference "
            << c.f_diff << " (unit-norm matrices)\nwrote " << out << "\n";
}

int calibrate(int argc, char** argv) {
  const char* cmd = "mca calibrate";
  po::options_description opts("Options");
  std::string board_text = "9x6", list, left_glob, right_glob, out;
  double square = 0.025, threshold = 1.0;
  opts.add_options()("help,h", "show this help")("board", po::value(&board_text), "inner corners per row x column (default 9x6)")(
      "square", po::value(&square), "square size in metres (default 0.025)")(
      "list", po::value(&list), "image list: OpenCV <imagelist> XML/YAML (left, right alternating) or 'left right' per line")(
      "left", po::value(&left_glob), "glob of left images (with --right; paired in sorted order)")(
      "right", po::value(&right_glob), "glob of right images")("out,o", po::value(&out), "write the calibration here (YAML)")(
      "threshold", po::value(&threshold), "count corners whose d_l or d_r exceed this (px, default 1)");
  CaptureOptions capture;
  add_capture_options(opts, capture);
  po::variables_map vm;
  if (!parse_args(argc, argv, opts, nullptr, nullptr, vm, cmd)) return 2;
  if (vm.count("help")) {
    std::cout << "Usage: " << cmd << " (--list FILE | --left GLOB --right GLOB | --capture LEFT RIGHT) [--board 9x6] [--square 0.025] --out FILE\n"
              << "Stereo calibration from chessboard pairs. Prints progress per pair, names rejected pairs with the\n"
              << "reason, writes M1 D1 M2 D2 R T E F, and reports the RMS reprojection error and the symmetric\n"
              << "epipolar distances of all corners (d_l, d_r of eq. 12 and C = d_l^2 + d_r^2).\n\n"
              << "With --capture the pairs come from two live cameras: frames whose capture times differ by at most\n"
              << "--max-skew are paired, and a pair is kept when both images show the whole board, sharp, and it moved\n"
              << "by --min-move from every kept view. Progress: views kept / wanted, how much of each image the kept\n"
              << "boards cover, and the rejects by reason. Exit codes: 0 written, 1 error, 2 bad command line,\n"
              << "3 timed out (--timeout), 130 stopped by Ctrl-C (nothing is written then).\n"
              << "  e.g. " << cmd << " --capture /dev/video0 /dev/video2 --size 1280x720 --views 20 --out rig.yaml\n\n"
              << opts;
    return 0;
  }
  cv::Size board;
  if (!parse_board(board_text, board)) {
    std::cerr << cmd << ": --board must look like 9x6 (inner corners, 2 to " << kMaxBoardSide << " a side), got '" << board_text << "'\n";
    return 2;
  }
  if (!check_option(cmd, "square", square, -1e15, 1e4) || !check_option(cmd, "threshold", threshold, 0, 1e4)) return 2;
  if (!(square > 0)) {
    std::cerr << cmd << ": --square must be > 0\n";
    return 2;
  }
  const bool live = vm.count("capture") > 0;
  cv::Size size;
  if (live && !check_capture_options(cmd, capture, size)) return 2;
  if (int(live) + int(!list.empty()) + int(!left_glob.empty() || !right_glob.empty()) != 1 ||
      (!live && list.empty() && (left_glob.empty() || right_glob.empty())) || out.empty()) {
    std::cerr << cmd << ": give one of --list FILE, both --left GLOB and --right GLOB, or --capture LEFT RIGHT; and --out FILE\n";
    return 2;
  }
  return guarded(cmd, [&] {
    check_output(out, "the calibration");
    BoardViews views;
    if (!live) views = find_boards(image_pairs(list, left_glob, right_glob), board, square, board_text);
    else if (const int code = capture_views(capture, size, board, square, board_text, views)) return code;
    const Calibration c = calibrate_pair(views);
    c.rig.save(out);
    report_calibration(views, c, threshold, out);
    return 0;
  });
}

}  // namespace mca::tool
