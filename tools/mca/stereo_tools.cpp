// `mca stereo-match` (match any points of an image pair along their epipolar lines) and
// `mca calibrate` (stereo calibration from chessboard pairs, with progress, rejected pairs
// named, and the epipolar error statistics of all corners).
#include <algorithm>
#include <boost/program_options.hpp>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "commands.h"
#include "mca/config.h"
#include "vision/stereo_matcher.h"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace mca::tool {

namespace {

cv::Mat read_gray(const std::string& path) {
  if (!fs::exists(path)) throw std::runtime_error("image '" + path + "' does not exist");
  cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw std::runtime_error("image '" + path + "' cannot be read as an image");
  return m;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t i = size_t(std::clamp(q, 0.0, 1.0) * double(v.size() - 1) + 0.5);
  return v[i];
}

}  // namespace

int stereo_match(int argc, char** argv) {
  const char* cmd = "mca stereo-match";
  po::options_description opts("Options");
  std::string calib, left, right, points, csv, depth;
  int detect = 0, window = 7;
  double threshold = 2.0, min_score = 0.5;
  opts.add_options()("help,h", "show this help")("calib", po::value(&calib), "stereo calibration file (M1 D1 M2 D2 R T), or intrinsics.yml,extrinsics.yml")(
      "left", po::value(&left), "left image")("right", po::value(&right), "right image")(
      "points", po::value(&points), "file with one 'u v' per line (left image pixels)")(
      "detect", po::value(&detect), "instead of --points: the N strongest corners of the left image")(
      "window", po::value(&window), "NCC window size, odd (default 7)")(
      "depth-range", po::value(&depth), "ZMIN:ZMAX in metres: bounds the search along the epipolar line")(
      "threshold", po::value(&threshold), "t: largest accepted deviation d_l, d_r in px (default 2)")(
      "min-score", po::value(&min_score), "lowest accepted NCC (default 0.5)")("no-lr-check", "skip the left-right check")(
      "csv", po::value(&csv), "output CSV: ul,vl,ur,vr,d_l,d_r,cost,score,accepted,X,Y,Z, a row per point in input order");
  po::variables_map vm;
  if (!parse_args(argc, argv, opts, nullptr, nullptr, vm, cmd)) return 2;
  if (vm.count("help")) {
    std::cout << "Usage: " << cmd << " --calib FILE --left IMG --right IMG (--points FILE | --detect N) --csv OUT [options]\n"
              << "Matches left-image points along their epipolar lines L_r = F G_l (eq. 11) by normalised\n"
              << "cross-correlation with sub-pixel refinement and a left-right check; reports the deviations\n"
              << "d_l, d_r (eq. 12), the cost C = d_l^2 + d_r^2 (eq. 13) and the triangulated 3-D point\n"
              << "(left camera frame, m). Rejected points keep their row with accepted = 0.\n\n"
              << opts;
    return 0;
  }
  if (calib.empty() || left.empty() || right.empty() || csv.empty() || (points.empty() == (detect <= 0))) {
    std::cerr << cmd << ": need --calib, --left, --right, --csv and one of --points FILE or --detect N\n";
    return 2;
  }
  if (window < 3 || window % 2 == 0) {
    std::cerr << cmd << ": --window must be odd and >= 3\n";
    return 2;
  }
  vision::MatchParams p;
  p.mode = vision::MatchMode::kWindow;
  p.window = window;
  p.threshold = threshold;
  p.min_score = min_score;
  p.lr_check = !vm.count("no-lr-check");
  if (!depth.empty()) {
    size_t c = depth.find(':');
    char* end = nullptr;
    if (c != std::string::npos) {
      p.zmin = std::strtod(depth.c_str(), &end);
      p.zmax = std::strtod(depth.c_str() + c + 1, &end);
    }
    if (c == std::string::npos || !(p.zmin > 0) || !(p.zmax > p.zmin) || *end != '\0') {
      std::cerr << cmd << ": --depth-range must be ZMIN:ZMAX with 0 < ZMIN < ZMAX (metres), got '" << depth << "'\n";
      return 2;
    }
  }
  return guarded(cmd, [&] {
    vision::StereoMatcher m;
    m.set_rig(vision::load_calibration(calib));
    cv::Mat L = read_gray(left), R = read_gray(right);
    std::vector<cv::Point2d> pts;
    if (!points.empty()) {
      std::ifstream in(points);
      if (!in) throw std::runtime_error("cannot read points file '" + points + "'");
      std::string line;
      for (int n = 1; std::getline(in, line); ++n) {
        size_t h = line.find('#');
        if (h != std::string::npos) line.resize(h);
        if (line.find_first_not_of(" \t\r,") == std::string::npos) continue;
        std::replace(line.begin(), line.end(), ',', ' ');
        std::istringstream ss(line);
        double u, v;
        std::string rest;
        if (!(ss >> u >> v) || (ss >> rest))
          throw std::runtime_error(points + ":" + std::to_string(n) + ": expected 'u v' (two numbers), got '" + line + "'");
        if (u < 0 || v < 0 || u > L.cols - 1 || v > L.rows - 1)
          throw std::runtime_error(points + ":" + std::to_string(n) + ": point (" + std::to_string(u) + ", " + std::to_string(v) +
                                   ") is outside the " + std::to_string(L.cols) + "x" + std::to_string(L.rows) + " left image");
        pts.emplace_back(u, v);
      }
      if (pts.empty()) throw std::runtime_error("points file '" + points + "' holds no point");
    } else {
      std::vector<cv::Point2f> c;
      cv::goodFeaturesToTrack(L, c, detect, 0.01, 10);
      if (!c.empty()) cv::cornerSubPix(L, c, {5, 5}, {-1, -1}, {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01});
      for (auto& q : c) pts.emplace_back(q.x, q.y);
      std::cerr << "detected " << pts.size() << " corners\n";
    }
    std::ofstream out(csv);
    if (!out) throw std::runtime_error("cannot write '" + csv + "'");
    out << "ul,vl,ur,vr,d_l,d_r,cost,score,accepted,X,Y,Z\n" << std::setprecision(10);
    int accepted = 0;
    std::vector<double> dl, dr;
    for (const auto& q : pts) {
      vision::PointMatch r = m.match_window(L, R, q, p);
      out << q.x << ',' << q.y << ',' << r.right.x << ',' << r.right.y << ',' << r.d_l << ',' << r.d_r << ',' << r.cost << ','
          << r.score << ',' << (r.accepted ? 1 : 0) << ',' << r.X.x << ',' << r.X.y << ',' << r.X.z << '\n';
      if (r.accepted) {
        ++accepted;
        dl.push_back(r.d_l);
        dr.push_back(r.d_r);
      }
    }
    std::cout << pts.size() << " points, " << accepted << " accepted (t = " << threshold << " px), median d_l "
              << quantile(dl, 0.5) << " px, median d_r " << quantile(dr, 0.5) << " px; wrote " << csv << "\n";
    return 0;
  });
}

namespace {

std::vector<std::string> glob_files(const std::string& pattern) {
  // a '*' or '?' in the file name part; the folder is literal
  fs::path p(pattern);
  fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::string name = p.filename().string();
  std::vector<std::string> out;
  if (!fs::is_directory(dir)) return out;
  std::function<bool(const char*, const char*)> match = [&](const char* pat, const char* s) -> bool {
    if (!*pat) return !*s;
    if (*pat == '*') return match(pat + 1, s) || (*s && match(pat, s + 1));
    if (*pat == '?') return *s && match(pat + 1, s + 1);
    return *pat == *s && match(pat + 1, s + 1);
  };
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && match(name.c_str(), e.path().filename().string().c_str())) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

// Pairs from an OpenCV <imagelist> (left, right alternating, as stereo_calib.xml) or a text
// file with 'left right' per line; relative names are taken next to the list.
std::vector<std::pair<std::string, std::string>> read_list(const std::string& file) {
  std::vector<std::pair<std::string, std::string>> pairs;
  fs::path base = fs::path(file).parent_path();
  auto full = [&](const std::string& n) { return fs::path(n).is_absolute() ? n : (base / n).string(); };
  std::string ext = fs::path(file).extension().string();
  if (ext == ".xml" || ext == ".yml" || ext == ".yaml") {
    cv::FileStorage fs(file, cv::FileStorage::READ);
    if (!fs.isOpened()) throw std::runtime_error("cannot read image list '" + file + "'");
    cv::FileNode n = fs.getFirstTopLevelNode();
    if (n.type() != cv::FileNode::SEQ) throw std::runtime_error(file + ": expected a sequence of file names (<imagelist>)");
    std::vector<std::string> names;
    for (auto it = n.begin(); it != n.end(); ++it) names.push_back(std::string(*it));
    if (names.size() % 2) throw std::runtime_error(file + ": an odd number of images; expected left, right pairs");
    for (size_t i = 0; i < names.size(); i += 2) pairs.emplace_back(full(names[i]), full(names[i + 1]));
  } else {
    std::ifstream in(file);
    if (!in) throw std::runtime_error("cannot read image list '" + file + "'");
    std::string line;
    for (int k = 1; std::getline(in, line); ++k) {
      if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
      std::istringstream ss(line);
      std::string a, b;
      if (!(ss >> a >> b)) throw std::runtime_error(file + ":" + std::to_string(k) + ": expected 'left right' image names");
      pairs.emplace_back(full(a), full(b));
    }
  }
  return pairs;
}

}  // namespace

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
  po::variables_map vm;
  if (!parse_args(argc, argv, opts, nullptr, nullptr, vm, cmd)) return 2;
  if (vm.count("help")) {
    std::cout << "Usage: " << cmd << " (--list FILE | --left GLOB --right GLOB) [--board 9x6] [--square 0.025] --out FILE\n"
              << "Stereo calibration from chessboard pairs. Prints progress per pair, names rejected pairs with the\n"
              << "reason, writes M1 D1 M2 D2 R T E F, and reports the RMS reprojection error and the symmetric\n"
              << "epipolar distances of all corners (d_l, d_r of eq. 12 and C = d_l^2 + d_r^2).\n\n"
              << opts;
    return 0;
  }
  cv::Size board;
  {
    int a = 0, b = 0;
    char x = 0;
    std::istringstream ss(board_text);
    if (!(ss >> a >> x >> b) || x != 'x' || a < 2 || b < 2) {
      std::cerr << cmd << ": --board must look like 9x6 (inner corners), got '" << board_text << "'\n";
      return 2;
    }
    board = cv::Size(a, b);
  }
  if (!(square > 0)) {
    std::cerr << cmd << ": --square must be > 0\n";
    return 2;
  }
  if (list.empty() == (left_glob.empty() || right_glob.empty()) || out.empty()) {
    std::cerr << cmd << ": give --list FILE or both --left GLOB and --right GLOB, and --out FILE\n";
    return 2;
  }
  return guarded(cmd, [&] {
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
    std::vector<std::vector<cv::Point2f>> pl, pr;
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<cv::Point3f> corners3;
    for (int j = 0; j < board.height; ++j)
      for (int i = 0; i < board.width; ++i) corners3.emplace_back(float(i * square), float(j * square), 0.f);
    cv::Size size;
    int rejected = 0;
    for (size_t k = 0; k < pairs.size(); ++k) {
      std::cerr << "pair " << k + 1 << "/" << pairs.size() << " " << fs::path(pairs[k].first).filename().string() << " "
                << fs::path(pairs[k].second).filename().string() << ": ";
      std::string why;
      std::vector<cv::Point2f> c[2];
      for (int s = 0; s < 2 && why.empty(); ++s) {
        const std::string& f = s ? pairs[k].second : pairs[k].first;
        cv::Mat img;
        if (!fs::exists(f)) why = std::string(s ? "right" : "left") + " image does not exist";
        else if ((img = cv::imread(f, cv::IMREAD_GRAYSCALE)).empty()) why = std::string(s ? "right" : "left") + " image unreadable";
        else if (!size.empty() && img.size() != size) why = "image size differs from the first pair's";
        else if (!cv::findChessboardCorners(img, board, c[s], cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
          why = std::string(s ? "right" : "left") + ": no " + board_text + " chessboard found";
        else {
          cv::cornerSubPix(img, c[s], {11, 11}, {-1, -1}, {cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01});
          if (size.empty()) size = img.size();
        }
      }
      if (!why.empty()) {
        std::cerr << "rejected (" << why << ")\n";
        ++rejected;
        continue;
      }
      std::cerr << "ok, " << c[0].size() << " corners each\n";
      pl.push_back(c[0]);
      pr.push_back(c[1]);
      obj.push_back(corners3);
    }
    if (pl.size() < 3) throw std::runtime_error("only " + std::to_string(pl.size()) + " usable pairs; need at least 3");
    std::cerr << "calibrating each camera ...\n";
    cv::Mat M1, D1, M2, D2, R, T, E, F;
    std::vector<cv::Mat> rv, tv;
    double rms1 = cv::calibrateCamera(obj, pl, size, M1, D1, rv, tv);
    double rms2 = cv::calibrateCamera(obj, pr, size, M2, D2, rv, tv);
    std::cerr << "  left RMS " << rms1 << " px, right RMS " << rms2 << " px\ncalibrating the pair ...\n";
    double rms = cv::stereoCalibrate(obj, pl, pr, M1, D1, M2, D2, size, R, T, E, F, cv::CALIB_USE_INTRINSIC_GUESS,
                                     {cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6});
    vision::StereoRig rig;
    rig.image_size = size;
    rig.M1 = cv::Matx33d(M1);
    rig.M2 = cv::Matx33d(M2);
    rig.D1 = D1.reshape(1, 1).clone();
    rig.D2 = D2.reshape(1, 1).clone();
    rig.R = cv::Matx33d(R);
    rig.T = cv::Vec3d(T.at<double>(0), T.at<double>(1), T.at<double>(2));
    rig.derive();  // F from eqs. 6-8
    rig.save(out);
    // F of eqs. 6-8 against stereoCalibrate's own F (both scaled to unit norm, same sign)
    cv::Matx33d Fcv(F);
    Fcv *= 1.0 / cv::norm(Fcv);
    if (Fcv(2, 2) < 0) Fcv *= -1.0;
    const double f_diff = cv::norm(Fcv - rig.F, cv::NORM_INF);
    // epipolar distances of all corners, on undistorted points (eq. 12, 13)
    std::vector<double> dl, dr, cost, sum;
    int over = 0;
    for (size_t k = 0; k < pl.size(); ++k)
      for (size_t i = 0; i < pl[k].size(); ++i) {
        cv::Point2d ul = rig.undistort_left(pl[k][i]), ur = rig.undistort_right(pr[k][i]);
        double a = vision::line_distance(rig.line_in_left(ur), ul), b = vision::line_distance(rig.line_in_right(ul), ur);
        dl.push_back(a);
        dr.push_back(b);
        cost.push_back(a * a + b * b);
        sum.push_back(a + b);
        over += (a > threshold || b > threshold);
      }
    auto mean = [](const std::vector<double>& v) {
      double s = 0;
      for (double x : v) s += x;
      return s / double(v.size());
    };
    std::cout << std::fixed << std::setprecision(4);
    std::cout << "pairs used " << pl.size() << ", rejected " << rejected << "; image size " << size.width << "x" << size.height
              << "\nRMS reprojection error " << rms << " px\n"
              << "average epipolar error (mean of d_l + d_r) " << mean(sum) << " px over " << sum.size() << " corners\n";
    std::cout << "            mean    median       p95       max\n";
    auto row = [&](const char* n, const std::vector<double>& v) {
      std::cout << std::setw(6) << n << std::setw(10) << mean(v) << std::setw(10) << quantile(v, 0.5) << std::setw(10)
                << quantile(v, 0.95) << std::setw(10) << *std::max_element(v.begin(), v.end()) << "\n";
    };
    row("d_l", dl);
    row("d_r", dr);
    row("C", cost);
    std::cout << over << " corners with d_l or d_r above " << threshold << " px\n";
    std::cout << std::scientific << std::setprecision(2) << "F (eqs. 6-8) vs stereoCalibrate's F: largest difference "
              << f_diff << " (unit-norm matrices)\nwrote " << out << "\n";
    return 0;
  });
}

}  // namespace mca::tool
