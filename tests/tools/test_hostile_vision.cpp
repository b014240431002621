// A hostile command-line campaign against `mca render-scene`, `mca stereo-match` and
// `mca calibrate`: bad numbers, huge sizes, missing, wrong-type and endless files
// (FIFOs without a writer, /dev/zero, directories), degenerate calibrations and mismatched
// images. Every invocation runs under `ulimit -v` and a timeout and must end with exit code
// 1 (error) or 2 (usage) and a clear message: no crash, no hang, no runaway memory
// (over 90 invocations).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <vector>

#include "cli_support.h"

namespace fs = std::filesystem;

namespace {
const std::string kMca = MCA_TOOL;
constexpr int kMemoryKb = 1536 * 1024;  // address space of each child
constexpr int kTimeoutS = 20 * mca::test::kSlowdown;

struct Case {
  std::string args;      // after "mca"
  std::string expected;  // in the output
};

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

std::string mat(int r, int c, const std::string& data) {
  return "!!opencv-matrix\n   rows: " + std::to_string(r) + "\n   cols: " + std::to_string(c) + "\n   dt: d\n   data: [" + data + "]\n";
}
std::string rig(const std::string& m1, const std::string& d1, const std::string& r, const std::string& t,
                const std::string& size = "image_width: 640\nimage_height: 480\n") {
  return "%YAML:1.0\n---\n" + size + "M1: " + mat(3, 3, m1) + "D1: " + mat(1, 5, d1) + "M2: " + mat(3, 3, "800, 0, 319.5, 0, 800, 239.5, 0, 0, 1") +
         "D2: " + mat(1, 5, "0, 0, 0, 0, 0") + "R: " + mat(3, 3, r) + "T: " + mat(3, 1, t);
}
const std::string kK = "800, 0, 319.5, 0, 800, 239.5, 0, 0, 1", kD = "0, 0, 0, 0, 0", kR = "1, 0, 0, 0, 1, 0, 0, 0, 1",
                  kT = "-0.09, 0, 0";

void write_png_header(const fs::path& path, uint32_t w, uint32_t h) {
  const unsigned char b[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R',
                             uint8_t(w >> 24), uint8_t(w >> 16), uint8_t(w >> 8), uint8_t(w),
                             uint8_t(h >> 24), uint8_t(h >> 16), uint8_t(h >> 8), uint8_t(h), 8, 0, 0, 0, 0, 0, 0, 0, 0};
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b), sizeof b);
}

class HostileVisionCli : public testing::Test {
 protected:
  static fs::path dir;
  static void SetUpTestSuite() {
    dir = fs::temp_directory_path() / ("mca_hostile_" + std::to_string(getpid()));
    fs::create_directories(dir);
    const std::string scene = "objects:\n  - {polygon: [[-0.03, -0.03], [0.03, -0.03], [0.03, 0.03], [-0.03, 0.03]], height: 0.02, texture: 0.3}\n";
    std::ofstream(dir / "scene.yaml") << "supersampling: 1\n" << scene;
    std::ofstream(dir / "small.yaml") << "head: {width: 320, height: 240}\nsupersampling: 1\n" << scene;
    auto r = mca::test::run(kMca + " render-scene " + q(dir / "scene.yaml") + " --out " + q(dir / "p") + " --write-rig " + q(dir / "rig.yml"));
    ASSERT_EQ(r.code, 0) << r.out;
    r = mca::test::run(kMca + " render-scene " + q(dir / "small.yaml") + " --out " + q(dir / "small"));
    ASSERT_EQ(r.code, 0) << r.out;
    for (const char* f : {"fifo", "fifo.png", "fifo.yml", "fifo.txt", "fifo.csv", "g/left_fifo.png", "g/right_fifo.png"}) {
      fs::create_directories((dir / f).parent_path());
      ASSERT_EQ(mkfifo((dir / f).c_str(), 0600), 0) << f;
    }
    write_png_header(dir / "huge.png", 20000, 20000);
    write_png_header(dir / "wide.png", 46341, 46341);
    std::ofstream(dir / "garbage.png") << "this is not an image";
    std::ofstream(dir / "garbage.yml") << "%YAML:1.0\n---\nM1: [broken\n\x01\x02";
    std::ofstream(dir / "calib_big_f.yml") << rig("1e300, 0, 319.5, 0, 1e300, 239.5, 0, 0, 1", kD, kR, kT);
    std::ofstream(dir / "calib_tiny_f.yml") << rig("1e-300, 0, 319.5, 0, 1e-300, 239.5, 0, 0, 1", kD, kR, kT);
    std::ofstream(dir / "calib_big_d.yml") << rig(kK, "1e300, 0, 0, 0, 0", kR, kT);
    std::ofstream(dir / "calib_bad_r.yml") << rig(kK, kD, "2, 0, 0, 0, 1, 0, 0, 0, 1", kT);
    std::ofstream(dir / "calib_zero_t.yml") << rig(kK, kD, kR, "0, 0, 0");
    std::ofstream(dir / "calib_huge_t.yml") << rig(kK, kD, kR, "1e300, 0, 0");
    std::ofstream(dir / "calib_pp.yml") << rig("800, 0, 1e5, 0, 800, 239.5, 0, 0, 1", kD, kR, kT);
    std::ofstream(dir / "calib_320.yml") << rig("400, 0, 159.5, 0, 400, 119.5, 0, 0, 1", kD, kR, kT, "image_width: 320\nimage_height: 240\n");
    std::ofstream(dir / "calib_size.yml") << rig(kK, kD, kR, kT, "image_width: 46341\nimage_height: 46341\n");
    std::ofstream(dir / "calib_skew.yml") << rig("800, 0, 319.5, 0, 5, 239.5, 0, 0, 1", kD, kR, kT);
    std::ofstream(dir / "points_nan.txt") << "nan nan\n";
    std::ofstream(dir / "points_inf.txt") << "1e400 3\n";
    std::ofstream(dir / "list_fifo.txt") << "fifo.png fifo.png\nfifo.png fifo.png\nfifo.png fifo.png\n";
    std::ofstream(dir / "list_huge.txt") << "huge.png huge.png\nwide.png wide.png\nhuge.png wide.png\n";
    std::ofstream(dir / "list_dirs.txt") << "p p\np p\np p\n";
    std::ofstream(dir / "list_bad.xml") << "<?xml version=\"1.0\"?>\n<opencv_storage><imagelist>\n<a><b>";
    std::ofstream(dir / "list_odd.xml") << "<?xml version=\"1.0\"?>\n<opencv_storage><imagelist>a.png</imagelist></opencv_storage>\n";
    auto bad_scene = [&](const char* name, const std::string& text) { std::ofstream(dir / name) << text; };
    bad_scene("s_wide.yaml", "head: {width: 46341, height: 46341}\n" + scene);
    bad_scene("s_20k.yaml", "head: {width: 20000, height: 20000}\n" + scene);
    bad_scene("s_rays.yaml", "head: {width: 4096, height: 4096}\nsupersampling: 8\n" + scene);
    bad_scene("s_nan.yaml", "head: {focal_mm: .nan}\n" + scene);
    bad_scene("s_inf.yaml", "noise_sigma: .inf\n" + scene);
    bad_scene("s_big.yaml", "objects:\n  - {polygon: [[0, 0], [1e300, 0], [0, 0.05]], height: 0.02}\n");
    bad_scene("s_ss.yaml", "supersampling: 1e9\n" + scene);
    bad_scene("s_neg.yaml", "head: {width: -640, height: 480}\n" + scene);
    bad_scene("s_garbage.yaml", "\x01\x02: [\n");
    bad_scene("s_frac.yaml", "head: {width: 640.5, height: 480}\n" + scene);
    // a long name for a glob with many stars (backtracking matchers take exponential time)
    fs::create_directories(dir / "long");
    std::ofstream(dir / "long" / (std::string(80, 'a') + ".png")) << "x";
    fs::create_directories(dir / "blocked" / "left_01.png");  // a folder where a PNG goes
    std::ofstream(dir / "a_file") << "x";
  }
  static void TearDownTestSuite() { fs::remove_all(dir); }

  // Runs every case under the memory limit and the timeout; checks exit code and message.
  void campaign(const std::vector<Case>& cases) {
    for (const Case& c : cases) {
      const auto t0 = std::chrono::steady_clock::now();
      auto r = mca::test::run(mca::test::memory_limit(kMemoryKb) + "timeout -k 2 " + std::to_string(kTimeoutS) + " " + kMca + " " +
                              c.args + " < /dev/null");
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      EXPECT_TRUE(r.code == 1 || r.code == 2) << "mca " << c.args << "\nexit " << r.code << " after " << s << " s:\n" << r.out;
      EXPECT_NE(r.out.find(c.expected), std::string::npos) << "mca " << c.args << "\nexpected '" << c.expected << "' in:\n" << r.out;
      EXPECT_EQ(r.out.find("bad_alloc"), std::string::npos) << "mca " << c.args << ":\n" << r.out;
      EXPECT_LT(s, 10.0) << "mca " << c.args;
    }
  }
};
fs::path HostileVisionCli::dir;
}  // namespace

TEST_F(HostileVisionCli, RenderScene) {
  const std::string rs = "render-scene ";
  const std::string ok = q(dir / "scene.yaml") + " --out " + q(dir / "o");
  campaign({
      {rs, "give a scene file"},
      {rs + q(dir / "none.yaml") + " --out " + q(dir / "o"), "cannot read scene file"},
      {rs + q(dir) + " --out " + q(dir / "o"), "is a directory"},
      {rs + q(dir / "fifo") + " --out " + q(dir / "o"), "is a FIFO"},
      {rs + "/dev/zero --out " + q(dir / "o"), "is a device"},
      {rs + q(dir / "s_wide.yaml") + " --out " + q(dir / "o"), "width must be in [16, 4096]"},
      {rs + q(dir / "s_20k.yaml") + " --out " + q(dir / "o"), "width must be in [16, 4096]"},
      {rs + q(dir / "s_rays.yaml") + " --out " + q(dir / "o"), "M rays per image"},
      {rs + q(dir / "s_nan.yaml") + " --out " + q(dir / "o"), "focal_mm is not a number"},
      {rs + q(dir / "s_inf.yaml") + " --out " + q(dir / "o"), "noise_sigma is too large"},
      {rs + q(dir / "s_big.yaml") + " --out " + q(dir / "o"), "polygon is too large"},
      {rs + q(dir / "s_ss.yaml") + " --out " + q(dir / "o"), "supersampling must be in [1, 8]"},
      {rs + q(dir / "s_neg.yaml") + " --out " + q(dir / "o"), "width must be in [16, 4096]"},
      {rs + q(dir / "s_frac.yaml") + " --out " + q(dir / "o"), "whole pixels"},
      {rs + q(dir / "s_garbage.yaml") + " --out " + q(dir / "o"), "s_garbage.yaml"},
      {rs + ok + " --frames 0", "--frames must be in 1..10000"},
      {rs + ok + " --frames 1000000", "--frames must be in 1..10000"},
      {rs + ok + " --frames 99999999999", "frames"},
      {rs + ok + " --noise nan", "--noise nan is not a number"},
      {rs + ok + " --noise inf", "is too large"},
      {rs + ok + " --noise 1e300", "is too large"},
      {rs + ok + " --noise abc", "noise"},
      {rs + ok + " --rig " + q(dir / "none.yml"), "cannot read calibration file"},
      {rs + ok + " --rig " + q(dir / "calib_big_f.yml"), "outside the sane range"},
      {rs + ok + " --rig " + q(dir / "calib_320.yml"), "image size differs"},
      {rs + ok + " --rig " + q(dir / "fifo.yml"), "is a FIFO"},
      {rs + q(dir / "scene.yaml") + " --out " + q(dir / "a_file"), "cannot create the output folder"},
      {rs + q(dir / "scene.yaml") + " --out " + q(dir / "blocked"), "cannot write '" + (dir / "blocked" / "left_01.png").string() + "'"},
      {rs + q(dir / "scene.yaml") + " --write-rig " + q(dir / "fifo.yml"), "is a FIFO"},
      {rs + q(dir / "scene.yaml") + " --write-rig " + q(dir), "is a directory"},
  });
}

TEST_F(HostileVisionCli, StereoMatch) {
  const std::string sm = "stereo-match ";
  const std::string pair = " --left " + q(dir / "p" / "left_01.png") + " --right " + q(dir / "p" / "right_01.png");
  const std::string csv = " --csv " + q(dir / "m.csv");
  const std::string ok = "--calib " + q(dir / "rig.yml") + pair + " --detect 20" + csv;
  auto calib = [&](const std::string& f) { return sm + "--calib " + q(dir / f) + pair + " --detect 20" + csv; };
  campaign({
      {sm, "need --calib"},
      {sm + ok + " --threshold nan", "--threshold nan is not a number"},
      {sm + ok + " --threshold inf", "--threshold inf is too large"},
      {sm + ok + " --threshold 1e300", "is too large"},
      {sm + ok + " --threshold -1", "must be in [0, 10000]"},
      {sm + ok + " --threshold 2px", "threshold"},
      {sm + ok + " --min-score nan", "--min-score nan is not a number"},
      {sm + ok + " --min-score 5", "must be in [-1, 1]"},
      {sm + ok + " --window 1000001", "--window must be odd"},
      {sm + ok + " --window 4", "--window must be odd"},
      {sm + ok + " --window 99999999999", "window"},
      {sm + "--calib " + q(dir / "rig.yml") + pair + csv + " --detect 2000000000", "--detect 2000000000 is too large"},
      {sm + ok + " --depth-range nan:1", "--depth-range must be ZMIN:ZMAX"},
      {sm + ok + " --depth-range 0.4:inf", "--depth-range must be ZMIN:ZMAX"},
      {sm + ok + " --depth-range 1:0.4", "--depth-range must be ZMIN:ZMAX"},
      {sm + ok + " --depth-range 0.4x:1", "--depth-range must be ZMIN:ZMAX"},
      {sm + ok + " --depth-range 1e-300:1e300", "--depth-range must be ZMIN:ZMAX"},
      {calib("none.yml"), "cannot read calibration file"},
      {calib("fifo.yml"), "is a FIFO"},
      {sm + "--calib /dev/zero" + pair + " --detect 20" + csv, "is a device"},
      {sm + "--calib " + q(dir) + pair + " --detect 20" + csv, "is a directory"},
      {calib("garbage.yml"), "cannot parse calibration file"},
      {calib("calib_big_f.yml"), "'M1': focal lengths fx = 1e+300, fy = 1e+300 px are outside the sane range"},
      {calib("calib_tiny_f.yml"), "outside the sane range"},
      {calib("calib_big_d.yml"), "'D1': coefficient 1 = 1e+300 is outside the sane range"},
      {calib("calib_bad_r.yml"), "'R': not a rotation"},
      {calib("calib_zero_t.yml"), "'T': baseline is zero"},
      {calib("calib_huge_t.yml"), "'T': baseline inf is too large (at most 1e6)"},
      {calib("calib_pp.yml"), "is far outside the 640x480 image"},
      {calib("calib_size.yml"), "larger than the limit of 16384 px a side"},
      {calib("calib_skew.yml"), "ill-conditioned"},
      {calib("calib_320.yml"), "the images are 640x480 but the calibration is for 320x240 images"},
      {sm + "--calib " + q(dir / "rig.yml") + " --left " + q(dir / "fifo.png") + " --right " + q(dir / "p" / "right_01.png") + " --detect 20" + csv, "is a FIFO"},
      {sm + "--calib " + q(dir / "rig.yml") + " --left " + q(dir / "p") + " --right " + q(dir / "p" / "right_01.png") + " --detect 20" + csv, "is a directory"},
      {sm + "--calib " + q(dir / "rig.yml") + " --left /dev/zero --right " + q(dir / "p" / "right_01.png") + " --detect 20" + csv, "is a device"},
      {sm + "--calib " + q(dir / "rig.yml") + " --left " + q(dir / "huge.png") + " --right " + q(dir / "huge.png") + " --detect 20" + csv,
       "is 20000x20000 pixels, larger than the limit"},
      {sm + "--calib " + q(dir / "rig.yml") + " --left " + q(dir / "wide.png") + " --right " + q(dir / "wide.png") + " --detect 20" + csv,
       "larger than the limit"},
      {sm + "--calib " + q(dir / "rig.yml") + " --left " + q(dir / "garbage.png") + " --right " + q(dir / "garbage.png") + " --detect 20" + csv,
       "cannot be read as an image"},
      {sm + "--calib " + q(dir / "rig.yml") + " --left " + q(dir / "p" / "left_01.png") + " --right " + q(dir / "small" / "right_01.png") +
           " --detect 20" + csv, "is 640x480 but the right image"},
      {sm + "--calib " + q(dir / "rig.yml") + pair + csv + " --points " + q(dir / "fifo.txt"), "is a FIFO"},
      {sm + "--calib " + q(dir / "rig.yml") + pair + csv + " --points /dev/zero", "is a device"},
      {sm + "--calib " + q(dir / "rig.yml") + pair + csv + " --points " + q(dir / "points_nan.txt"), "expected 'u v'"},
      {sm + "--calib " + q(dir / "rig.yml") + pair + csv + " --points " + q(dir / "points_inf.txt"), "expected 'u v'"},
      {sm + "--calib " + q(dir / "rig.yml") + pair + " --detect 20 --csv " + q(dir / "fifo.csv"), "is a FIFO"},
      {sm + "--calib " + q(dir / "rig.yml") + pair + " --detect 20 --csv " + q(dir), "is a directory"},
  });
}

TEST_F(HostileVisionCli, Calibrate) {
  const std::string cal = "calibrate ";
  const std::string out = " --out " + q(dir / "c.yml");
  auto list = [&](const std::string& f) { return cal + "--list " + q(dir / f) + out; };
  campaign({
      {cal + "--list x.xml --board 46341x46341" + out, "--board must look like 9x6"},
      {cal + "--list x.xml --board 0x0" + out, "--board must look like 9x6"},
      {cal + "--list x.xml --board 9x6x" + out, "--board must look like 9x6"},
      {cal + "--list x.xml --board 99999999999x6" + out, "--board must look like 9x6"},
      {cal + "--list x.xml --square nan" + out, "--square nan is not a number"},
      {cal + "--list x.xml --square inf" + out, "--square inf is too large"},
      {cal + "--list x.xml --square -1" + out, "--square must be > 0"},
      {cal + "--list x.xml --threshold nan" + out, "--threshold nan is not a number"},
      {cal + "--list /dev/zero" + out, "is a device"},
      {list("fifo.txt"), "is a FIFO"},
      {list("fifo.yml"), "is a FIFO"},
      {cal + "--list " + q(dir) + out, "is a directory"},
      {list("none.txt"), "does not exist"},
      {list("list_fifo.txt"), "is a FIFO"},
      {list("list_huge.txt"), "larger than the limit"},
      {list("list_dirs.txt"), "is a directory"},
      {list("list_bad.xml"), "image list"},
      {list("list_odd.xml"), "expected a sequence of file names"},
      {cal + "--left " + q(dir / "g" / "left_*") + " --right " + q(dir / "g" / "right_*") + out, "is a FIFO"},
      {cal + "--left " + q(dir / "long" / "*a*a*a*a*a*a*a*a*a*a*a*a*a*a*a*a*b") + " --right " + q(dir / "long" / "*") + out, "left but"},
      {cal + "--list " + q(dir / "list_huge.txt") + " --out " + q(dir / "fifo.yml"), "is a FIFO"},
  });
}
