// vision.StereoPair on two cameras with skewed timing (videotestsrc at 30 and 10 fps): every
// pair it publishes has capture times within max_skew_ms, the frames without a partner are
// counted, and the modules after it see only pairs. And the loop of cameras and pairing
// allocates nothing after the warm-up.
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>

#include "support/alloc_counter.h"
#include "test_camera_rig.h"

using namespace mca;
using test::run_until;
using test::so;

namespace {
std::string source(int fps, const char* pattern) {
  return std::string("videotestsrc is-live=true pattern=") + pattern + " ! video/x-raw,format=GRAY8,width=64,height=48,framerate=" +
         std::to_string(fps) + "/1 ! appsink";
}

std::string stereo_config(int left_fps, int right_fps, const std::string& pair_params) {
  std::string y = "part: stereo\nloops:\n  vision: {period: 5ms}\nblackboards:\n";
  for (const char* b : {"cam_l", "cam_r", "left", "right"}) y += std::string("  ") + b + ": {type: image, width: 64, height: 48, format: gray8}\n";
  y += "groups:\n  vision:\n    loop: vision\n    modules:\n";
  y += "      cam_l:\n        type: vision.Camera\n        blackboards: {image: cam_l}\n        params: {source: \"" + source(left_fps, "white") + "\"}\n";
  y += "      cam_r:\n        type: vision.Camera\n        blackboards: {image: cam_r}\n        params: {source: \"" + source(right_fps, "black") + "\"}\n";
  y += "      pair:\n        type: vision.StereoPair\n        blackboards: {left_in: cam_l, right_in: cam_r, left: left, right: right}\n";
  y += "        params: {" + pair_params + "}\n";
  return y;
}
}  // namespace

TEST(StereoPair, PairsOnlyFramesWithinTheSkewAndCountsTheRest) {
  auto part = test::part_from_text("stereo", stereo_config(30, 10, "fps: 30"));
  const double limit_ms = 500.0 / 30;
  int checked = 0;
  uint64_t last_left = 0;
  bool all_within = true, sides_right = true, versions_equal = true;
  double seen = 0;
  auto watch = [&] {
    if (so(*part, "vision.pair", "pairs") != seen) {  // a new pair in the cycles just run: the newest one
      seen = so(*part, "vision.pair", "pairs");
      ++checked;
      auto l = part->blackboard_as<cv::Mat>("left").read();
      auto r = part->blackboard_as<cv::Mat>("right").read();
      const double skew = double(r.timestamp().count() - l.timestamp().count()) * 1e-6;
      all_within &= std::fabs(skew) <= limit_ms + 1e-6 && std::fabs(so(*part, "vision.pair", "skew_ms") - skew) < 1e-3;
      sides_right &= cv::mean(*l)[0] > 200 && cv::mean(*r)[0] < 50;  // white left, black right
      versions_equal &= l.sequence() == r.sequence() && l.sequence() > last_left;
      last_left = l.sequence();
    }
    return checked >= 8 && so(*part, "vision.pair", "unpaired_left") >= 4;
  };
  ASSERT_TRUE(run_until(*part, watch, 15000)) << "pairs " << so(*part, "vision.pair", "pairs") << ", unpaired left "
                                              << so(*part, "vision.pair", "unpaired_left") << ", right "
                                              << so(*part, "vision.pair", "unpaired_right");
  part->stop();
  EXPECT_TRUE(all_within) << "a pair whose capture times differ by more than " << limit_ms << " ms";
  EXPECT_TRUE(sides_right) << "the left output shows the left camera, the right the right one";
  EXPECT_TRUE(versions_equal) << "both outputs get one version per pair";
  // the left camera gives 3 frames for each right one: most left frames have no partner
  const double pairs = so(*part, "vision.pair", "pairs"), ul = so(*part, "vision.pair", "unpaired_left");
  EXPECT_GT(ul, pairs) << "pairs " << pairs << ", unpaired left " << ul;
  EXPECT_LE(so(*part, "vision.pair", "unpaired_right"), pairs) << "right frames nearly always find a left partner";
}

TEST(StereoPair, ATighterSkewPairsLess) {
  // at 30 and 20 fps half-period pairing leaves nearly every right frame a partner; a 0.5 ms
  // limit almost none (the two streams' phases are whatever they happen to be)
  auto part = test::part_from_text("stereo_tight", stereo_config(30, 20, "fps: 30, max_skew_ms: 0.5"));
  ASSERT_TRUE(run_until(*part, [&] { return so(*part, "vision.pair", "unpaired_right") >= 10; }, 15000));
  const double pairs = so(*part, "vision.pair", "pairs"), ur = so(*part, "vision.pair", "unpaired_right");
  part->stop();
  EXPECT_LT(pairs, ur) << "pairs " << pairs << ", unpaired right " << ur;
  EXPECT_LE(std::fabs(so(*part, "vision.pair", "skew_ms")), 0.5 + 1e-6);
}

TEST(CameraAllocation, SenseOfCamerasAndPairingAllocatesNothingAfterWarmUp) {
  auto part = test::part_from_text("stereo_alloc", stereo_config(30, 30, "fps: 30"));
  ASSERT_TRUE(run_until(*part, [&] { return so(*part, "vision.pair", "pairs") >= 3; }, 15000));
  const double frames0 = so(*part, "vision.cam_l", "frames"), pairs0 = so(*part, "vision.pair", "pairs");
  uint64_t allocations = 0;
  // counted on this thread, the loop's (simulated clock): only while the loop runs
  ASSERT_TRUE(run_until(*part, [&] {
    test::start_counting_allocations();
    part->run_for(std::chrono::milliseconds(10));
    allocations += test::stop_counting_allocations();
    return so(*part, "vision.cam_l", "frames") >= frames0 + 20 && so(*part, "vision.pair", "pairs") >= pairs0 + 10;
  }, 15000));
  part->stop();
  EXPECT_EQ(allocations, 0u) << "heap allocations in sense() of two cameras and the pairing";
}
