// The vision loop end to end on the simulated clock: the synthetic head, features, planning
// and matching in config/stereo_grasp.yaml, the same on image files (config/stereo_files.yaml),
// image source errors, Table 1 and the overlays.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/source_path.h"
#include "mca/config.h"
#include "vision/boards.h"

using namespace mca;
namespace fs = std::filesystem;

namespace {
struct TempDir {
  fs::path dir;
  TempDir() {
    dir = fs::temp_directory_path() / ("mca_vis_" + std::to_string(getpid()) + "_" + std::to_string(n()++));
    fs::create_directories(dir);
  }
  ~TempDir() { fs::remove_all(dir); }
  static int& n() {
    static int k = 0;
    return k;
  }
};

std::string report_of(const Part& p) {
  std::ostringstream out;
  std::function<void(const Module&)> all = [&](const Module& m) {
    m.report(out);
    if (auto* g = dynamic_cast<const Group*>(&m))
      for (auto& c : g->children()) all(*c);
  };
  all(p.root());
  return out.str();
}

int run(const std::string& cmd) { return std::system(("cd " + std::string(MCA_SOURCE_DIR) + " && " + cmd).c_str()); }
}  // namespace

TEST(VisionPart, SyntheticHeadToThreeDimensionalGraspPoints) {
  TempDir t;
  LoadOptions o;
  o.sets = {"vision.overlay.output_dir=" + (t.dir / "ov").string()};
  auto part = load_part(mca::test::source_path("config/stereo_grasp.yaml"), o);
  part->use_sim_clock(true);
  part->start();
  part->run_for(std::chrono::seconds(1));
  part->stop();
  EXPECT_EQ(part->loop("vision")->stats().cycles, 31u);
  const Module& matcher = part->get("vision.matcher");
  const DataVector& so = matcher.so();
  EXPECT_EQ(so[*so.find("accepted")], 2.0) << "both grasp points matched and accepted";
  cv::Point3d a(so[*so.find("X0")], so[*so.find("Y0")], so[*so.find("Z0")]);
  cv::Point3d b(so[*so.find("X1")], so[*so.find("Y1")], so[*so.find("Z1")]);
  EXPECT_GT(a.z, 0.6);
  EXPECT_LT(a.z, 0.8);
  double width = cv::norm(a - b);
  EXPECT_GT(width, 0.04) << "the L plate is 7-9 cm across";
  EXPECT_LT(width, 0.11);
  const Module& planner = part->get("vision.planner");
  EXPECT_EQ(planner.so()[*planner.so().find("valid")], 1.0);
  auto& m = part->blackboard_as<vision::StereoMatches>("matches");
  auto r = m.read();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->points.size(), 2u);
  EXPECT_EQ(r->frame, 31u);
  std::string rep = report_of(*part);
  EXPECT_NE(rep.find("(paper Table 1)"), std::string::npos) << rep;
  EXPECT_NE(rep.find("threshold t = 2 px"), std::string::npos) << rep;
  EXPECT_NE(rep.find("G2"), std::string::npos) << rep;
  // overlays: frames 1 and 31 (every 30th), and the last one
  EXPECT_TRUE(fs::exists(t.dir / "ov" / "overlay_000001.png"));
  EXPECT_TRUE(fs::exists(t.dir / "ov" / "overlay_000031.png"));
  EXPECT_TRUE(fs::exists(t.dir / "ov" / "overlay_last.png"));
}

TEST(VisionPart, ImageFilesWithACalibrationFile) {
  TempDir t;
  ASSERT_EQ(run(std::string(MCA_TOOL) + " render-scene config/scenes/two_objects.yaml --rig config/calib/sim_rig.yaml --frames 3 --out " +
                (t.dir / "pairs").string() + " 2> /dev/null"), 0);
  LoadOptions o;
  o.sets = {"vision.left.source=" + (t.dir / "pairs" / "left_%02d.png").string(),
            "vision.right.source=" + (t.dir / "pairs" / "right_%02d.png").string(),
            "vision.overlay.output_dir=" + (t.dir / "ov").string()};
  auto part = load_part(mca::test::source_path("config/stereo_files.yaml"), o);
  part->use_sim_clock(true);
  part->start();
  part->run_for(std::chrono::milliseconds(500));  // 5 cycles: 3 pairs, then the last one held
  part->stop();
  const Module& left = part->get("vision.left");
  EXPECT_EQ(left.so()[*left.so().find("ended")], 1.0);
  EXPECT_EQ(left.so()[*left.so().find("frame")], 5.0) << "hold republishes the last pair";
  const Module& matcher = part->get("vision.matcher");
  EXPECT_EQ(matcher.so()[*matcher.so().find("accepted")], 2.0);
  EXPECT_TRUE(fs::exists(t.dir / "ov" / "overlay_last.png"));
}

TEST(VisionPart, ImageSourceErrorsNameTheFile) {
  TempDir t;
  auto err = [&](const std::string& source) {
    try {
      LoadOptions o;
      o.sets = {"vision.left.source=" + source, "vision.right.source=" + source};
      load_part(mca::test::source_path("config/stereo_files.yaml"), o);
      return std::string();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
  };
  std::string m = err((t.dir / "nothing_%02d.png").string());
  EXPECT_NE(m.find("module 'vision.left' (vision.ImageSource)"), std::string::npos) << m;
  EXPECT_NE(m.find("its first file '" + (t.dir / "nothing_01.png").string() + "' does not exist"), std::string::npos) << m;
  m = err((t.dir / "a.png").string() + ", " + (t.dir / "b.png").string());
  EXPECT_NE(m.find("image file '" + (t.dir / "a.png").string() + "' does not exist"), std::string::npos) << m;
  std::ofstream(t.dir / "garbage.png") << "this is not a PNG";
  m = err((t.dir / "garbage.png").string());
  EXPECT_NE(m.find("cannot be read as an image"), std::string::npos) << m;
  m = err((t.dir / "clip.avi").string());
  EXPECT_NE(m.find("video file"), std::string::npos) << m;
  m = err("@" + (t.dir / "list.txt").string());
  EXPECT_NE(m.find("cannot read the file list"), std::string::npos) << m;
}

TEST(VisionPart, ImageSourceLoopsAndStops) {
  TempDir t;
  ASSERT_EQ(run(std::string(MCA_TOOL) + " render-scene config/scenes/two_objects.yaml --frames 2 --out " + (t.dir / "p").string() +
                " 2> /dev/null"), 0);
  std::ofstream(t.dir / "list.txt") << "# pairs\np/left_01.png\np/left_02.png\n";
  for (const char* end : {"loop", "stop"}) {
    LoadOptions o;
    o.sets = {"vision.left.source=@" + (t.dir / "list.txt").string(), "vision.left.end=" + std::string(end),
              "vision.right.source=" + (t.dir / "p" / "right_%02d.png").string(), "vision.overlay.output_dir=" + (t.dir / "ov").string()};
    auto part = load_part(mca::test::source_path("config/stereo_files.yaml"), o);
    part->use_sim_clock(true);
    part->start();
    part->run_for(std::chrono::milliseconds(500));
    part->stop();
    const Module& left = part->get("vision.left");
    if (std::string(end) == "loop") {
      EXPECT_EQ(left.so()[*left.so().find("frame")], 5.0);
      EXPECT_EQ(left.so()[*left.so().find("index")], 0.0) << "5th frame is the first file again";
    } else {
      EXPECT_EQ(left.so()[*left.so().find("frame")], 2.0);
      EXPECT_EQ(left.so()[*left.so().find("ended")], 1.0);
    }
  }
}

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

TEST(VisionPart, VideoFileSource) {
  TempDir t;
  ASSERT_EQ(run(std::string(MCA_TOOL) + " render-scene config/scenes/two_objects.yaml --frames 1 --out " + (t.dir / "p").string() +
                " 2> /dev/null"), 0);
  // an MJPEG AVI (OpenCV's built-in writer and reader) of 4 frames, each the left image
  cv::Mat img = cv::imread((t.dir / "p" / "left_01.png").string(), cv::IMREAD_COLOR);
  cv::VideoWriter w((t.dir / "clip.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, img.size());
  ASSERT_TRUE(w.isOpened());
  for (int i = 0; i < 4; ++i) w.write(img);
  w.release();
  LoadOptions o;
  o.sets = {"vision.left.source=" + (t.dir / "clip.avi").string(), "vision.left.end=stop",
            "vision.right.source=" + (t.dir / "clip.avi").string(), "vision.overlay.output_dir=" + (t.dir / "ov").string()};
  auto part = load_part(mca::test::source_path("config/stereo_files.yaml"), o);
  part->use_sim_clock(true);
  part->start();
  part->run_for(std::chrono::milliseconds(700));
  part->stop();
  const Module& left = part->get("vision.left");
  EXPECT_EQ(left.so()[*left.so().find("frame")], 4.0);
  EXPECT_EQ(left.so()[*left.so().find("ended")], 1.0);
  EXPECT_EQ(left.so()[*left.so().find("width")], 640.0);
  const Module& lf = part->get("vision.left_features");
  EXPECT_EQ(lf.so()[*lf.so().find("found")], 1.0) << "the decoded frames show the object";
}

TEST(VisionPart, CalibrationAsTheStereoCalibSamplesFilePair) {
  TempDir t;
  vision::StereoRig rig = vision::load_calibration(mca::test::source_path("config/calib/sim_rig.yaml"));
  {
    cv::FileStorage a((t.dir / "intrinsics.yml").string(), cv::FileStorage::WRITE);
    a << "M1" << cv::Mat(rig.M1) << "D1" << rig.D1 << "M2" << cv::Mat(rig.M2) << "D2" << rig.D2;
    cv::FileStorage b((t.dir / "extrinsics.yml").string(), cv::FileStorage::WRITE);
    b << "R" << cv::Mat(rig.R) << "T" << cv::Mat(rig.T);
  }
  LoadOptions o;
  o.sets = {"vision.matcher.calibration=" + (t.dir / "intrinsics.yml").string() + "," + (t.dir / "extrinsics.yml").string(),
            "vision.overlay.output_dir=" + (t.dir / "ov").string()};
  auto part = load_part(mca::test::source_path("config/stereo_grasp.yaml"), o);
  part->use_sim_clock(true);
  part->start();
  part->run_for(std::chrono::milliseconds(200));
  part->stop();
  EXPECT_EQ(part->get("vision.matcher").so()[0], 2.0) << "both grasp points matched with the file pair";
}

TEST(VisionPart, AnEmptyDepthRangeIsAConfigurationError) {
  auto err = [](const std::vector<std::string>& sets) {
    try {
      LoadOptions o;
      o.sets = sets;
      load_part(mca::test::source_path("config/stereo_grasp.yaml"), o);
      return std::string();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
  };
  std::string m = err({"vision.matcher.zmin=2", "vision.matcher.zmax=1"});
  EXPECT_NE(m.find("stereo_grasp.yaml:"), std::string::npos) << m;
  EXPECT_NE(m.find("module 'vision.matcher' (vision.StereoMatcher)"), std::string::npos) << m;
  EXPECT_NE(m.find("parameters zmin 2 and zmax 1: the depth range needs zmin < zmax"), std::string::npos) << m;
  EXPECT_EQ(err({"vision.matcher.zmin=0.5", "vision.matcher.zmax=0"}), "") << "zmax 0: no far limit";
}
