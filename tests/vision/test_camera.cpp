// vision.Camera on GStreamer videotestsrc pipelines (patterns, sizes, formats; sequence and
// capture time; pipelines that fail, end and stall; reconnects; a prompt stop while stalled;
// device controls refused with a reason; nothing allocated in sense()), and its pieces alone:
// frame conversion, capture clock, frame mailbox. The loop runs on the simulated clock on this
// thread, stepped while the capture threads run in real time; every wait is for a condition,
// with a bound.
#include <gtest/gtest.h>

#include "support/status_assert.h"
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <fstream>
#include <thread>

#include "mca/config.h"
#include "mca/part.h"
#include "vision/camera.h"
#include "test_camera_rig.h"

using namespace mca;
using namespace std::chrono;


using test::camera_part;
using test::run_until;
using test::so;

namespace {
const std::string kCam = "vision.cam";
cv::Mat board(const Part& p) {
  auto r = p.blackboard_as<cv::Mat>("img").read();
  return r ? r->clone() : cv::Mat();
}
}  // namespace

TEST(CameraFrame, ConvertsYuyvBgrJpegAndSizes) {
  cv::Mat bgr(48, 64, CV_8UC3), gray, out1(48, 64, CV_8UC1), out3(48, 64, CV_8UC3), small(24, 32, CV_8UC1), s1, s2;
  cv::randu(bgr, 0, 255);
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  ASSERT_TRUE(mca::test::is_ok(vision::convert_frame(bgr, out1, false, s1, s2)));
  EXPECT_EQ(cv::norm(out1, gray, cv::NORM_INF), 0.0);
  ASSERT_TRUE(mca::test::is_ok(vision::convert_frame(bgr, out3, true, s1, s2)));  // rgb8 board
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  EXPECT_EQ(cv::norm(out3, rgb, cv::NORM_INF), 0.0);
  // YUYV: Y0 U Y1 V; grey is the Y bytes
  cv::Mat yuyv(48, 64, CV_8UC2);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) yuyv.at<cv::Vec2b>(y, x) = cv::Vec2b(uchar((x * 3 + y) & 0xFF), 128);
  EXPECT_EQ(vision::classify_frame(yuyv), vision::Delivered::kYuyv);
  ASSERT_TRUE(mca::test::is_ok(vision::convert_frame(yuyv, out1, false, s1, s2)));
  EXPECT_EQ(out1.at<uchar>(5, 7), uchar(7 * 3 + 5));
  ASSERT_TRUE(mca::test::is_ok(vision::convert_frame(yuyv, out3, false, s1, s2)));  // neutral chroma: grey BGR
  EXPECT_NEAR(out3.at<cv::Vec3b>(5, 7)[0], out3.at<cv::Vec3b>(5, 7)[2], 2);
  // JPEG in one row, as GStreamer's image/jpeg arrives
  cv::Mat grad(48, 64, CV_8UC1);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) grad.at<uchar>(y, x) = uchar(x * 4);
  std::vector<uchar> jpg;
  cv::imencode(".jpg", grad, jpg, {cv::IMWRITE_JPEG_QUALITY, 95});
  cv::Mat row(1, int(jpg.size()), CV_8UC1, jpg.data());
  EXPECT_EQ(vision::classify_frame(row), vision::Delivered::kJpeg);
  ASSERT_TRUE(mca::test::is_ok(vision::convert_frame(row, out1, false, s1, s2)));
  EXPECT_LT(cv::norm(out1, grad, cv::NORM_L1) / double(grad.total()), 3.0);
  // another size: resized into the board
  ASSERT_TRUE(mca::test::is_ok(vision::convert_frame(grad, small, false, s1, s2)));
  EXPECT_EQ(small.size(), cv::Size(32, 24));
  EXPECT_NEAR(small.at<uchar>(10, 20), 20 * 8 + 2, 3);
  cv::Mat f32(4, 4, CV_32FC1);
  EXPECT_NE(vision::convert_frame(f32, out1, false, s1, s2).message().find("expected 8-bit grey"), std::string::npos);
}

TEST(CameraFrame, CaptureClockKeepsStampSpacingAnchoredAtTheLeastDelay) {
  vision::CaptureClock c;
  EXPECT_EQ(c.capture_ns(0, 5000000), 5000000) << "no stamp: the arrival";
  // stamps 10, 43.3, 76.7 ms; arrivals with delays 7, 4, 9 ms (+ an epoch of 1 s)
  const int64_t e = 1000000000;
  EXPECT_EQ(c.capture_ns(10, e + 17000000), e + 17000000);
  EXPECT_EQ(c.capture_ns(43.3, e + 47300000), e + 47300000);  // less delay: the new anchor
  EXPECT_EQ(c.capture_ns(76.7, e + 85700000), e + 80700000);  // kept spacing, not the late arrival
  EXPECT_EQ(c.capture_ns(50, e + 90000000), e + 90000000) << "a stamp going back is not used";
}

TEST(CameraFrame, MailboxHandsOverTheNewestAndCountsOverwrites) {
  vision::FrameMailbox mb;
  mb.allocate(2, 2, CV_8UC1);
  EXPECT_EQ(mb.take(), nullptr);
  for (uint64_t k = 1; k <= 3; ++k) {
    mb.write_slot().seq = k;
    mb.write_slot().image = uchar(k);
    mb.publish();
  }
  const auto* f = mb.take();
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->seq, 3u);
  EXPECT_EQ(f->image.at<uchar>(1, 1), 3);
  EXPECT_EQ(mb.overwritten(), 2u);
  EXPECT_EQ(mb.take(), nullptr);
}

TEST(Camera, PatternsFormatsAndSizesOntoTheBoard) {
  struct Case {
    std::string caps, format;
    int w, h;
    const char* pattern;
    cv::Scalar expect;
  };
  const Case cases[] = {
      {"format=GRAY8,width=64,height=48", "gray8", 64, 48, "white", {235}},  // video-range white
      {"format=YUY2,width=64,height=48", "gray8", 64, 48, "black", {16}},  // limited-range black
      {"format=BGR,width=64,height=48", "bgr8", 64, 48, "red", {0, 0, 255}},
      {"format=YUY2,width=128,height=96", "bgr8", 128, 96, "blue", {255, 0, 0}},  // converted and resized
      {"format=BGR,width=64,height=48", "rgb8", 64, 48, "red", {255, 0, 0}},
  };
  for (const Case& c : cases) {
    auto part = camera_part("pattern", std::string("videotestsrc pattern=") + c.pattern + " ! video/x-raw," + c.caps + " ! appsink", 64, 48,
                            c.format);
    ASSERT_TRUE(run_until(*part, [&] { return so(*part, kCam, "valid") == 1 && so(*part, kCam, "frames") >= 2; }))
        << c.caps << " errors " << so(*part, kCam, "errors");
    cv::Mat m = board(*part);
    part->stop();
    ASSERT_EQ(m.size(), cv::Size(64, 48)) << c.caps;
    const cv::Scalar mean = cv::mean(m);
    for (int ch = 0; ch < m.channels(); ++ch) EXPECT_NEAR(mean[ch], c.expect[ch], 12) << c.caps << " " << c.format << " channel " << ch;
    EXPECT_EQ(so(*part, kCam, "granted_width"), c.w) << c.caps;
  }
}

TEST(Camera, SequenceAndCaptureTimeAdvance) {
  auto part = camera_part("advance", "videotestsrc is-live=true pattern=ball ! video/x-raw,format=GRAY8,width=64,height=48,framerate=50/1 ! appsink",
                          64, 48, "gray8");
  ASSERT_TRUE(run_until(*part, [&] { return so(*part, kCam, "valid") == 1; }));
  const double seq0 = so(*part, kCam, "seq"), t0 = so(*part, kCam, "capture_time");
  ASSERT_TRUE(run_until(*part, [&] { return so(*part, kCam, "seq") >= seq0 + 10; }));
  const double seq1 = so(*part, kCam, "seq"), t1 = so(*part, kCam, "capture_time");
  part->stop();
  // 50 fps: the capture times advance by 20 ms a frame (backend stamps), give or take
  EXPECT_NEAR((t1 - t0) / (seq1 - seq0), 0.020, 0.004);
  EXPECT_EQ(so(*part, kCam, "errors"), 0);
  EXPECT_GE(so(*part, kCam, "age_ms"), 0);
  EXPECT_NEAR(double(part->blackboard_as<cv::Mat>("img").read().timestamp().count()) * 1e-9, t1, 1e-6)
      << "the board is stamped with the capture time";
}

// A stream much faster than the loop: the frames replaced between two cycles are counted as
// dropped, so that every captured frame since the first one taken is either on the board once
// or dropped. A stream slower than max_age_ms allows: its frames count as late.
TEST(Camera, DroppedAndLateFramesAreCounted) {
  {
    auto part = camera_part("drop", "videotestsrc ! video/x-raw,format=GRAY8,width=32,height=24 ! appsink sync=false", 32, 24, "gray8");
    ASSERT_TRUE(run_until(*part, [&] { return so(*part, kCam, "frames") >= 1; }));
    const double first = so(*part, kCam, "seq"), frames0 = so(*part, kCam, "frames"), dropped0 = so(*part, kCam, "dropped");
    ASSERT_TRUE(run_until(*part, [&] { return so(*part, kCam, "dropped") >= 50 && so(*part, kCam, "frames") >= frames0 + 10; }))
        << "dropped " << so(*part, kCam, "dropped");
    part->stop();
    // every sequence number after `first` was either taken or dropped
    EXPECT_EQ(so(*part, kCam, "seq") - first, so(*part, kCam, "frames") - frames0 + so(*part, kCam, "dropped") - dropped0);
    EXPECT_EQ(so(*part, kCam, "late"), 0) << "fresh frames are not late";
  }
  {
    auto part = camera_part("late", "videotestsrc is-live=true ! video/x-raw,format=GRAY8,width=32,height=24,framerate=5/1 ! appsink", 32, 24,
                            "gray8", "          max_age_ms: 1\n");
    ASSERT_TRUE(run_until(*part, [&] { return so(*part, kCam, "late") >= 2; })) << "late " << so(*part, kCam, "late");
    part->stop();
    EXPECT_EQ(so(*part, kCam, "dropped"), 0) << "a slow stream loses no frame";
  }
}

TEST(Camera, PipelinesThatFailToStartAreRetriedNotFatal) {
  for (const char* src : {"nosuchelement ! appsink", "/dev/no_such_camera"}) {
    auto part = camera_part("fail", src, 32, 24, "gray8");
    ASSERT_TRUE(run_until(*part, [&] { return so(*part, kCam, "errors") >= 3; })) << src;
    EXPECT_EQ(so(*part, kCam, "valid"), 0) << src;
    EXPECT_EQ(so(*part, kCam, "frames"), 0) << src;
    const auto t = steady_clock::now();
    part->stop();
    EXPECT_LT(duration_cast<milliseconds>(steady_clock::now() - t).count(), 3000) << src;
    EXPECT_EQ(part->get(kCam).stats().faults, 0u);
  }
}

TEST(Camera, EndOfStreamOrAnErrorDropsValidAndReconnects) {
  const char* sources[] = {
      "videotestsrc num-buffers=30 is-live=true ! video/x-raw,format=GRAY8,width=32,height=24,framerate=100/1 ! appsink",
      "videotestsrc is-live=true ! video/x-raw,format=GRAY8,width=32,height=24,framerate=100/1 ! identity error-after=30 ! appsink"};
  for (const char* src : sources) {
    auto part = camera_part("eos", src, 32, 24, "gray8", "          max_age_ms: 1000\n          backoff_ms: 300\n");
    ASSERT_TRUE(run_until(*part, [&] { return so(*part, kCam, "valid") == 1; })) << src;
    // the end of the stream: invalid at once (not after max_age_ms), then the stream again
    ASSERT_TRUE(run_until(*part, [&] { return so(*part, kCam, "valid") == 0; })) << src;
    EXPECT_GE(so(*part, kCam, "errors"), 1) << src;
    EXPECT_LT(so(*part, kCam, "age_ms"), 1000) << src << ": invalid because the stream ended, not because the frame aged";
    const double seq = so(*part, kCam, "seq");
    ASSERT_TRUE(run_until(*part, [&] { return so(*part, kCam, "valid") == 1 && so(*part, kCam, "reconnects") >= 1; })) << src;
    ASSERT_TRUE(run_until(*part, [&] { return so(*part, kCam, "seq") > seq; })) << src << ": sequence numbers go on after a reconnect";
    part->stop();
    std::ostringstream summary;
    part->print_summary(summary);
    EXPECT_NE(summary.str().find("vision.cam: frames "), std::string::npos) << summary.str();
    EXPECT_NE(summary.str().find("reconnects "), std::string::npos) << summary.str();
  }
}

TEST(Camera, AStalledPipelineIsAbandonedAndReconnectedAndStopIsPrompt) {
  // one frame (the sink does not wait for the source's latency), then the next in 1000 s: a
  // read that blocks
  auto part = camera_part("stall", "videotestsrc is-live=true ! video/x-raw,format=GRAY8,width=32,height=24,framerate=1/1000 ! appsink sync=false", 32,
                          24, "gray8", "          read_timeout_ms: 300\n          max_age_ms: 100\n          stop_timeout_ms: 200\n");
  ASSERT_TRUE(run_until(*part, [&] { return so(*part, kCam, "frames") >= 1; }));
  ASSERT_TRUE(run_until(*part, [&] { return so(*part, kCam, "valid") == 0; })) << "the frame ages: invalid";
  ASSERT_TRUE(run_until(*part, [&] { return so(*part, kCam, "stalls") >= 2 && so(*part, kCam, "frames") >= 2; }))
      << "stalls " << so(*part, kCam, "stalls") << ", frames " << so(*part, kCam, "frames");
  EXPECT_GE(so(*part, kCam, "reconnects"), 1);
  const auto t = steady_clock::now();
  part->stop();  // a capture thread is blocked in read() now
  EXPECT_LT(duration_cast<milliseconds>(steady_clock::now() - t).count(), 3000) << "stop() does not wait for a stalled backend";
}

TEST(Camera, SaysEachStateChangeOnceOnStderr) {
  ::testing::internal::CaptureStderr();
  {
    auto part = camera_part("say", "nosuchelement ! appsink", 32, 24, "gray8");
    ASSERT_TRUE(run_until(*part, [&] { return so(*part, kCam, "errors") >= 4; }));
    part->stop();
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  size_t n = 0;
  for (size_t at = err.find("cannot open"); at != std::string::npos; at = err.find("cannot open", at + 1)) ++n;
  EXPECT_EQ(n, 1u) << err;
  EXPECT_NE(err.find("camera 'vision.cam'"), std::string::npos) << err;
}

TEST(Camera, ControlsTheBackendLacksAreRefusedWithAReason) {
  auto part = camera_part("ctl", "videotestsrc ! video/x-raw,format=GRAY8,width=32,height=24 ! appsink", 32, 24, "gray8",
                          "          gain: 2\n");
  EXPECT_TRUE(mca::test::is_ok(part->set_parameter("vision.cam.exposure", "-1")));
  ASSERT_TRUE(run_until(*part, [&] { return so(*part, kCam, "valid") == 1; }));
  EXPECT_EQ(so(*part, kCam, "gain_applied"), -1) << "the configured gain: refused by the backend";
  EXPECT_EQ(so(*part, kCam, "exposure_applied"), 0) << "no exposure asked";
  const std::string why = part->set_parameter("vision.cam.exposure", "20").message();
  EXPECT_NE(why.find("no exposure control"), std::string::npos) << why;
  EXPECT_NE(part->set_parameter("vision.cam.gain", "3").message().find("no gain control"), std::string::npos);
  EXPECT_TRUE(mca::test::is_ok(part->set_parameter("vision.cam.gain", "-1"))) << "leaving it as it is is always possible";
  part->stop();
}

TEST(Camera, ConfigurationErrorsNameTheProblem) {
  auto msg = [](const std::string& src, const std::string& fmt) {
    try {
      camera_part("bad", src, 32, 24, fmt);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(msg("videotestsrc ! appsink ! fakesink", "gray8").find("does not end in appsink"), std::string::npos);
  EXPECT_NE(msg("videotestsrc ! appsink", "float32").find("gray8, bgr8 or rgb8"), std::string::npos);
  EXPECT_NE(msg("", "gray8").find("'source' is empty"), std::string::npos);
}
