// mcakit's records through their ROS 2 messages (framework/dds/src/record_samples.h): a flat
// record in the layout of vision.PlanOut / vision.MatchesOut (modules/vision/plan_vector.cpp,
// matches_vector.cpp) is written as mcakit_msgs/msg/GraspPlan or StereoMatches, its named
// fields hold the values of their places in the layout, and read back it is the same record.
// One participant writing to itself (loopback configuration, DDS domain 76).
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "record_samples.h"
#include "ros_samples.h"

using namespace mca;
using namespace mca::dds_detail;

namespace {

constexpr size_t kPlan = 1583, kMatches = 61;

struct Loopback {
  dds_entity_t pp = 0, writer = 0, reader = 0;
  explicit Loopback(const dds_topic_descriptor_t* desc) {
    setenv("CYCLONEDDS_URI", ("file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml").c_str(), 1);
    pp = dds_create_participant(76, nullptr, nullptr);
    const dds_entity_t t = dds_create_topic(pp, desc, "rt/mcakit_test/record", nullptr, nullptr);
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
    reader = dds_create_reader(pp, t, q, nullptr);
    writer = dds_create_writer(pp, t, q, nullptr);
    dds_delete_qos(q);
  }
  ~Loopback() { dds_delete(pp); }
  // Waits (on the reader's data, at most 10 s) for the sample and hands it to `check`.
  template <class F>
  bool take(F check) {
    const dds_entity_t ws = dds_create_waitset(pp);
    dds_waitset_attach(ws, dds_create_readcondition(reader, DDS_ANY_STATE), 0);
    dds_waitset_wait(ws, nullptr, 0, DDS_SECS(10));
    dds_delete(ws);
    void* s[1] = {nullptr};
    dds_sample_info_t si;
    if (dds_take(reader, s, &si, 1, 1) != 1) return false;
    if (si.valid_data) check(s[0]);
    dds_return_loan(reader, s, 1);
    return si.valid_data;
  }
};

// A plan of 2 fingers (of 3 places), the second with 5 region points, every value its own.
std::vector<double> flat_plan() {
  std::vector<double> v(kPlan, 0.0);
  v[0] = 42, v[1] = 7.25e9, v[2] = 2, v[3] = 1, v[4] = 0.0612;
  for (int i = 0; i < 9; ++i) v[5 + size_t(i)] = 100 + i;
  for (size_t f = 0; f < 2; ++f) {
    double* o = &v[14 + f * 523];
    o[0] = f == 0 ? 1 : 0;
    for (int k = 1; k <= 9; ++k) o[k] = 1000 * double(f + 1) + k;  // left, right, X, normal
    o[10] = f == 0 ? 3 : 5;
    for (int k = 0; k < 2 * int(o[10]); ++k) o[11 + k] = 10 * double(f + 1) + 0.5 * k;
  }
  return v;
}

TEST(DdsRecordSamples, AGraspPlanIsItsFlatRecordWithNamedFields) {
  Loopback lb(&mcakit_msgs_msg_dds__GraspPlan__desc);
  ASSERT_GT(lb.writer, 0);
  const std::vector<double> v = flat_plan();
  auto scratch = std::make_unique<RecordScratch>();
  ASSERT_EQ(write_record(lb.writer, RemoteType::kGraspPlan, v.data(), "hcs", true, dds_time(), *scratch), DDS_RETCODE_OK);
  std::vector<double> back(kPlan, -1.0);
  ASSERT_TRUE(lb.take([&](const void* s) {
    const auto& m = *static_cast<const mcakit_msgs_msg_dds__GraspPlan_*>(s);
    EXPECT_STREQ(m.header.frame_id, "hcs");
    EXPECT_EQ(m.header.stamp.sec, 7);  // virtual time 7.25 s
    EXPECT_EQ(m.header.stamp.nanosec, 250000000u);
    EXPECT_EQ(m.image_seq, 42u);
    EXPECT_EQ(m.k[0], 100);
    EXPECT_EQ(m.k[8], 108);
    EXPECT_EQ(m.width, 0.0612);
    ASSERT_EQ(m.fingers._length, 2u);
    const auto& f1 = m.fingers._buffer[1];
    EXPECT_FALSE(f1.accepted);
    EXPECT_TRUE(m.fingers._buffer[0].accepted);
    EXPECT_EQ(f1.left.u, 2001);
    EXPECT_EQ(f1.left.v, 2002);
    EXPECT_EQ(f1.right.u, 2003);
    EXPECT_EQ(f1.right.v, 2004);
    EXPECT_EQ(f1.position.x, 2005);
    EXPECT_EQ(f1.position.z, 2007);
    EXPECT_EQ(f1.normal.u, 2008);
    EXPECT_EQ(f1.normal.v, 2009);
    ASSERT_EQ(f1.region._length, 5u);
    EXPECT_EQ(f1.region._buffer[4].u, 24);
    EXPECT_EQ(f1.region._buffer[4].v, 24.5);
    EXPECT_EQ(m.fingers._buffer[0].region._length, 3u);
    const char* why = "";
    EXPECT_TRUE(record_values(RemoteType::kGraspPlan, s, true, back.data(), why)) << why;
  }));
  EXPECT_EQ(back, v);
}

TEST(DdsRecordSamples, AGraspPlanWithMoreFingersThanTheRecordHoldsIsRefused) {
  mcakit_msgs_msg_dds__GraspFinger_ fingers[4]{};
  mcakit_msgs_msg_dds__GraspPlan_ m{};
  m.header.frame_id = const_cast<char*>("hcs");
  m.fingers._buffer = fingers;
  m.fingers._length = m.fingers._maximum = 4;
  std::vector<double> out(kPlan);
  const char* why = "";
  EXPECT_FALSE(record_values(RemoteType::kGraspPlan, &m, true, out.data(), why));
  EXPECT_STREQ(why, "more than 3 fingers");
  m.fingers._length = 1;
  std::vector<mcakit_msgs_msg_dds__ImagePoint_> region(257);
  fingers[0].region._buffer = region.data();
  fingers[0].region._length = 257;
  EXPECT_FALSE(record_values(RemoteType::kGraspPlan, &m, true, out.data(), why));
}

TEST(DdsRecordSamples, StereoMatchesAreTheirFlatRecordWithNamedFields) {
  Loopback lb(&mcakit_msgs_msg_dds__StereoMatches__desc);
  std::vector<double> v(kMatches, 0.0);
  v[0] = 9, v[1] = 3e9, v[2] = 2, v[3] = 2.0;
  for (size_t i = 4; i < 22; ++i) v[i] = double(i);  // K, F
  for (size_t p = 0; p < 2; ++p)
    for (size_t k = 0; k < 13; ++k) v[22 + p * 13 + k] = k == 0 ? 1 : k == 1 ? 0 : 100 * double(p + 1) + double(k);
  auto scratch = std::make_unique<RecordScratch>();
  ASSERT_EQ(write_record(lb.writer, RemoteType::kStereoMatches, v.data(), "head", true, dds_time(), *scratch), DDS_RETCODE_OK);
  std::vector<double> back(kMatches, -1.0);
  ASSERT_TRUE(lb.take([&](const void* s) {
    const auto& m = *static_cast<const mcakit_msgs_msg_dds__StereoMatches_*>(s);
    EXPECT_STREQ(m.header.frame_id, "head");
    EXPECT_EQ(m.header.stamp.sec, 3);
    EXPECT_EQ(m.image_seq, 9u);
    EXPECT_EQ(m.max_deviation, 2.0);
    EXPECT_EQ(m.k[0], 4);
    EXPECT_EQ(m.f[0], 13);
    EXPECT_EQ(m.f[8], 21);
    ASSERT_EQ(m.matches._length, 2u);
    const auto& p = m.matches._buffer[1];
    EXPECT_TRUE(p.accepted);
    EXPECT_EQ(p.status, 0);
    EXPECT_EQ(p.left.u, 202);
    EXPECT_EQ(p.right.v, 205);
    EXPECT_EQ(p.d_l, 206);
    EXPECT_EQ(p.d_r, 207);
    EXPECT_EQ(p.cost, 208);
    EXPECT_EQ(p.score, 209);
    EXPECT_EQ(p.position.x, 210);
    EXPECT_EQ(p.position.z, 212);
    const char* why = "";
    EXPECT_TRUE(record_values(RemoteType::kStereoMatches, s, true, back.data(), why)) << why;
  }));
  EXPECT_EQ(back, v);
}

// On the real clock the stamp is the wall clock of the record's monotonic time, and read back
// it is that monotonic time again (to the clocks' reading jitter).
TEST(DdsRecordSamples, RealClockStampsAreTheWallClockOfTheCapture) {
  Loopback lb(&mcakit_msgs_msg_dds__GraspPlan__desc);
  std::vector<double> v = flat_plan();
  timespec mono, wall;
  clock_gettime(CLOCK_MONOTONIC, &mono);
  clock_gettime(CLOCK_REALTIME, &wall);
  const double mono_ns = double(mono.tv_sec) * 1e9 + double(mono.tv_nsec);
  v[1] = mono_ns - 0.5e9;  // captured half a second ago
  auto scratch = std::make_unique<RecordScratch>();
  ASSERT_EQ(write_record(lb.writer, RemoteType::kGraspPlan, v.data(), "hcs", false, dds_time(), *scratch), DDS_RETCODE_OK);
  ASSERT_TRUE(lb.take([&](const void* s) {
    const auto& m = *static_cast<const mcakit_msgs_msg_dds__GraspPlan_*>(s);
    const double stamp = double(m.header.stamp.sec) + 1e-9 * m.header.stamp.nanosec;
    const double wall_s = double(wall.tv_sec) + 1e-9 * double(wall.tv_nsec);
    EXPECT_NEAR(stamp, wall_s - 0.5, 0.05);
    std::vector<double> back(kPlan);
    const char* why = "";
    ASSERT_TRUE(record_values(RemoteType::kGraspPlan, s, false, back.data(), why));
    EXPECT_NEAR(back[1], v[1], 0.05e9);
  }));
}

}  // namespace
