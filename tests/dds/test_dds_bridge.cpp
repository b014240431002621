// mcakit::dds in one process: a part publishes a vector and subscribes to the same topic
// (Cyclone delivers within the participant), so a sample goes through the whole remote edge -
// tap, publishing thread, DDS, listener, mailbox, subscription module, edge into the target.
// The loop allocates nothing while it does (counted on the loop's thread: the simulated clock
// runs the loop on this one), and never calls DDS.
#include <dds/dds.h>
#include <gtest/gtest.h>

#include "support/status_assert.h"
#include <opencv2/core.hpp>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sched.h>
#include <time.h>
#include <unistd.h>

#include "mca/config.h"
#include "mca/dds_bridge.h"
#include "mca/part.h"
#include "mca/remote.h"
#include "support/alloc_counter.h"
#include "support/slowdown.h"
#include "Image.h"  // the wire tests' own idlc types (tests/dds/idl), for a bare Cyclone writer

namespace fs = std::filesystem;
using namespace mca;
using namespace std::chrono_literals;

namespace {

std::unique_ptr<Part> load_text(const std::string& text) {
  fs::path p = fs::temp_directory_path() / ("mca_dds_bridge_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(p) << text;
  auto part = load_part(p.string());
  fs::remove(p);
  return part;
}

// A part (simulated clock, CYCLONEDDS_URI on loopback) whose hand.features.si[0:8] go out on
// rt/<topic> and come back into hand.features.si[8:16] through the subscription `back`.
std::unique_ptr<Part> echo_part(const std::string& name, int domain, const std::string& topic) {
  setenv("CYCLONEDDS_URI", ("file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml").c_str(), 1);
  auto part = load_text("part: " + name + R"(
loops:
  fast: {period: 1ms}
groups:
  hand:
    loop: fast
    modules:
      features: {type: tactile.Features}
remote:
  domain: )" + std::to_string(domain) + R"(
  publish:
    - {topic: )" + topic + R"(, from: "hand.features.si[0:8]"}
  subscribe:
    - {topic: )" + topic + R"(, to: "hand.features.si[8:16]", name: back, max_age: 1s}
)");
  part->use_sim_clock(true);
  return part;
}

TEST(DdsBridge, LoopbackRemoteEdgeCyclesWithoutHeapAllocation) {
  auto part = echo_part("loopback", 63, "mcakit_test/loopback");
  DdsBridge bridge(*part);
  const DataVector& si = part->get("hand.features").si();
  const std::string first = si.element(0).name;
  const double* alive = part->element("hand.back.so.back_alive");
  part->start();
  bridge.start();
  // warm-up: until the value came back through DDS (a signal, bounded in wall time)
  ASSERT_TRUE(mca::test::is_ok(part->set_value("hand.features.si." + first, 5.0)));
  const auto end = std::chrono::steady_clock::now() + 20s;
  while (!(si[8] == 5.0) && std::chrono::steady_clock::now() < end) part->run_cycles(1);
  ASSERT_EQ(si[8], 5.0) << "nothing came back through DDS";
  EXPECT_EQ(*alive, 1.0);
  ASSERT_TRUE(mca::test::is_ok(part->set_value("hand.features.si." + first, 6.0)));
  part->run_cycles(10);
  const auto& in = dynamic_cast<const RemoteInput&>(part->get("hand.back"));
  const uint64_t before = in.received.load();
  test::start_counting_allocations();
  for (int k = 0; k < 1000; ++k) part->run_cycles(1);
  const uint64_t during = test::stop_counting_allocations();
  EXPECT_EQ(during, 0u) << "heap allocations on the loop's thread during 1000 cycles with remote edges";
  // samples kept flowing meanwhile (DDS threads) - until the loop is done they may lag
  while (in.received.load() == before && std::chrono::steady_clock::now() < end) part->run_cycles(1);
  EXPECT_GT(in.received.load(), before);
  bridge.stop();
  part->stop();
  std::ostringstream s;
  bridge.print_summary(s);
  EXPECT_NE(s.str().find("publish   rt/mcakit_test/loopback (std_msgs/msg/Float64MultiArray, 8 values"), std::string::npos) << s.str();
  EXPECT_NE(s.str().find("rejected 0 of a wrong size and 0 with NaN/inf"), std::string::npos) << s.str();
}

// An image board published and subscribed again into a second board of the same part: the
// pixels come back unchanged through tap, publishing thread, DDS, listener, mailbox and the
// image subscription module, and the loop allocates nothing while images flow.
TEST(DdsBridge, LoopbackImageIntoABlackboardWithoutHeapAllocation) {
  setenv("CYCLONEDDS_URI", ("file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml").c_str(), 1);
  const std::string src = MCA_SOURCE_DIR;
  auto part = load_text(R"(part: image_loop
loops:
  vision: {period: 33ms}
blackboards:
  left_image:  {type: image, width: 640, height: 480, format: gray8}
  right_image: {type: image, width: 640, height: 480, format: gray8}
  back_image:  {type: image, width: 640, height: 480, format: gray8}
groups:
  vision:
    loop: vision
    modules:
      head:
        type: sim.StereoScene
        params: {scene: )" + src + R"(/config/scenes/two_objects.yaml, rig: )" + src + R"(/config/calib/sim_rig.yaml, noise_sigma: 0}
        blackboards: {left: left_image, right: right_image}
remote:
  domain: 72
  publish:
    - {topic: mcakit_test/image_loop, from_blackboard: left_image, type: sensor_msgs/msg/Image}
  subscribe:
    - {topic: mcakit_test/image_loop, to_blackboard: back_image, type: sensor_msgs/msg/Image, name: back, max_age: 1s}
)");
  part->use_sim_clock(true);
  DdsBridge bridge(*part);
  const auto* left = static_cast<const Blackboard<cv::Mat>*>(part->blackboard("left_image"));
  const auto* back = static_cast<const Blackboard<cv::Mat>*>(part->blackboard("back_image"));
  EXPECT_EQ(back->writer, "vision.back");
  const double* alive = part->element("vision.back.so.back_alive");
  const double* rejected = part->element("vision.back.so.back_rejected");
  part->start();
  bridge.start();
  // warm-up: until an image came back through DDS (a signal, bounded in wall time)
  const auto end = std::chrono::steady_clock::now() + 20s;
  while (back->sequence() == 0 && std::chrono::steady_clock::now() < end) part->run_cycles(1);
  ASSERT_GT(back->sequence(), 0u) << "no image came back through DDS";
  EXPECT_EQ(*alive, 1.0);
  EXPECT_EQ(*rejected, 0.0);
  {
    auto a = left->read(), b = back->read();
    ASSERT_TRUE(a && b);
    ASSERT_EQ(b->size(), a->size());
    ASSERT_EQ(b->type(), CV_8UC1);
    EXPECT_EQ(cv::norm(*a, *b, cv::NORM_INF), 0.0) << "the image came back changed";
    EXPECT_GT(cv::countNonZero(*b > 128), 1000) << "the objects of the scene are not in the image that came back";
  }
  const auto& in = dynamic_cast<const RemoteBoardInput&>(part->get("vision.back"));
  const uint64_t before = back->sequence();
  test::start_counting_allocations();
  for (int k = 0; k < 1000; ++k) part->run_cycles(1);
  const uint64_t during = test::stop_counting_allocations();
  EXPECT_EQ(during, 0u) << "heap allocations on the loop's thread during 1000 cycles with an image subscription";
  while (back->sequence() == before && std::chrono::steady_clock::now() < end) part->run_cycles(1);
  EXPECT_GT(back->sequence(), before) << "images stopped coming back";
  EXPECT_EQ(in.rejected.load(), 0u);
  bridge.stop();
  part->stop();
  std::ostringstream s;
  bridge.print_summary(s);
  EXPECT_NE(s.str().find("subscribe rt/mcakit_test/image_loop (sensor_msgs/msg/Image, into blackboard back_image, 640x480 mono8): received"),
            std::string::npos) << s.str();
  EXPECT_NE(s.str().find("rejected 0 not fitting the board"), std::string::npos) << s.str();
}

// A bare Cyclone writer (no mcakit) sends images to a part's image subscription: one that fits
// the board lands in it; a wrong width, a wrong encoding and short data are counted in
// _rejected and never copied; a good one after them lands again.
TEST(DdsBridge, ImagesThatDoNotFitTheBoardAreRejected) {
  setenv("CYCLONEDDS_URI", ("file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml").c_str(), 1);
  auto part = load_text(R"(part: image_in
loops:
  cam: {period: 10ms}
blackboards:
  cam_image: {type: image, width: 8, height: 4, format: rgb8}
groups:
  cam:
    loop: cam
    modules:
      pid: {type: control.Pid}
remote:
  domain: 73
  subscribe:
    - {topic: mcakit_test/image_in, to_blackboard: cam_image, type: sensor_msgs/msg/Image, name: cam}
)");
  part->use_sim_clock(true);
  DdsBridge bridge(*part);
  const auto* board = static_cast<const Blackboard<cv::Mat>*>(part->blackboard("cam_image"));
  const auto& in = dynamic_cast<const RemoteBoardInput&>(part->get("cam.cam"));
  const double* received = part->element("cam.cam.so.cam_received");
  const double* rejected = part->element("cam.cam.so.cam_rejected");
  part->start();
  bridge.start();

  const dds_entity_t pp = dds_create_participant(73, nullptr, nullptr);
  ASSERT_GT(pp, 0);
  const dds_entity_t tp = dds_create_topic(pp, &sensor_msgs_msg_dds__Image__desc, "rt/mcakit_test/image_in", nullptr, nullptr);
  dds_qos_t* q = dds_create_qos();  // ROS 2's default QoS: reliable, volatile, keep last 10
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  const dds_entity_t w = dds_create_writer(pp, tp, q, nullptr);
  dds_delete_qos(q);
  ASSERT_GT(w, 0);
  const auto end = std::chrono::steady_clock::now() + 20s;
  while (!bridge.all_matched() && std::chrono::steady_clock::now() < end) part->run_cycles(1);
  ASSERT_TRUE(bridge.all_matched()) << "the part's reader did not match the bare writer";
  for (;;) {  // and the writer sees the reader (so that nothing written is lost)
    dds_publication_matched_status_t st;
    ASSERT_EQ(dds_get_publication_matched_status(w, &st), DDS_RETCODE_OK);
    if (st.current_count > 0) break;
    ASSERT_LT(std::chrono::steady_clock::now(), end) << "the bare writer did not match the part's reader";
    part->run_cycles(1);
  }

  auto send = [&](uint32_t width, uint32_t height, const char* encoding, uint32_t step, std::vector<uint8_t> data) {
    sensor_msgs_msg_dds__Image_ m{};
    m.header.frame_id = const_cast<char*>("cam");
    m.width = width;
    m.height = height;
    m.encoding = const_cast<char*>(encoding);
    m.step = step;
    m.data._length = m.data._maximum = uint32_t(data.size());
    m.data._buffer = data.data();
    ASSERT_EQ(dds_write(w, &m), DDS_RETCODE_OK);
  };
  auto pattern = [](uint8_t seed, size_t n) {
    std::vector<uint8_t> v(n);
    for (size_t k = 0; k < n; ++k) v[k] = uint8_t(seed + k);
    return v;
  };
  auto wait_sequence = [&](uint64_t seq) {
    while (board->sequence() < seq && std::chrono::steady_clock::now() < end) part->run_cycles(1);
    return board->sequence() == seq;
  };
  const size_t n = 8 * 4 * 3;
  send(8, 4, "rgb8", 24, pattern(1, n));
  ASSERT_TRUE(wait_sequence(1)) << "the good image did not land in the board";
  {
    auto r = board->read();
    ASSERT_TRUE(r);
    EXPECT_EQ(r->at<cv::Vec3b>(0, 0), cv::Vec3b(1, 2, 3));
    EXPECT_EQ(r->at<cv::Vec3b>(3, 7), cv::Vec3b(94, 95, 96));
  }
  EXPECT_EQ(*received, 1.0);
  EXPECT_EQ(*rejected, 0.0);
  send(7, 4, "rgb8", 21, pattern(50, 7 * 4 * 3));   // a wrong width
  send(8, 4, "bgr8", 24, pattern(60, n));           // a wrong encoding (the board is rgb8)
  send(8, 4, "rgb8", 24, pattern(70, n - 1));       // short data
  send(8, 4, "rgb8", 24, pattern(9, n));            // good again
  ASSERT_TRUE(wait_sequence(2)) << "the good image after the bad ones did not land (sequence " << board->sequence() << ")";
  part->run_cycles(1);
  EXPECT_EQ(in.received.load(), 5u);
  EXPECT_EQ(in.rejected.load(), 3u);
  EXPECT_EQ(*rejected, 3.0);
  EXPECT_EQ(*received, 5.0);  // every image that arrived, as the summary counts them
  EXPECT_EQ(board->sequence(), 2u) << "a rejected image was copied into the board";
  {
    auto r = board->read();
    ASSERT_TRUE(r);
    EXPECT_EQ(r->at<cv::Vec3b>(0, 0), cv::Vec3b(9, 10, 11));
    EXPECT_EQ(r->at<cv::Vec3b>(3, 7), cv::Vec3b(102, 103, 104));
  }
  dds_delete(pp);
  bridge.stop();
  part->stop();
  std::ostringstream s;
  bridge.print_summary(s);
  EXPECT_NE(s.str().find("subscribe rt/mcakit_test/image_in (sensor_msgs/msg/Image, into blackboard cam_image, 8x4 rgb8): "
                         "received 5, rejected 3 not fitting the board"),
            std::string::npos) << s.str();
}

// The publishing thread polls around the moment a sample is due (DdsBridge's cycle-synchronous
// hand-over). Polling must give the CPU away: when the loop's thread wakes on the CPU where the
// publisher polls, the loop runs at once and its sample is met while polling. A poll that kept
// the CPU would hold the loop's cycle back until the polling window ended, and then it met no
// sample at all (seen in bench_dds: a third of the cycles waited up to 50 us for it).
// Here the loop's thread (this one) and the publishing thread share one CPU at the same
// SCHED_FIFO priority, so that other work on the machine cannot come between them and neither
// preempts the other: the loop runs while the publisher polls only if the poll yields.
TEST(DdsBridge, PollingGivesTheCpuToTheLoopSharingIt) {
  auto part = echo_part("one_cpu", 62, "mcakit_test/one_cpu");  // simulated clock: the loop's cycles run on this thread, one per real millisecond below
  DdsBridge bridge(*part);    // Cyclone's threads: normal scheduling, any CPU
  cpu_set_t all, one;
  ASSERT_EQ(sched_getaffinity(0, sizeof all, &all), 0);
  CPU_ZERO(&one);
  CPU_SET(sched_getcpu(), &one);
  ASSERT_EQ(sched_setaffinity(0, sizeof one, &one), 0);
  sched_param normal{}, fifo{};
  fifo.sched_priority = 10;
  ASSERT_EQ(sched_setscheduler(0, SCHED_FIFO, &fifo), 0)
      << "this test needs SCHED_FIFO (root or CAP_SYS_NICE): " << std::strerror(errno);
  part->start();
  bridge.start();  // the publishing thread inherits the CPU and the priority
  const auto end = std::chrono::steady_clock::now() + test::scaled(20s);
  timespec next;
  auto one_cycle = [&] {  // a 1 kHz loop on the real clock, as a deployed part's (slower under a sanitizer)
    next.tv_nsec += 1000000 * test::kSlowdown;
    if (next.tv_nsec >= 1000000000) next.tv_nsec -= 1000000000, ++next.tv_sec;
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
    }
    part->run_cycles(1);
  };
  clock_gettime(CLOCK_MONOTONIC, &next);
  while (!bridge.all_matched() && std::chrono::steady_clock::now() < end) one_cycle();
  const bool matched = bridge.all_matched();
  const DdsBridge::HandOver before = bridge.hand_over();
  for (int k = 0; matched && k < 400; ++k) one_cycle();
  const DdsBridge::HandOver after = bridge.hand_over();
  sched_setscheduler(0, SCHED_OTHER, &normal);
  sched_setaffinity(0, sizeof all, &all);
  bridge.stop();
  part->stop();
  ASSERT_TRUE(matched) << "the loopback endpoints did not match";
  const uint64_t polled = after.polled - before.polled, woken = after.woken - before.woken;
  std::printf("of 400 samples the publishing thread met %llu while polling, %llu after a sleep\n", (unsigned long long)polled,
              (unsigned long long)woken);
  // A poll that keeps the CPU meets none here; one that yields meets most.
  EXPECT_GE(polled, 200u) << "of 400 samples the publishing thread met " << polled << " while polling and " << woken
                          << " after a sleep";
}

}  // namespace
