// `mca calibrate` on the chessboard pairs that Debian's opencv-doc ships, against the
// figures of OpenCV's own stereo_calib sample on the same data, and `mca stereo-match`.
#include <gtest/gtest.h>

#include "cli_support.h"
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace fs = std::filesystem;

namespace {
using mca::test::run;
double number_after(const std::string& text, const std::string& label) {
  size_t i = text.find(label);
  if (i == std::string::npos) return -1;
  return std::stod(text.substr(i + label.size()));
}
const std::string kMca = MCA_TOOL;
const std::string kData = "/usr/share/doc/opencv-doc/examples/data";
struct Tmp {
  fs::path dir = fs::temp_directory_path() / ("mca_vcli_" + std::to_string(getpid()));
  Tmp() { fs::create_directories(dir); }
  ~Tmp() { fs::remove_all(dir); }
};
}  // namespace

TEST(Calibrate, OpenCVChessboardPairsMatchOrBeatTheStereoCalibSample) {
  ASSERT_TRUE(fs::exists(kData + "/stereo_calib.xml")) << "opencv-doc is not installed (tools/setup.sh installs it)";
  Tmp t;
  auto r = run(kMca + " calibrate --list " + kData + "/stereo_calib.xml --board 9x6 --square 0.025 --out " + (t.dir / "c.yml").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("pair 13/13 left14.jpg right14.jpg: ok"), std::string::npos) << r.out;
  double rms = number_after(r.out, "RMS reprojection error ");
  double epi = number_after(r.out, "average epipolar error (mean of d_l + d_r) ");
  std::cout << "[ figures  ] RMS " << rms << " px (stereo_calib sample: 0.634), average epipolar error " << epi
            << " px (sample: 0.445)\n";
  EXPECT_GT(rms, 0.0);
  EXPECT_LE(rms, 0.634);
  EXPECT_GT(epi, 0.0);
  EXPECT_LE(epi, 0.445);
  EXPECT_NE(r.out.find("pairs used 13, rejected 0"), std::string::npos);
  double fdiff = number_after(r.out, "F (eqs. 6-8) vs stereoCalibrate's F: largest difference ");
  EXPECT_GE(fdiff, 0.0);
  EXPECT_LT(fdiff, 1e-9) << "our F from the calibration equals OpenCV's";
  for (const char* row : {"   d_l", "   d_r", "     C"}) EXPECT_NE(r.out.find(row), std::string::npos) << row;
  // the written file loads as a rig with a 9 cm-class baseline? (these pairs: about 3.3 squares)
  std::ifstream f(t.dir / "c.yml");
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  for (const char* key : {"M1:", "D1:", "M2:", "D2:", "R:", "T:", "F:", "image_width: 640"}) EXPECT_NE(text.find(key), std::string::npos) << key;
}

TEST(Calibrate, GlobsRejectedPairsAndErrors) {
  Tmp t;
  // two globs, with one pair whose right image is not a chessboard
  fs::create_directories(t.dir / "l");
  fs::create_directories(t.dir / "r");
  for (int i : {1, 2, 3, 4, 6}) {
    char n[32];
    std::snprintf(n, sizeof n, "%02d.jpg", i);
    fs::copy(kData + "/left" + std::string(n), t.dir / "l" / n);
    fs::copy(kData + "/right" + std::string(n), t.dir / "r" / n);
  }
  fs::copy(kData + "/Blender_Suzanne1.jpg", t.dir / "r" / "03.jpg", fs::copy_options::overwrite_existing);
  auto r = run(kMca + " calibrate --left '" + (t.dir / "l" / "*.jpg").string() + "' --right '" + (t.dir / "r" / "*.jpg").string() +
               "' --out " + (t.dir / "c.yml").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("pair 3/5 03.jpg 03.jpg: rejected (right: no 9x6 chessboard found)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pairs used 4, rejected 1"), std::string::npos) << r.out;
  EXPECT_EQ(run(kMca + " calibrate --list /nonexistent.xml --out /tmp/x.yml").code, 1);
  EXPECT_EQ(run(kMca + " calibrate --list x.xml --board 9by6 --out /tmp/x.yml").code, 2);
  EXPECT_EQ(run(kMca + " calibrate --board 9x6").code, 2);
  EXPECT_EQ(run(kMca + " calibrate --help").code, 0);
}

TEST(StereoMatchCli, CsvRowPerPointInInputOrder) {
  Tmp t;
  ASSERT_EQ(run(kMca + " render-scene config/scenes/two_objects.yaml --noise 0 --out " + (t.dir / "p").string()).code, 0);
  std::ofstream pts(t.dir / "pts.txt");
  pts << "# u v\n300 300\n350, 320\n100 100\n1 1\n420 260\n";
  pts.close();
  std::string base = kMca + " stereo-match --calib config/calib/sim_rig.yaml --left " + (t.dir / "p" / "left_01.png").string() +
                     " --right " + (t.dir / "p" / "right_01.png").string();
  auto r = run(base + " --points " + (t.dir / "pts.txt").string() + " --csv " + (t.dir / "m.csv").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("5 points, 4 accepted"), std::string::npos) << r.out;
  std::ifstream in(t.dir / "m.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "ul,vl,ur,vr,d_l,d_r,cost,score,accepted,X,Y,Z,reason");
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    std::vector<double> v(12);
    for (auto& x : v) ss >> x;
    rows.push_back(v);
  }
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[1][0], 350);
  EXPECT_EQ(rows[1][1], 320);
  EXPECT_EQ(rows[3][8], 0) << "(1, 1) has no room for the 7x7 window: rejected, row kept";
  {
    std::ifstream again(t.dir / "m.csv");
    std::vector<std::string> reasons;
    for (std::string l; std::getline(again, l);) reasons.push_back(l.substr(l.rfind(',') + 1));
    ASSERT_EQ(reasons.size(), 6u);
    EXPECT_EQ(reasons[4], "outside image") << "the reason of row (1, 1)";
    for (int i : {1, 2, 3, 5}) EXPECT_EQ(reasons[size_t(i)], "ok") << i;
  }
  EXPECT_NE(r.out.find("rejected 1: 0 behind, 0 outside range, 0 no texture, 0 ambiguous, 0 left-right, 0 low score, 0 deviation above t, 1 outside image"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("accepted: disparity "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(searched 0.2 .. 10 m)"), std::string::npos) << "the default depth range\n" << r.out;
  for (int i : {0, 1, 2, 4}) {
    EXPECT_EQ(rows[size_t(i)][8], 1) << i;
    EXPECT_GT(rows[size_t(i)][11], 0.4) << "depth in metres";
    EXPECT_LT(rows[size_t(i)][11], 1.2);
    EXPECT_LT(rows[size_t(i)][5], 1e-6) << "window mode: G_r on L_r";
  }
  auto d = run(base + " --detect 40 --depth-range 0.5:1.0 --csv " + (t.dir / "d.csv").string());
  EXPECT_EQ(d.code, 0) << d.out;
  std::smatch sm;
  ASSERT_TRUE(std::regex_search(d.out, sm, std::regex("detected ([0-9]+) corners"))) << d.out;
  int detected = std::stoi(sm[1]);
  EXPECT_GT(detected, 10);
  EXPECT_LE(detected, 40) << "at most the N strongest";
  // errors
  std::ofstream(t.dir / "bad.txt") << "1 2\n3 x\n";
  auto e = run(base + " --points " + (t.dir / "bad.txt").string() + " --csv " + (t.dir / "e.csv").string());
  EXPECT_EQ(e.code, 1);
  EXPECT_NE(e.out.find((t.dir / "bad.txt").string() + ":2: expected 'u v'"), std::string::npos) << e.out;
  EXPECT_EQ(run(base + " --points x --detect 3 --csv y").code, 2);
  EXPECT_EQ(run(base + " --detect 3 --depth-range 2:1 --csv y").code, 2);
  for (const char* bad : {"--uniqueness -0.1", "--uniqueness nan", "--min-texture 300", "--lr-tolerance inf", "--band 6", "--band -1"}) {
    auto b = run(base + " --detect 3 --csv y " + bad);
    EXPECT_EQ(b.code, 2) << bad;
    EXPECT_NE(b.out.find(std::string("mca stereo-match: --") + (bad + 2)), std::string::npos) << bad << ": " << b.out;
  }
  auto m = run(kMca + " stereo-match --calib config/calib/sim_rig.yaml --left /nonexistent.png --right x --detect 3 --csv y");
  EXPECT_EQ(m.code, 1);
  EXPECT_NE(m.out.find("image '/nonexistent.png' does not exist"), std::string::npos) << m.out;
}
