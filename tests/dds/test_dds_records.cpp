// mcakit's records as a ROS 2 node sees them: this program knows nothing of mcakit. It reads
// /grasp/plan (mcakit_msgs/msg/GraspPlan) and /vision/matches (mcakit_msgs/msg/StereoMatches)
// from a running vision part (config/vision_part.yaml) with its own IDL of the mcakit_msgs
// definitions (tests/dds/idl, compiled with idlc) over the Cyclone C API, as rmw_cyclonedds
// would, and checks that the named fields make sense: the finger points inside the image, the
// 3-D points in front of the camera and imaged where the left points are, the stamps near the
// wall clock, the frame id. Loopback only (config/dds/loopback.xml), DDS domain 74, bounded.
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <iostream>
#include <string>

#include "Float64MultiArray.h"
#include "GraspPlan.h"
#include "StereoMatches.h"
#include "dds/child.h"
#include "dds/user_data.h"
#include "type_hash.h"

namespace {

using namespace std::chrono_literals;
using mca::test::Child;
using Clock = std::chrono::steady_clock;

constexpr int kDomain = 74;
constexpr double kWidth = 640, kHeight = 480;  // config/stereo_grasp.yaml's images
const std::string kUriPath = "file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml";

double wall_now_s() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

double seconds(const builtin_interfaces_msg_dds__Time_& t) { return double(t.sec) + 1e-9 * double(t.nanosec); }

bool inside_image(const mcakit_msgs_msg_dds__ImagePoint_& p) { return p.u >= 0 && p.u < kWidth && p.v >= 0 && p.v < kHeight; }

// ROS 2's default QoS: reliable, volatile, keep last 10.
dds_entity_t ros_reader(dds_entity_t pp, const dds_topic_descriptor_t* desc, const char* topic) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  const dds_entity_t r = dds_create_reader(pp, dds_create_topic(pp, desc, topic, nullptr, nullptr), q, nullptr);
  dds_delete_qos(q);
  return r;
}

// Takes samples of `r` until `each` returns true for one of them or `timeout` passed (waiting
// on the reader's data, never sleeping); true when one did.
bool take_until(dds_entity_t pp, dds_entity_t r, std::chrono::milliseconds timeout, const std::function<bool(const void*)>& each) {
  const dds_entity_t ws = dds_create_waitset(pp);
  dds_waitset_attach(ws, dds_create_readcondition(r, DDS_ANY_STATE), 0);
  bool done = false;
  for (const auto end = Clock::now() + timeout; !done && Clock::now() < end;) {
    dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100));
    void* s[8] = {nullptr};
    dds_sample_info_t si[8];
    const int n = dds_take(r, s, si, 8, 8);
    for (int i = 0; i < n && !done; ++i)
      if (si[i].valid_data) done = each(s[i]);
    if (n > 0) dds_return_loan(r, s, n);
  }
  dds_delete(ws);
  return done;
}

// Checks one plan with a grasp (at least two fingers).
void check_plan(const mcakit_msgs_msg_dds__GraspPlan_& m, double received_at) {
  EXPECT_STREQ(m.header.frame_id, "hcs");
  // the left image's capture time, ROS time: the wall clock of a moment just before it arrived
  const double stamp = seconds(m.header.stamp);
  EXPECT_LT(std::abs(received_at - stamp), 10.0) << "stamp " << stamp << " s, received at " << received_at << " s";
  EXPECT_LE(stamp, received_at + 0.05);
  EXPECT_GT(m.image_seq, 0u);
  // a camera matrix: focal lengths, principal point inside the image, no skew, last row 0 0 1
  const double* k = m.k;
  EXPECT_GT(k[0], 100.0);
  EXPECT_GT(k[4], 100.0);
  EXPECT_GT(k[2], 0.0);
  EXPECT_LT(k[2], kWidth);
  EXPECT_GT(k[5], 0.0);
  EXPECT_LT(k[5], kHeight);
  EXPECT_EQ(k[3], 0.0);
  EXPECT_EQ(k[6], 0.0);
  EXPECT_EQ(k[7], 0.0);
  EXPECT_EQ(k[8], 1.0);
  ASSERT_GE(m.fingers._length, 2u);
  ASSERT_LE(m.fingers._length, 3u);
  for (uint32_t i = 0; i < m.fingers._length; ++i) {
    const mcakit_msgs_msg_dds__GraspFinger_& f = m.fingers._buffer[i];
    SCOPED_TRACE("finger " + std::to_string(i));
    EXPECT_TRUE(inside_image(f.left)) << f.left.u << ", " << f.left.v;
    EXPECT_TRUE(inside_image(f.right)) << f.right.u << ", " << f.right.v;
    EXPECT_NEAR(std::hypot(f.normal.u, f.normal.v), 1.0, 1e-6);
    ASSERT_GT(f.region._length, 0u);
    EXPECT_LE(f.region._length, 256u);
    double nearest = 1e9;
    for (uint32_t r = 0; r < f.region._length; ++r) {
      EXPECT_TRUE(inside_image(f.region._buffer[r]));
      nearest = std::min(nearest, std::hypot(f.region._buffer[r].u - f.left.u, f.region._buffer[r].v - f.left.v));
    }
    EXPECT_LT(nearest, 10.0) << "the left grasp point is not on its region";
    if (!f.accepted) continue;
    // in front of the head, 0.2 .. 10 m (the matcher's depth range), and imaged at the left point
    EXPECT_GT(f.position.z, 0.2);
    EXPECT_LT(f.position.z, 10.0);
    const double u = k[0] * f.position.x / f.position.z + k[1] * f.position.y / f.position.z + k[2];
    const double v = k[4] * f.position.y / f.position.z + k[5];
    EXPECT_LT(std::hypot(u - f.left.u, v - f.left.v), 5.0) << "X projects to " << u << ", " << v;
  }
  const auto& a = m.fingers._buffer[0].position;
  const auto& b = m.fingers._buffer[1].position;
  EXPECT_NEAR(m.width, std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z)), 1e-9);
}

void check_matches(const mcakit_msgs_msg_dds__StereoMatches_& m, double received_at) {
  EXPECT_STREQ(m.header.frame_id, "hcs");
  EXPECT_LT(std::abs(received_at - seconds(m.header.stamp)), 10.0);
  EXPECT_GT(m.image_seq, 0u);
  EXPECT_GT(m.max_deviation, 0.0);
  EXPECT_EQ(m.k[8], 1.0);
  double f_norm = 0;
  for (double v : m.f) f_norm += v * v;
  EXPECT_GT(f_norm, 0.0) << "no fundamental matrix";
  ASSERT_GE(m.matches._length, 2u);
  for (uint32_t i = 0; i < m.matches._length; ++i) {
    const mcakit_msgs_msg_dds__StereoMatch_& p = m.matches._buffer[i];
    SCOPED_TRACE("match " + std::to_string(i));
    EXPECT_TRUE(inside_image(p.left));
    EXPECT_NEAR(p.cost, p.d_l * p.d_l + p.d_r * p.d_r, 1e-9);  // eq. 13
    if (p.accepted) {
      EXPECT_LE(p.d_l, m.max_deviation);  // eq. 12
      EXPECT_LE(p.d_r, m.max_deviation);
      EXPECT_EQ(p.status, 0);  // STATUS_OK
      EXPECT_TRUE(inside_image(p.right));
      EXPECT_GT(p.position.z, 0.2);
    } else {
      EXPECT_NE(p.status, 0);
    }
  }
}

TEST(DdsRecords, GraspPlanAndStereoMatchesFromTheVisionPartHaveNamedFields) {
  Child vision({MCA_TOOL, "run", "config/vision_part.yaml", "--domain", std::to_string(kDomain), "--duration", "150s", "--set",
                "vision.overlay.every_n=0"},
               {"CYCLONEDDS_URI=" + kUriPath});
  ASSERT_TRUE(vision.wait_for("mca: running", 90000ms)) << vision.err();
  setenv("CYCLONEDDS_URI", kUriPath.c_str(), 1);
  const dds_entity_t pp = dds_create_participant(kDomain, nullptr, nullptr);
  ASSERT_GT(pp, 0);
  const dds_entity_t plan = ros_reader(pp, &mcakit_msgs_msg_dds__GraspPlan__desc, "rt/grasp/plan");
  const dds_entity_t matches = ros_reader(pp, &mcakit_msgs_msg_dds__StereoMatches__desc, "rt/vision/matches");
  const dds_entity_t flat = ros_reader(pp, &std_msgs_msg_dds__Float64MultiArray__desc, "rt/grasp/plan_flat");

  // plans come every vision cycle; the first ones of a start may have no grasp yet
  uint64_t seq = 0;
  bool checked = false;
  ASSERT_TRUE(take_until(pp, plan, 60000ms, [&](const void* s) {
    const auto& m = *static_cast<const mcakit_msgs_msg_dds__GraspPlan_*>(s);
    EXPECT_GE(m.image_seq, seq) << "plans out of order";
    seq = m.image_seq;
    if (m.fingers._length < 2) return false;
    check_plan(m, wall_now_s());
    const auto& f = m.fingers._buffer[0];
    std::cout << "GraspPlan image_seq " << m.image_seq << ", stamp " << m.header.stamp.sec << "." << m.header.stamp.nanosec
              << ", k " << m.k[0] << " " << m.k[2] << " " << m.k[5] << ", width " << m.width << ", " << m.fingers._length
              << " fingers; the first: accepted " << f.accepted << ", left " << f.left.u << " " << f.left.v << ", right "
              << f.right.u << " " << f.right.v << ", position " << f.position.x << " " << f.position.y << " " << f.position.z
              << ", normal " << f.normal.u << " " << f.normal.v << ", " << f.region._length << " region points, the first "
              << f.region._buffer[0].u << " " << f.region._buffer[0].v << "\n";
    return checked = true;
  })) << vision.err();
  EXPECT_TRUE(checked);
  ASSERT_TRUE(take_until(pp, matches, 30000ms, [&](const void* s) {
    const auto& m = *static_cast<const mcakit_msgs_msg_dds__StereoMatches_*>(s);
    if (m.matches._length < 2) return false;
    check_matches(m, wall_now_s());
    return true;
  })) << vision.err();
  // the flat form stays: the same record as 1583 doubles, its first the image's sequence number
  ASSERT_TRUE(take_until(pp, flat, 30000ms, [&](const void* s) {
    const auto& m = *static_cast<const std_msgs_msg_dds__Float64MultiArray_*>(s);
    EXPECT_EQ(m.data._length, 1583u);
    return m.data._length == 1583 && m.data._buffer[0] > 0;
  })) << vision.err();
  // the endpoints carry the records' type hashes, as rmw_cyclonedds (Jazzy) puts them
  for (const char* t : {"mcakit_msgs/msg/GraspPlan", "mcakit_msgs/msg/StereoMatches"}) {
    const std::string topic = t == std::string("mcakit_msgs/msg/GraspPlan") ? "rt/grasp/plan" : "rt/vision/matches";
    const std::string user = mca::test::writer_user_data(pp, topic, 20000ms);
    EXPECT_NE(user.find("typehash=" + mca::dds_detail::rihs01(t) + ";"), std::string::npos) << topic << ": " << user;
  }
  dds_delete(pp);
  vision.kill_group(SIGINT);
  EXPECT_EQ(vision.wait(30000ms), 0) << vision.err();
  EXPECT_NE(vision.out().find("publish   rt/grasp/plan (mcakit_msgs/msg/GraspPlan, 1583 values from link.plan_out.so)"),
            std::string::npos)
      << vision.out();
  EXPECT_NE(vision.out().find("publish   rt/vision/matches (mcakit_msgs/msg/StereoMatches, 61 values from link.matches_out.so)"),
            std::string::npos)
      << vision.out();
}

}  // namespace
