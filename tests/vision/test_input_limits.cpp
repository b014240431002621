// Hostile inputs to the vision modules and loaders: format strings in file
// patterns, endless or blocking files (/dev/zero, FIFOs), oversized images, scenes and
// calibrations, numbers that are not numbers, degenerate calibrations in the matcher, and
// overlay folders that cannot be written. Each must end in a clear error, never in a crash,
// a hang or an unbounded allocation.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "grasp/frames.h"
#include "mca/config.h"
#include "mca/error.h"
#include "sim/stereo_scene.h"
#include "support/source_path.h"
#include "vision/input_limits.h"
#include "vision/stereo_matcher.h"

using namespace mca;
namespace fs = std::filesystem;

namespace {
struct TempDir {
  fs::path dir;
  TempDir() {
    static int n = 0;
    dir = fs::temp_directory_path() / ("mca_lim_" + std::to_string(getpid()) + "_" + std::to_string(n++));
    fs::create_directories(dir);
  }
  ~TempDir() { fs::remove_all(dir); }
  std::string operator/(const std::string& name) const { return (dir / name).string(); }
};

// The ConfigError text of loading config/stereo_files.yaml with these sets ("" = loaded).
std::string load_error(const std::vector<std::string>& sets) {
  try {
    LoadOptions o;
    o.sets = sets;
    load_part(mca::test::source_path("config/stereo_files.yaml"), o);
    return "";
  } catch (const ConfigError& e) {
    return e.what();
  }
}
std::string source_error(const std::string& left, const std::string& right = "") {
  return load_error({"vision.left.source=" + left, "vision.right.source=" + (right.empty() ? left : right)});
}

// Caps this test process's address space (each test runs in a process of its own under
// ctest), so that an unbounded allocation fails here instead of exhausting the machine.
void cap_memory(size_t extra_bytes) {
  std::ifstream st("/proc/self/statm");
  size_t pages = 0;
  st >> pages;
  rlimit r{};
  r.rlim_cur = r.rlim_max = pages * size_t(sysconf(_SC_PAGESIZE)) + extra_bytes;
  setrlimit(RLIMIT_AS, &r);
}

// A PNG whose header says w x h (the pixel data is missing: only the header matters).
void write_png_header(const std::string& path, uint32_t w, uint32_t h) {
  const unsigned char sig[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(sig), sizeof sig);
  const unsigned char dims[] = {uint8_t(w >> 24), uint8_t(w >> 16), uint8_t(w >> 8), uint8_t(w),
                                uint8_t(h >> 24), uint8_t(h >> 16), uint8_t(h >> 8), uint8_t(h), 8, 0, 0, 0, 0, 0, 0, 0, 0};
  f.write(reinterpret_cast<const char*>(dims), sizeof dims);
}

std::string rig_yaml(const std::string& m1, const std::string& d1 = "", const std::string& size = "image_width: 640\nimage_height: 480\n") {
  auto mat = [](int r, int c, const std::string& data) {
    return "!!opencv-matrix\n   rows: " + std::to_string(r) + "\n   cols: " + std::to_string(c) + "\n   dt: d\n   data: [" + data + "]\n";
  };
  const std::string ok = "800, 0, 320, 0, 800, 240, 0, 0, 1";
  return "%YAML:1.0\n---\n" + size + "M1: " + mat(3, 3, m1.empty() ? ok : m1) + "M2: " + mat(3, 3, ok) +
         (d1.empty() ? "" : "D1: " + mat(1, 5, d1)) + "R: " + mat(3, 3, "1, 0, 0, 0, 1, 0, 0, 0, 1") + "T: " + mat(3, 1, "-0.09, 0, 0");
}
std::string rig_error(const TempDir& t, const std::string& text) {
  std::ofstream(t / "rig.yml") << text;
  try {
    vision::StereoRig::load(t / "rig.yml");
    return "";
  } catch (const ConfigError& e) {
    return e.what();
  }
}
}  // namespace

TEST(InputLimits, ImageSourcePatternIsNotAFormatString) {
  TempDir t;
  for (const char* bad : {"left_%s.png", "left_%n.png", "left_%x.png", "left_%.9999d.png", "left_%d_%d.png", "left_%%.png",
                          "left_%999d.png", "left_%ld.png", "left_%"}) {
    std::string m = source_error(t / bad);
    EXPECT_NE(m.find("a pattern takes exactly one integer conversion"), std::string::npos) << bad << ": " << m;
    EXPECT_NE(m.find("pattern '" + (t / bad) + "'"), std::string::npos) << m;
  }
  // accepted: %d, %02d, %5d, with %% as a literal percent
  cv::Mat img(32, 32, CV_8UC1, cv::Scalar(100));
  cv::imwrite(t / "100%_01.png", img);
  cv::imwrite(t / "100%_02.png", img);
  cv::imwrite(t / "a    1.png", img);
  EXPECT_EQ(source_error(t / "100%%_%02d.png"), "");
  EXPECT_EQ(source_error(t / "a%5d.png"), "");
}

TEST(InputLimits, ImageSourceListsMustBeBoundedRegularFiles) {
  TempDir t;
  // a device that never ends, a FIFO without a writer, a directory
  std::string m = source_error("@/dev/zero");
  EXPECT_NE(m.find("file list '/dev/zero' is a device, not a regular file"), std::string::npos) << m;
  ASSERT_EQ(mkfifo((t / "list.fifo").c_str(), 0600), 0);
  m = source_error("@" + (t / "list.fifo"));
  EXPECT_NE(m.find("is a FIFO (named pipe), not a regular file"), std::string::npos) << m;
  m = source_error("@" + t.dir.string());
  EXPECT_NE(m.find("is a directory"), std::string::npos) << m;
  // an image that is a FIFO, in a list and as a pattern's file
  ASSERT_EQ(mkfifo((t / "img_01.png").c_str(), 0600), 0);
  m = source_error(t / "img_01.png");
  EXPECT_NE(m.find("image file '" + (t / "img_01.png") + "' is a FIFO"), std::string::npos) << m;
  m = source_error(t / "img_%02d.png");
  EXPECT_NE(m.find("is a FIFO"), std::string::npos) << m;
  // more files than max_files
  cv::imwrite(t / "p_1.png", cv::Mat(32, 32, CV_8UC1, cv::Scalar(9)));
  {
    std::ofstream l(t / "long.txt");
    for (int i = 0; i < 20; ++i) l << "p_1.png\n";
  }
  m = load_error({"vision.left.source=@" + (t / "long.txt"), "vision.left.max_files=10", "vision.right.source=" + (t / "p_1.png")});
  EXPECT_NE(m.find("names more than max_files = 10 files"), std::string::npos) << m;
  EXPECT_EQ(load_error({"vision.left.source=@" + (t / "long.txt"), "vision.right.source=" + (t / "p_1.png")}), "");
  for (int i = 2; i <= 12; ++i) fs::copy_file(t / "p_1.png", t / ("p_" + std::to_string(i) + ".png"));
  m = load_error({"vision.left.source=" + (t / "p_%d.png"), "vision.left.max_files=10", "vision.right.source=" + (t / "p_1.png")});
  EXPECT_NE(m.find("matches more than max_files = 10 files"), std::string::npos) << m;
}

TEST(InputLimits, HugeImagesAreRejectedFromTheHeaderBeforeDecoding) {
  TempDir t;
  write_png_header(t / "huge.png", 20000, 20000);
  cv::Size s;
  ASSERT_TRUE(vision::image_header_size(t / "huge.png", s));
  EXPECT_EQ(s, cv::Size(20000, 20000));
  cap_memory(size_t(1) << 30);  // 20000 x 20000 x 3 would be 1.2 GB
  std::string m = source_error(t / "huge.png");
  EXPECT_NE(m.find("is 20000x20000 pixels, larger than the limit of 16384 px a side"), std::string::npos) << m;
  Result<cv::Mat> read = vision::read_image(t / "huge.png", cv::IMREAD_COLOR);
  EXPECT_FALSE(read.ok());
  EXPECT_NE(read.message().find("20000x20000"), std::string::npos) << read.message();
  // the header readers agree with OpenCV on real files
  cv::Mat img(37, 53, CV_8UC3, cv::Scalar(1, 2, 3));
  for (const char* ext : {".png", ".jpg", ".bmp", ".pgm", ".ppm", ".webp"}) {
    std::string f = t / ("x" + std::string(ext));
    cv::Mat m2 = std::string(ext) == ".pgm" ? cv::Mat(37, 53, CV_8UC1, cv::Scalar(7)) : img;
    if (!cv::imwrite(f, m2)) continue;  // a codec OpenCV was built without
    ASSERT_TRUE(vision::image_header_size(f, s)) << ext;
    EXPECT_EQ(s, cv::Size(53, 37)) << ext;
  }
}

TEST(InputLimits, DegenerateCalibrationsAreRejectedWhenLoading) {
  TempDir t;
  EXPECT_EQ(rig_error(t, rig_yaml("")), "");
  std::string m = rig_error(t, rig_yaml("1e300, 0, 320, 0, 1e300, 240, 0, 0, 1"));
  EXPECT_NE(m.find("'M1': focal lengths fx = 1e+300, fy = 1e+300 px are outside the sane range"), std::string::npos) << m;
  m = rig_error(t, rig_yaml("1e-3, 0, 320, 0, 1e-3, 240, 0, 0, 1"));
  EXPECT_NE(m.find("outside the sane range"), std::string::npos) << m;
  m = rig_error(t, rig_yaml("800, 0, 320, 0, 5, 240, 0, 0, 1"));
  EXPECT_NE(m.find("ill-conditioned"), std::string::npos) << m;
  m = rig_error(t, rig_yaml("800, 0, 1e5, 0, 800, 240, 0, 0, 1"));
  EXPECT_NE(m.find("principal point (100000, 240) is far outside the 640x480 image"), std::string::npos) << m;
  m = rig_error(t, rig_yaml("", "1e300, 0, 0, 0, 0"));
  EXPECT_NE(m.find("'D1': coefficient 1 = 1e+300 is outside the sane range"), std::string::npos) << m;
  m = rig_error(t, rig_yaml("", "", "image_width: 640\nimage_height: 1e9\n"));
  EXPECT_NE(m.find("larger than the limit of 16384 px a side"), std::string::npos) << m;
  m = rig_error(t, rig_yaml("", "", "image_width: -640\nimage_height: 480\n"));
  EXPECT_NE(m.find("must be whole numbers >= 1"), std::string::npos) << m;
  m = rig_error(t, rig_yaml("", "", "image_width: .nan\nimage_height: 480\n"));
  EXPECT_NE(m.find("calibration key 'image_width'"), std::string::npos) << m;
  // a calibration that is a FIFO or a device does not block
  ASSERT_EQ(mkfifo((t / "rig.fifo").c_str(), 0600), 0);
  try {
    vision::StereoRig::load(t / "rig.fifo");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("is a FIFO"), std::string::npos) << e.what();
  }
  EXPECT_THROW(vision::StereoRig::load("/dev/zero"), ConfigError);
}

TEST(InputLimits, MatcherSearchIsBoundedWhateverTheLine) {
  // a rig that bypassed validation (built in code): F is zero or NaN, the epipolar line is
  // not a line; the search must neither allocate per its (unbounded) length nor loop on it
  cap_memory(size_t(512) << 20);
  cv::Mat L(480, 640, CV_8UC1), R(480, 640, CV_8UC1);
  cv::randu(L, 0, 255);
  cv::randu(R, 0, 255);
  for (double f : {1e300, std::nan(""), 1e-300}) {
    vision::StereoRig rig = vision::StereoRig::from_head({640, 480}, 800, {320, 240}, 0.09, 0.05);
    rig.M1 = rig.M2 = cv::Matx33d(f, 0, 320, 0, f, 240, 0, 0, 1);
    rig.derive();
    vision::StereoMatcher m;
    m.set_rig(rig);
    vision::MatchParams p;
    p.zmin = 0.4;
    p.zmax = 1.2;
    for (bool depth : {false, true}) {
      if (!depth) p.zmin = p.zmax = 0;
      auto t0 = std::chrono::steady_clock::now();
      vision::PointMatch r = m.match_window(L, R, {300, 200}, p);
      EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(2));
      if (std::isnan(f)) {
        EXPECT_EQ(r.status, vision::MatchStatus::kOutsideImage);
      }
    }
  }
  // a huge window is capped
  vision::StereoMatcher m;
  m.set_rig(vision::StereoRig::from_head({640, 480}, 800, {320, 240}, 0.09, 0.05));
  vision::MatchParams p;
  p.window_px = 1 << 30;
  EXPECT_NO_THROW(m.match_window(L, R, {300, 200}, p));
}

TEST(InputLimits, SceneFilesHaveBoundedSizesAndRealNumbers) {
  TempDir t;
  const std::string objs = "objects:\n  - {polygon: [[0, 0], [0.05, 0], [0.05, 0.05]], height: 0.02}\n";
  auto err = [&](const std::string& text) {
    std::ofstream(t / "s.yaml") << text;
    try {
      sim::SceneSpec::load(t / "s.yaml");
      return std::string();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
  };
  EXPECT_EQ(err(objs), "");
  std::string m = err("head: {width: 20000, height: 20000}\n" + objs);
  EXPECT_NE(m.find("width must be in [16, 4096]"), std::string::npos) << m;
  m = err("head: {width: 4096, height: 4096}\nsupersampling: 8\n" + objs);
  EXPECT_NE(m.find("M rays per image"), std::string::npos) << m;
  m = err("head: {focal_mm: .nan}\n" + objs);
  EXPECT_NE(m.find("focal_mm is not a number"), std::string::npos) << m;
  m = err("noise_sigma: .inf\n" + objs);
  EXPECT_NE(m.find("noise_sigma is too large"), std::string::npos) << m;
  m = err("objects:\n  - {polygon: [[0, 0], [1e300, 0], [0.05, 0.05]], height: 0.02}\n");
  EXPECT_NE(m.find("polygon is too large"), std::string::npos) << m;
  m = err("objects:\n  - {polygon: [[0, 0], [nan, 0], [0.05, 0.05]], height: 0.02}\n");
  EXPECT_NE(m.find("polygon"), std::string::npos) << m;
  std::string many = "objects:\n";
  for (int i = 0; i < 101; ++i) many += "  - {polygon: [[0, 0], [0.05, 0], [0.05, 0.05]], height: 0.02}\n";
  m = err(many);
  EXPECT_NE(m.find("at most 100 objects"), std::string::npos) << m;
  ASSERT_EQ(mkfifo((t / "s.fifo").c_str(), 0600), 0);
  EXPECT_THROW(sim::SceneSpec::load(t / "s.fifo"), ConfigError);
  EXPECT_THROW(sim::SceneSpec::load("/dev/zero"), ConfigError);
  // a spec built in code is bounded too
  sim::SceneSpec spec = sim::SceneSpec::load(mca::test::source_path("config/scenes/two_objects.yaml"));
  spec.head.size = {46341, 46341};
  EXPECT_THROW(sim::StereoScene{spec}, std::invalid_argument);
}

TEST(InputLimits, FramesFilesRejectNonNumbers) {
  TempDir t;
  auto err = [&](const std::string& text) {
    std::ofstream(t / "f.yaml") << text;
    try {
      grasp::Frames::load(t / "f.yaml");
      return std::string();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
  };
  EXPECT_EQ(err("wcs_hcs: {translation: [0, 0, 1], rpy_deg: [0, 0, 0]}\n"), "");
  std::string m = err("wcs_hcs: {translation: [0, .nan, 1], rpy_deg: [0, 0, 0]}\n");
  EXPECT_NE(m.find("'translation': .nan is not a number"), std::string::npos) << m;
  m = err("wcs_hcs: {translation: [0, 0, 1], rpy_deg: [0, .inf, 0]}\n");
  EXPECT_NE(m.find("is too large"), std::string::npos) << m;
  m = err("wcs_hcs: {translation: [0, 0, 1e300]}\n");
  EXPECT_NE(m.find("is too large"), std::string::npos) << m;
  m = err("just a scalar\n");
  EXPECT_NE(m.find("a frames file is a mapping"), std::string::npos) << m;
  ASSERT_EQ(mkfifo((t / "f.fifo").c_str(), 0600), 0);
  EXPECT_THROW(grasp::Frames::load(t / "f.fifo"), ConfigError);
}

TEST(InputLimits, OverlayWriteFailuresAreCountedAndReported) {
  TempDir t;
  // directories where the PNGs should go: imwrite fails as on a read-only or full folder
  for (const char* n : {"overlay_000001.png", "overlay_000031.png", "overlay_last.png"}) fs::create_directories(t.dir / "ov" / n);
  LoadOptions o;
  o.sets = {"vision.overlay.output_dir=" + (t / "ov")};
  auto part = load_part(mca::test::source_path("config/stereo_grasp.yaml"), o);
  part->use_sim_clock(true);
  testing::internal::CaptureStderr();
  part->start();
  part->run_for(std::chrono::seconds(1));
  part->stop();
  std::string err = testing::internal::GetCapturedStderr();
  const Module& ov = part->get("vision.overlay");
  EXPECT_EQ(ov.so()[*ov.so().find("write_failures")], 3.0);
  EXPECT_EQ(ov.so()[*ov.so().find("written")], 0.0);
  EXPECT_NE(err.find("vision.overlay: cannot write the overlay '" + (t / "ov/overlay_000001.png") + "'"), std::string::npos) << err;
  size_t first = err.find("cannot write the overlay");
  EXPECT_EQ(err.find("cannot write the overlay", first + 1), std::string::npos) << "said once: " << err;
}
