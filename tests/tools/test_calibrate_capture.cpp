// `mca calibrate --capture` on GStreamer pipelines that play opencv-doc's chessboard pairs:
// its file against the one `mca calibrate` writes from the same image files, both computed
// here; a stream without a chessboard, which must time out with a reason and exit code 3;
// each reason a pair is rejected for; and Ctrl-C.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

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

cv::Mat matrix(const fs::path& file, const char* key) {
  cv::FileStorage fs(file.string(), cv::FileStorage::READ);
  cv::Mat m;
  fs[key] >> m;
  return m;
}

// The 13 pairs (opencv-doc has no left10/right10) as l/01.jpg..13.jpg and r/..., numbered
// without a gap for multifilesrc, which ends the stream at the first missing file.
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

// Plays one side's images at 1 fps (pairing allows half a period, 500 ms, for the two
// pipelines to start apart on a loaded machine), decoded as imread decodes them (the accurate
// integer IDCT; jpegdec's default, the fast one, gives grey levels a little off).
std::string player(const fs::path& dir, int fps = 1) {
  return "'multifilesrc location=" + (dir / "%02d.jpg").string() + " index=1 caps=image/jpeg,framerate=" + std::to_string(fps) +
         "/1 ! jpegdec idct-method=islow ! videoconvert ! appsink'";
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
  const cv::Mat t_files = matrix(t.dir / "files.yml", "T"), t_live = matrix(t.dir / "live.yml", "T");
  ASSERT_EQ(t_files.total(), 3u);
  ASSERT_EQ(t_live.total(), 3u);
  const double b_files = cv::norm(t_files), b_live = cv::norm(t_live);
  std::cout << "[ figures  ] RMS " << rms_live << " px live, " << rms_files << " px from the files; baseline " << b_live << " m live, "
            << b_files << " m from the files\n";
  ASSERT_GT(rms_files, 0);
  ASSERT_GT(b_files, 0);
  // the same pixels and views (perhaps in another order, when a frame was missed and taken on
  // a replay): the same calibration, up to rounding
  EXPECT_NEAR(rms_live, rms_files, 1e-4);  // as printed: 4 decimals
  EXPECT_NEAR(b_live, b_files, 1e-6 * b_files);
  for (const char* key : {"M1", "M2", "D1", "D2", "R"}) {
    const cv::Mat a = matrix(t.dir / "files.yml", key), b = matrix(t.dir / "live.yml", key);
    ASSERT_EQ(a.size(), b.size()) << key;
    EXPECT_LT(cv::norm(a, b, cv::NORM_INF), 1e-6 * std::max(1.0, cv::norm(a, cv::NORM_INF))) << key;
  }
  // covered: a number per image that grew to something
  const size_t last = live.out.find("view 13/13 kept");
  ASSERT_NE(last, std::string::npos);
  EXPECT_GT(number_after(live.out.substr(last), "covered: left "), 20) << live.out;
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
  // a camera that is not there: said, retried, and named when the time is up
  auto m = run(kMca + " calibrate --capture " + v + " /dev/mca_no_such_camera --size 320x240 --timeout 2 --out " +
               (t.dir / "c.yml").string());
  EXPECT_EQ(m.code, 3) << m.out;
  EXPECT_NE(m.out.find("right camera: cannot open '/dev/mca_no_such_camera'"), std::string::npos) << m.out;
  EXPECT_NE(m.out.find("no frame from the right camera"), std::string::npos) << m.out;
}

// Each reject reason, from streams made to give it; the first of each kind is explained.
TEST(CalibrateCapture, RejectsByReason) {
  Tmp t;
  copy_pairs(t.dir);
  const std::string l = player(t.dir / "l", 2), r = player(t.dir / "r", 2), out = " --out " + (t.dir / "c.yml").string();
  const std::string none = "'videotestsrc is-live=true ! video/x-raw,width=640,height=480,framerate=2/1 ! videoconvert ! appsink'";
  struct Case {
    std::string args, reject;
  } cases[] = {
      {l + " " + none, "first reject: corners in one image only (only the left image shows the whole board)"},
      {l + " " + r + " --max-blur 0.5", "first reject: blurred (left edges "},
      {l + " " + r + " --min-move 100000", "first reject: too similar to a kept view (corners moved "},
      {l + " " + r + " --max-skew 0", "first reject: unpaired (capture times too far apart) (the "},
  };
  for (const Case& c : cases) {
    auto res = run(kMca + " calibrate --capture " + c.args + " --timeout 5" + out);
    EXPECT_EQ(res.code, 3) << c.args << "\n" << res.out;
    EXPECT_NE(res.out.find(c.reject), std::string::npos) << c.args << "\n" << res.out;
    EXPECT_FALSE(fs::exists(t.dir / "c.yml"));
  }
}

// Runs `mca` with `args` (output of both streams into `out`), sends it SIGINT as soon as its
// output contains `when`, and returns its exit code (-1 if it did not end within the bound).
int interrupt_when(const std::vector<std::string>& args, const std::string& when, std::string& out) {
  int fds[2];
  if (pipe(fds) != 0) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], 1), dup2(fds[1], 2), close(fds[0]), close(fds[1]);
    std::vector<char*> argv{const_cast<char*>(kMca.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(fds[1]);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  bool sent = false;
  for (char buf[4096];;) {
    pollfd p{fds[0], POLLIN, 0};
    if (std::chrono::steady_clock::now() > deadline) break;
    if (poll(&p, 1, 200) <= 0) continue;
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n <= 0) break;  // it ended
    out.append(buf, size_t(n));
    if (!sent && out.find(when) != std::string::npos) sent = kill(pid, SIGINT) == 0;
  }
  close(fds[0]);
  int status = 0;
  if (std::chrono::steady_clock::now() > deadline) kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return sent && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(CalibrateCapture, CtrlCStopsCleanlyAndSaysHowFarItGot) {
  Tmp t;
  const std::string v = "videotestsrc is-live=true pattern=ball ! video/x-raw,width=320,height=240,framerate=10/1 ! videoconvert ! appsink";
  std::string out;
  const auto start = std::chrono::steady_clock::now();
  const int code = interrupt_when({"calibrate", "--capture", v, v, "--size", "320x240", "--timeout", "50", "--out",
                                   (t.dir / "c.yml").string()},
                                  "first reject: no corners", out);
  EXPECT_EQ(code, 130) << out;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(45)) << "stopped by the signal, not the timeout";
  EXPECT_NE(out.find("interrupted after"), std::string::npos) << out;
  EXPECT_NE(out.find("with 0 of 20 views"), std::string::npos) << out;
  EXPECT_EQ(out.find("timed out"), std::string::npos) << out;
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
