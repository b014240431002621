// `mca calibrate --capture` on GStreamer pipelines that play opencv-doc's chessboard pairs:
// its file against the one `mca calibrate` writes from the same image files, both computed
// here; and a stream without a chessboard, which must time out with a reason and exit code 3.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "cli_support.h"

namespace fs = std::filesystem;

namespace {
using mca::test::run;
const std::string kMca = MCA_TOOL;
const std::string kData = "/usr/share/doc/opencv-doc/examples/data";

struct Tmp {
  fs::path dir = fs::temp_directory_path() / ("mca_calcap_" + std::to_string(getpid()));
  Tmp() { fs::create_directories(dir); }
  ~Tmp() { fs::remove_all(dir); }
};

double number_after(const std::string& text, const std::string& label) {
  size_t i = text.find(label);
  return i == std::string::npos ? -1 : std::stod(text.substr(i + label.size()));
}

double baseline(const fs::path& file) {
  cv::FileStorage fs(file.string(), cv::FileStorage::READ);
  cv::Mat T;
  fs["T"] >> T;
  return T.empty() ? -1 : cv::norm(T);
}

// The 13 pairs (opencv-doc has no left10/right10) as l/01.jpg..13.jpg and r/..., numbered
// without a gap for multifilesrc.
void copy_pairs(const fs::path& dir) {
  fs::create_directories(dir / "l");
  fs::create_directories(dir / "r");
  int k = 0;
  for (int i = 1; i <= 14; ++i) {
    if (i == 10) continue;
    char from[16], to[16];
    std::snprintf(from, sizeof from, "%02d.jpg", i);
    std::snprintf(to, sizeof to, "%02d.jpg", ++k);
    fs::copy(kData + "/left" + from, dir / "l" / to);
    fs::copy(kData + "/right" + from, dir / "r" / to);
  }
}

std::string player(const fs::path& dir) {
  return "'multifilesrc location=" + (dir / "%02d.jpg").string() +
         " index=1 caps=image/jpeg,framerate=2/1 ! jpegdec ! videoconvert ! appsink'";
}
}  // namespace

TEST(CalibrateCapture, PlayedChessboardPairsGiveTheFileCalibration) {
  ASSERT_TRUE(fs::exists(kData + "/left01.jpg")) << "opencv-doc is not installed (tools/setup.sh installs it)";
  for (const char* e : {"multifilesrc", "jpegdec", "videoconvert", "appsink"})
    ASSERT_EQ(run(std::string("gst-inspect-1.0 ") + e + " > /dev/null").code, 0) << "GStreamer element " << e << " is missing";
  Tmp t;
  copy_pairs(t.dir);
  auto files = run(kMca + " calibrate --left '" + (t.dir / "l" / "*.jpg").string() + "' --right '" + (t.dir / "r" / "*.jpg").string() +
                   "' --out " + (t.dir / "files.yml").string());
  ASSERT_EQ(files.code, 0) << files.out;
  ASSERT_NE(files.out.find("pairs used 13, rejected 0"), std::string::npos) << files.out;
  auto live = run(kMca + " calibrate --capture " + player(t.dir / "l") + " " + player(t.dir / "r") +
                  " --views 13 --timeout 100 --out " + (t.dir / "live.yml").string());
  ASSERT_EQ(live.code, 0) << live.out;
  EXPECT_NE(live.out.find("view 13/13 kept"), std::string::npos) << live.out;
  EXPECT_NE(live.out.find("pairs used 13"), std::string::npos) << live.out;
  const double rms_files = number_after(files.out, "RMS reprojection error "), rms_live = number_after(live.out, "RMS reprojection error ");
  const double b_files = baseline(t.dir / "files.yml"), b_live = baseline(t.dir / "live.yml");
  std::cout << "[ figures  ] RMS " << rms_live << " px live, " << rms_files << " px from the files; baseline " << b_live << " m live, "
            << b_files << " m from the files\n";
  ASSERT_GT(rms_files, 0);
  ASSERT_GT(b_files, 0);
  // the same views; the frames are decoded by GStreamer's jpegdec instead of OpenCV's imread
  EXPECT_NEAR(rms_live, rms_files, 0.01 * rms_files);
  EXPECT_NEAR(b_live, b_files, 0.001 * b_files);
  // covered: a number per image that grew to something
  EXPECT_GT(number_after(live.out, "view 13/13 kept; covered: left "), 20) << live.out;
}

TEST(CalibrateCapture, StreamWithoutChessboardTimesOutWithReason) {
  Tmp t;
  const std::string v = "'videotestsrc is-live=true pattern=ball ! video/x-raw,width=320,height=240,framerate=10/1 ! videoconvert ! appsink'";
  auto r = run(kMca + " calibrate --capture " + v + " " + v + " --size 320x240 --timeout 3 --out " + (t.dir / "c.yml").string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("timed out after"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("with 0 of 20 views"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no 9x6 chessboard was seen"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rejected: no corners "), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(t.dir / "c.yml")) << "nothing is written";
}

TEST(CalibrateCapture, CommandLineErrors) {
  EXPECT_EQ(run(kMca + " calibrate --capture /dev/video0 --out /tmp/x.yml").code, 2);
  EXPECT_EQ(run(kMca + " calibrate --capture a b --list x --out /tmp/x.yml").code, 2);
  EXPECT_EQ(run(kMca + " calibrate --capture a b --views 2 --out /tmp/x.yml").code, 2);
  EXPECT_EQ(run(kMca + " calibrate --capture a b --size 640 --out /tmp/x.yml").code, 2);
  auto p = run(kMca + " calibrate --capture 'videotestsrc ! appsink ! fakesink' b --out /tmp/x.yml");
  EXPECT_EQ(p.code, 1);
  EXPECT_NE(p.out.find("does not end in appsink"), std::string::npos) << p.out;
  auto h = run(kMca + " calibrate --help");
  EXPECT_EQ(h.code, 0);
  for (const char* o : {"--capture", "--views", "--timeout", "--max-skew", "--min-move", "--max-blur", "--board", "--square"})
    EXPECT_NE(h.out.find(o), std::string::npos) << o;
}
