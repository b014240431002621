// `mca stereo-match` on real, unrectified image pairs: the 13 chessboard pairs of Debian's
// opencv-doc, with the calibration `mca calibrate` makes from them. Chessboards are the
// hardest case for window matching (the pattern repeats along the epipolar line every two
// squares). Ground truth is independent of the matcher: findChessboardCorners + cornerSubPix
// in both images, never the matcher's output. Every left corner is matched (--points): the
// target is 99 % of the accepted matches within 1 px of the right image's corner at 90 %
// coverage.
// A reference corner can itself be wrong: on the board's outer columns some right images
// show a split edge, and cornerSubPix lands on one side of it. So each right corner is
// checked against its own image: the board (9 x 6 squares of 25 mm, a plane) is fitted to
// the right image's 54 corners (solvePnP with the right camera's calibration), and a corner
// more than 1 px from where that fit puts it cannot judge a match to 1 px. The target is
// judged on the other corners; all corners are still counted, to a floor of 98.5 %. The
// 500 strongest corners of each whole left image (--detect) give no accepted match behind
// either camera or outside the depth range.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <sstream>

#include "cli_support.h"

namespace fs = std::filesystem;
using mca::test::run;

namespace {

const std::string kMca = MCA_TOOL;
const std::string kData = "/usr/share/doc/opencv-doc/examples/data";
const int kPairs[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14};

struct Row {
  double ul, vl, ur, vr, score, X, Y, Z;
  bool accepted;
  std::string reason;
};

// The CSV of `mca stereo-match`: header, then ul,vl,ur,vr,d_l,d_r,cost,score,accepted,X,Y,Z,reason.
std::vector<Row> read_csv(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "ul,vl,ur,vr,d_l,d_r,cost,score,accepted,X,Y,Z,reason") << path;
  std::vector<Row> rows;
  for (int n = 2; std::getline(in, line); ++n) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    if (f.size() != 13) {
      ADD_FAILURE() << path << ":" << n << ": expected 13 columns, got '" << line << "'";
      continue;
    }
    Row r;
    r.ul = std::stod(f[0]), r.vl = std::stod(f[1]), r.ur = std::stod(f[2]), r.vr = std::stod(f[3]);
    r.score = std::stod(f[7]);
    r.accepted = f[8] == "1";
    r.X = std::stod(f[9]), r.Y = std::stod(f[10]), r.Z = std::stod(f[11]);
    r.reason = f[12];
    rows.push_back(r);
  }
  return rows;
}

std::vector<cv::Point2f> board_corners(const std::string& file) {
  cv::Mat img = cv::imread(file, cv::IMREAD_GRAYSCALE);
  std::vector<cv::Point2f> c;
  if (img.empty() || !cv::findChessboardCorners(img, {9, 6}, c, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return {};
  cv::cornerSubPix(img, c, {11, 11}, {-1, -1}, {cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01});
  return c;
}

// The per-reason counts of the summary line "rejected N: a behind, b outside range, ...".
std::map<std::string, int> summary_counts(const std::string& out) {
  std::map<std::string, int> m;
  std::smatch sm;
  if (!std::regex_search(out, sm, std::regex("rejected [0-9]+:([^\n]*)"))) return m;
  std::string list = sm[1];
  std::regex item(" ([0-9]+) ([a-z -]+)(,|$)");
  for (auto it = std::sregex_iterator(list.begin(), list.end(), item); it != std::sregex_iterator(); ++it)
    m[(*it)[2]] = std::stoi((*it)[1]);
  return m;
}

class RealPairs : public ::testing::Test {
 protected:
  static fs::path dir;
  static cv::Matx33d R;
  static cv::Vec3d T;
  static cv::Mat M2, D2;
  static void SetUpTestSuite() {
    dir = fs::temp_directory_path() / ("mca_real_" + std::to_string(getpid()));
    fs::create_directories(dir);
    auto r = run(kMca + " calibrate --list " + kData + "/stereo_calib.xml --board 9x6 --square 0.025 --out " + (dir / "c.yml").string());
    ASSERT_EQ(r.code, 0) << r.out;
    cv::FileStorage fs((dir / "c.yml").string(), cv::FileStorage::READ);
    cv::Mat Rm, Tm;
    fs["R"] >> Rm;
    fs["T"] >> Tm;
    fs["M2"] >> M2;
    fs["D2"] >> D2;
    ASSERT_FALSE(Rm.empty() || Tm.empty() || M2.empty() || D2.empty());
    R = cv::Matx33d(Rm);
    T = cv::Vec3d(Tm.reshape(1, 3));
  }
  static void TearDownTestSuite() { fs::remove_all(dir); }
  std::string match(int k, const std::string& what, const fs::path& csv, const std::string& extra = "") {
    char n[8];
    std::snprintf(n, sizeof n, "%02d", k);
    auto r = run(kMca + " stereo-match --calib " + (dir / "c.yml").string() + " --left " + kData + "/left" + n + ".jpg --right " +
                 kData + "/right" + n + ".jpg " + what + " --csv " + csv.string() + " " + extra);
    EXPECT_EQ(r.code, 0) << r.out;
    return r.out;
  }
};
fs::path RealPairs::dir;
cv::Matx33d RealPairs::R;
cv::Vec3d RealPairs::T;
cv::Mat RealPairs::M2, RealPairs::D2;

// How far each of the 54 corners c of one image lies from where the board fitted to all of
// them (a rigid plane, camera matrix M and distortion D) puts it, px.
std::vector<double> board_residuals(const std::vector<cv::Point2f>& c, const cv::Mat& M, const cv::Mat& D) {
  std::vector<cv::Point3f> board;
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 9; ++i) board.emplace_back(0.025f * float(i), 0.025f * float(j), 0.0f);
  cv::Mat rvec, tvec;
  std::vector<double> r;
  if (!cv::solvePnP(board, c, M, D, rvec, tvec)) return r;
  std::vector<cv::Point2f> fit;
  cv::projectPoints(board, rvec, tvec, M, D, fit);
  for (size_t i = 0; i < c.size(); ++i) r.push_back(cv::norm(c[i] - fit[i]));
  return r;
}

// Accepted matches against a set of reference corners.
struct Tally {
  int corners = 0, accepted = 0, within = 0;
  double worst = 0;
  double precision() const { return accepted ? double(within) / accepted : 0; }
  double coverage() const { return corners ? double(accepted) / corners : 0; }
  void add(bool was_accepted, double error) {
    ++corners;
    if (!was_accepted) return;
    ++accepted;
    within += error <= 1.0;
    worst = std::max(worst, error);
  }
};

}  // namespace

TEST_F(RealPairs, ChessboardCornersMatchTheRightImagesCorners) {
  ASSERT_TRUE(fs::exists(kData + "/left01.jpg")) << "opencv-doc is not installed (tools/setup.sh installs it)";
  constexpr double kSelfConsistent = 1.0;  // px: the largest residual of a reference corner
  Tally all, trusted;
  std::map<std::string, int> reasons;
  std::ostringstream wrong;  // the accepted matches more than 1 px off, for the failure message
  for (int k : kPairs) {
    char n[8];
    std::snprintf(n, sizeof n, "%02d", k);
    auto lc = board_corners(kData + "/left" + n + ".jpg"), rc = board_corners(kData + "/right" + n + ".jpg");
    ASSERT_EQ(lc.size(), 54u) << "left" << n;
    ASSERT_EQ(rc.size(), 54u) << "right" << n;
    const std::vector<double> residual = board_residuals(rc, M2, D2);
    ASSERT_EQ(residual.size(), 54u) << "right" << n << ": no board pose";
    const fs::path pts = dir / ("corners" + std::string(n) + ".txt"), csv = dir / ("corners" + std::string(n) + ".csv");
    {
      std::ofstream f(pts);
      f.precision(10);
      for (auto& p : lc) f << p.x << " " << p.y << "\n";
    }
    std::string out = match(k, "--points " + pts.string(), csv);
    auto rows = read_csv(csv);
    ASSERT_EQ(rows.size(), lc.size()) << out;
    std::map<std::string, int> here;
    int acc_here = 0;
    for (size_t i = 0; i < rows.size(); ++i) {
      ++here[rows[i].reason];
      EXPECT_EQ(rows[i].accepted, rows[i].reason == "ok") << "pair " << n << " corner " << i;
      acc_here += rows[i].accepted;
      const double e = std::hypot(rows[i].ur - rc[i].x, rows[i].vr - rc[i].y);
      all.add(rows[i].accepted, e);
      if (residual[i] <= kSelfConsistent) trusted.add(rows[i].accepted, e);
      if (rows[i].accepted && e > 1.0)
        wrong << "  pair " << n << " corner " << i << " (" << rows[i].ul << ", " << rows[i].vl << "): matched (" << rows[i].ur << ", "
              << rows[i].vr << "), right corner (" << rc[i].x << ", " << rc[i].y << "), " << e << " px off, NCC " << rows[i].score
              << ", Z " << rows[i].Z << " m; the corner is " << residual[i] << " px from its board fit\n";
    }
    // the summary agrees with the rows
    auto sum = summary_counts(out);
    EXPECT_EQ(sum.size(), 8u) << "every reason in the summary\n" << out;
    for (const auto& [reason, count] : sum) {
      EXPECT_EQ(count, here.count(reason) ? here[reason] : 0) << "pair " << n << ", " << reason << "\n" << out;
    }
    EXPECT_NE(out.find(std::to_string(rows.size()) + " points, " + std::to_string(acc_here) + " accepted"), std::string::npos) << out;
    for (const auto& [reason, count] : here) reasons[reason] += count;
  }
  std::cout << "[ figures  ] chessboard corners of 13 real pairs: " << all.corners << " corners, " << all.accepted << " accepted ("
            << 100 * all.coverage() << " %), " << all.within << " of them within 1 px of the right corner (" << 100 * all.precision()
            << " %), worst " << all.worst << " px; by reason:";
  for (const auto& [reason, count] : reasons) std::cout << " " << reason << " " << count << ";";
  std::cout << "\n[ figures  ] the " << trusted.corners << " corners within " << kSelfConsistent
            << " px of their right image's board fit: " << trusted.accepted << " accepted (" << 100 * trusted.coverage() << " %), "
            << trusted.within << " within 1 px (" << 100 * trusted.precision() << " %), worst " << trusted.worst << " px";
  std::cout << "\n[ figures  ] accepted matches more than 1 px from the right corner:\n" << wrong.str();
  RecordProperty("precision", std::to_string(trusted.precision()));
  RecordProperty("coverage", std::to_string(trusted.coverage()));
  RecordProperty("precision_all_corners", std::to_string(all.precision()));
  constexpr double kTargetPrecision = 0.99, kPrecisionFloor = 0.985, kCoverage = 0.90;
  // the check of the references takes out only the few corners it is for (23 of 702 here)
  EXPECT_GE(trusted.corners, all.corners * 95 / 100) << trusted.corners << " of " << all.corners << " reference corners self-consistent";
  EXPECT_GE(trusted.precision(), kTargetPrecision) << "accepted matches more than 1 px from the right corner:\n" << wrong.str();
  EXPECT_GE(trusted.coverage(), kCoverage);
  EXPECT_GE(all.precision(), kPrecisionFloor) << "accepted matches more than 1 px from the right corner:\n" << wrong.str();
  EXPECT_GE(all.coverage(), kCoverage);
  // a match several pixels off is another corner (two squares away along L_r), not a corner
  // placed differently: the affine alignment tells them apart (41 px off without it)
  EXPECT_LT(all.worst, 5.0) << "an accepted match on another corner:\n" << wrong.str();
}

TEST_F(RealPairs, DetectedCornersAreNeverBehindTheCamerasOrOutsideTheRange) {
  int points = 0, accepted = 0;
  std::map<std::string, int> reasons;
  double zlo = 1e9, zhi = -1e9;
  for (const char* range : {"0.2:10", "0.3:0.6"}) {
    const double zmin = std::stod(range), zmax = std::stod(std::strchr(range, ':') + 1);
    for (int k : kPairs) {
      const fs::path csv = dir / ("detect" + std::to_string(k) + ".csv");
      std::string out = match(k, "--detect 500", csv, std::string("--depth-range ") + range);
      auto rows = read_csv(csv);
      EXPECT_GE(rows.size(), 300u) << out;
      for (const Row& r : rows) {
        if (std::string(range) == "0.2:10") ++reasons[r.reason];
        if (!r.accepted) continue;
        ++accepted;
        const cv::Vec3d right = R * cv::Vec3d(r.X, r.Y, r.Z) + T;
        EXPECT_GT(r.Z, 0) << "behind the left camera: " << r.ul << ", " << r.vl << " pair " << k;
        EXPECT_GT(right[2], 0) << "behind the right camera: " << r.ul << ", " << r.vl << " pair " << k;
        EXPECT_GE(r.Z, zmin) << r.ul << ", " << r.vl << " pair " << k << " range " << range;
        EXPECT_LE(r.Z, zmax) << r.ul << ", " << r.vl << " pair " << k << " range " << range;
        zlo = std::min(zlo, r.Z), zhi = std::max(zhi, r.Z);
      }
      points += int(rows.size());
    }
    std::cout << "[ figures  ] --detect 500 on 13 real pairs, --depth-range " << range << ": " << points << " points, "
              << accepted << " accepted, Z " << zlo << " .. " << zhi << " m";
    if (std::string(range) == "0.2:10") {
      std::cout << "; by reason:";
      for (const auto& [reason, count] : reasons) std::cout << " " << reason << " " << count << ";";
    }
    std::cout << "\n";
    EXPECT_GT(accepted, points / 10) << range;
    points = accepted = 0;
    zlo = 1e9, zhi = -1e9;
  }
}
