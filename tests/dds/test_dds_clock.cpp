// /clock and ROS time on the simulated clock, as a ROS 2 node sees them (this program's own
// IDL of rosgraph_msgs/msg/Clock and sensor_msgs/msg/JointState over the Cyclone C API): a
// part run with --sim-clock and remote.publish_clock publishes its virtual time on /clock, and
// the header stamps of its messages are that virtual time, while the DDS source timestamps
// stay the wall clock (as rmw_cyclonedds writes them under sim time). Loopback, domain 75.
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "Clock.h"
#include "JointState.h"
#include "dds/child.h"
#include "dds/user_data.h"

namespace {

using namespace std::chrono_literals;
using mca::test::Child;
using Steady = std::chrono::steady_clock;

constexpr int kDomain = 75;

double seconds(const builtin_interfaces_msg_dds__Time_& t) { return double(t.sec) + 1e-9 * double(t.nanosec); }

double wall_now_s() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

TEST(DdsClock, ClockAndStampsFollowVirtualTimeUnderSimClock) {
  const std::string uri = "file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml";
  // virtual time runs as fast as the part can: a duration it does not reach while we read
  Child part({MCA_TOOL, "run", "config/tests/dds_clock.yaml", "--sim-clock", "--duration", "100000s"}, {"CYCLONEDDS_URI=" + uri});
  ASSERT_TRUE(part.wait_for("publishing the part's ROS time on /clock (virtual time", 30000ms)) << part.err();
  setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  const dds_entity_t pp = dds_create_participant(kDomain, nullptr, nullptr);
  ASSERT_GT(pp, 0);
  // rclcpp's ClockQoS: best effort, keep last 1
  dds_qos_t* cq = dds_create_qos();
  dds_qset_reliability(cq, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(cq, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t clock =
      dds_create_reader(pp, dds_create_topic(pp, &rosgraph_msgs_msg_dds__Clock__desc, "rt/clock", nullptr, nullptr), cq, nullptr);
  dds_delete_qos(cq);
  const dds_entity_t joints = dds_create_reader(
      pp, dds_create_topic(pp, &sensor_msgs_msg_dds__JointState__desc, "rt/mcakit_test/clock_joints", nullptr, nullptr), nullptr, nullptr);
  ASSERT_GT(clock, 0);
  ASSERT_GT(joints, 0);
  const dds_entity_t ws = dds_create_waitset(pp);
  dds_waitset_attach(ws, dds_create_readcondition(clock, DDS_ANY_STATE), 0);
  dds_waitset_attach(ws, dds_create_readcondition(joints, DDS_ANY_STATE), 1);
  std::vector<double> clocks, stamps;
  std::vector<double> sources;  // the joints' DDS source timestamps (s)
  auto take = [&] {
    dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100));
    void* s[8] = {nullptr};
    dds_sample_info_t si[8];
    int n = dds_take(clock, s, si, 8, 8);
    for (int i = 0; i < n; ++i)
      if (si[i].valid_data) clocks.push_back(seconds(static_cast<rosgraph_msgs_msg_dds__Clock_*>(s[i])->clock));
    if (n > 0) dds_return_loan(clock, s, n);
    n = dds_take(joints, s, si, 8, 8);
    for (int i = 0; i < n; ++i) {
      if (!si[i].valid_data) continue;
      const auto* m = static_cast<sensor_msgs_msg_dds__JointState_*>(s[i]);
      EXPECT_STREQ(m->header.frame_id, "pads");
      stamps.push_back(seconds(m->header.stamp));
      sources.push_back(1e-9 * double(si[i].source_timestamp));
    }
    if (n > 0) dds_return_loan(joints, s, n);
  };
  for (const auto end = Steady::now() + 60s; (clocks.size() < 5 || stamps.size() < 5) && Steady::now() < end;) take();
  const double stamps_until = wall_now_s();
  ASSERT_GE(clocks.size(), 5u) << part.err();
  ASSERT_GE(stamps.size(), 5u) << part.err();
  // more /clock after the last stamp seen: every stamp taken so far lies at or before the
  // part's newest time (the second /clock taken from here on was written after them; the
  // stamps taken meanwhile may be newer than it, and are not judged)
  const size_t seen = clocks.size(), judged = stamps.size();
  for (const auto end = Steady::now() + 20s; clocks.size() < seen + 2 && Steady::now() < end;) take();
  ASSERT_GE(clocks.size(), seen + 2) << part.err();
  const double wall = wall_now_s();
  for (size_t i = 0; i < clocks.size(); ++i) {
    EXPECT_GE(clocks[i], 0.0);
    EXPECT_LT(clocks[i], 100000.0) << "/clock is not virtual time (the wall clock is " << wall << " s)";
    if (i > 0) {
      EXPECT_GT(clocks[i], clocks[i - 1]) << "/clock went backwards or stood still";
    }
  }
  for (size_t i = 0; i < stamps.size(); ++i) {
    EXPECT_GT(stamps[i], 0.0);
    if (i < judged) EXPECT_LE(stamps[i], clocks.back() + 0.001) << "a stamp ahead of the part's /clock";
    if (i > 0) {
      EXPECT_GE(stamps[i], stamps[i - 1]);
    }
    // the DDS source timestamp: the wall clock of the write, as ROS 2 writes it
    EXPECT_LT(std::abs(sources[i] - stamps_until), 60.0) << "source timestamp " << sources[i] << " s";
  }
  EXPECT_GT(stamps.back(), stamps.front()) << "the stamps did not follow the virtual time";
  // rosgraph_msgs/msg/Clock's hash as rosidl publishes it, and the mark of virtual-time stamps
  const std::string user = mca::test::writer_user_data(pp, "rt/clock", 20000ms);
  EXPECT_NE(user.find("typehash=RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564;"), std::string::npos)
      << user;
  EXPECT_NE(user.find("clock=sim;"), std::string::npos) << user;
  dds_delete(pp);
  part.kill_group(SIGINT);
  EXPECT_EQ(part.wait(30000ms), 0) << part.err();
  EXPECT_NE(part.out().find("publish   rt/clock (rosgraph_msgs/msg/Clock, virtual time): "), std::string::npos) << part.out();
}

}  // namespace

namespace {

// On the real clock /clock is the wall clock (ROS time without sim time), every cycle.
TEST(DdsClock, ClockIsTheWallClockOnTheRealClock) {
  const std::string uri = "file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml";
  Child part({MCA_TOOL, "run", "config/tests/dds_clock.yaml", "--domain", "77", "--duration", "60s"}, {"CYCLONEDDS_URI=" + uri});
  ASSERT_TRUE(part.wait_for("mca: running", 30000ms)) << part.err();
  setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  const dds_entity_t pp = dds_create_participant(77, nullptr, nullptr);
  const dds_entity_t clock =
      dds_create_reader(pp, dds_create_topic(pp, &rosgraph_msgs_msg_dds__Clock__desc, "rt/clock", nullptr, nullptr), nullptr, nullptr);
  const dds_entity_t ws = dds_create_waitset(pp);
  dds_waitset_attach(ws, dds_create_readcondition(clock, DDS_ANY_STATE), 0);
  std::vector<double> clocks, walls;
  for (const auto end = Steady::now() + 30s; clocks.size() < 5 && Steady::now() < end;) {
    dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100));
    void* s[8] = {nullptr};
    dds_sample_info_t si[8];
    const int n = dds_take(clock, s, si, 8, 8);
    for (int i = 0; i < n; ++i)
      if (si[i].valid_data) {
        clocks.push_back(seconds(static_cast<rosgraph_msgs_msg_dds__Clock_*>(s[i])->clock));
        walls.push_back(wall_now_s());
      }
    if (n > 0) dds_return_loan(clock, s, n);
  }
  ASSERT_GE(clocks.size(), 5u) << part.err();
  for (size_t i = 0; i < clocks.size(); ++i) {
    EXPECT_LE(clocks[i], walls[i] + 0.01) << "/clock ahead of the wall clock";
    EXPECT_GT(clocks[i], walls[i] - 5.0) << "/clock is not the wall clock";
    if (i > 0) {
      EXPECT_GT(clocks[i], clocks[i - 1]);
    }
  }
  const std::string user = mca::test::writer_user_data(pp, "rt/clock", 20000ms);
  EXPECT_NE(user.find("typehash=RIHS01_"), std::string::npos) << user;
  EXPECT_EQ(user.find("clock=sim;"), std::string::npos) << user;  // its stamps are the wall clock's
  dds_delete(pp);
  part.kill_group(SIGINT);
  EXPECT_EQ(part.wait(30000ms), 0) << part.err();
  EXPECT_NE(part.out().find("publish   rt/clock (rosgraph_msgs/msg/Clock, the wall clock): "), std::string::npos) << part.out();
}

}  // namespace
