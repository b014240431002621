// Images as ROS 2 publishers may send them: rows padded past width x pixel size (step longer
// than a row) land in the board row by row without the padding, and big-endian 16-bit data
// (mono16 with is_bigendian 1) lands in the board's own byte order; an image whose step is
// shorter than a row is refused with the reason. A bare Cyclone writer (the wire tests' own
// types) on loopback; domain 86 is this file's.
#include <dds/dds.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <vector>

#include "Image.h"
#include "mca/blackboard.h"
#include "mca/config.h"
#include "mca/dds_bridge.h"
#include "mca/part.h"
#include "mca/remote.h"

namespace fs = std::filesystem;
using namespace mca;
using namespace std::chrono_literals;

const char kConfig[] = R"(part: padded
loops:
  cam: {period: 10ms}
blackboards:
  rgb: {type: image, width: 4, height: 3, format: rgb8}
  depth: {type: image, width: 2, height: 2, format: gray16}
groups:
  cam:
    loop: cam
    modules:
      pid: {type: control.Pid}
remote:
  domain: 86
  subscribe:
    - {topic: mcakit_test/padded, to_blackboard: rgb, type: sensor_msgs/msg/Image, name: c}
    - {topic: mcakit_test/depth, to_blackboard: depth, type: sensor_msgs/msg/Image, name: d}
)";

TEST(RemoteImage, PaddedRowsAndBigEndianDataLandInTheBoard) {
  setenv("CYCLONEDDS_URI", ("file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml").c_str(), 1);
  const fs::path f = fs::temp_directory_path() / ("mca_dds_image_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(f) << kConfig;
  auto part = load_part(f.string());
  fs::remove(f);
  part->use_sim_clock(true);
  DdsBridge bridge(*part);
  const auto* rgb = static_cast<const Blackboard<cv::Mat>*>(part->blackboard("rgb"));
  const auto* depth = static_cast<const Blackboard<cv::Mat>*>(part->blackboard("depth"));
  const double* rejected = part->element("cam.c.so.c_rejected");
  part->start();
  const dds_entity_t pp = dds_create_participant(86, nullptr, nullptr);
  dds_qos_t* q = dds_create_qos();  // ROS 2's default profile
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  auto writer = [&](const char* topic) {
    return dds_create_writer(pp, dds_create_topic(pp, &sensor_msgs_msg_dds__Image__desc, topic, nullptr, nullptr), q, nullptr);
  };
  const dds_entity_t wc = writer("rt/mcakit_test/padded"), wd = writer("rt/mcakit_test/depth");
  dds_delete_qos(q);
  const auto end = std::chrono::steady_clock::now() + 20s;
  auto until = [&](auto done) {
    while (!done() && std::chrono::steady_clock::now() < end) part->run_cycles(1);
    return done();
  };
  auto matched = [](dds_entity_t w) {
    dds_publication_matched_status_t st;
    return dds_get_publication_matched_status(w, &st) == DDS_RETCODE_OK && st.current_count > 0;
  };
  ASSERT_TRUE(until([&] { return matched(wc) && matched(wd); }));
  auto send = [&](dds_entity_t w, uint32_t width, uint32_t height, const char* enc, uint32_t step, uint8_t big,
                  std::vector<uint8_t> data) {
    sensor_msgs_msg_dds__Image_ m{};
    m.header.frame_id = const_cast<char*>("cam");
    m.width = width;
    m.height = height;
    m.encoding = const_cast<char*>(enc);
    m.is_bigendian = big;
    m.step = step;
    m.data._length = m.data._maximum = uint32_t(data.size());
    m.data._buffer = data.data();
    return dds_write(w, &m) == DDS_RETCODE_OK;
  };
  // rgb8 4x3, step 16 (12 bytes of pixels and 4 of padding a row): byte (y, k) = 10 y + k.
  std::vector<uint8_t> padded(16 * 3, 0xee);
  for (int y = 0; y < 3; ++y)
    for (int k = 0; k < 12; ++k) padded[size_t(16 * y + k)] = uint8_t(10 * y + k);
  ASSERT_TRUE(send(wc, 4, 3, "rgb8", 16, 0, padded));
  ASSERT_TRUE(until([&] { return rgb->sequence() == 1; })) << "the padded image did not land";
  {
    auto r = rgb->read();
    ASSERT_TRUE(r);
    EXPECT_EQ(r->at<cv::Vec3b>(0, 0), cv::Vec3b(0, 1, 2));
    EXPECT_EQ(r->at<cv::Vec3b>(1, 3), cv::Vec3b(19, 20, 21));
    EXPECT_EQ(r->at<cv::Vec3b>(2, 3), cv::Vec3b(29, 30, 31));
  }
  // A step shorter than a row: refused.
  ASSERT_TRUE(send(wc, 4, 3, "rgb8", 11, 0, std::vector<uint8_t>(33, 1)));
  ASSERT_TRUE(until([&] { return *rejected == 1.0; }));
  // mono16 2x2, big-endian: pixel values 0x0102, 0x0304, 0x0506, 0x0708.
  ASSERT_TRUE(send(wd, 2, 2, "mono16", 4, 1, {1, 2, 3, 4, 5, 6, 7, 8}));
  ASSERT_TRUE(until([&] { return depth->sequence() == 1; })) << "the big-endian image did not land";
  {
    auto r = depth->read();
    ASSERT_TRUE(r);
    EXPECT_EQ(r->at<uint16_t>(0, 0), 0x0102);
    EXPECT_EQ(r->at<uint16_t>(0, 1), 0x0304);
    EXPECT_EQ(r->at<uint16_t>(1, 1), 0x0708);
  }
  dds_delete(pp);
  part->stop();
}
