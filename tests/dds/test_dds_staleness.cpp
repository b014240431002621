// Staleness and liveness by the sample's own time: a sample whose source time (DDS source
// timestamp, or a JointState's header stamp) is older than max_age on arrival is counted
// stale and never used nor raises `_alive`; `_alive` falls when the newest used sample
// passes max_age; a new publisher whose samples are all refused never raises `_alive`; the
// `_received` element and the summary count the same samples. And a publishing part stopped
// with SIGSTOP between capture and write and continued: no sample captured before the stop is used. Loopback only;
// domains 84 and 85 are this file's.
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "Float64MultiArray.h"  // the wire tests' own idlc types (tests/dds/idl)
#include "JointState.h"
#include "dds/child.h"
#include "mca/config.h"
#include "mca/dds_bridge.h"
#include "mca/part.h"
#include "mca/remote.h"

namespace fs = std::filesystem;
using namespace mca;
using namespace std::chrono_literals;

namespace {

const std::string kUri = "file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml";

std::string write_config(const std::string& text) {
  static int n = 0;
  fs::path p = fs::temp_directory_path() / ("mca_dds_stale_" + std::to_string(::getpid()) + "_" + std::to_string(n++) + ".yaml");
  std::ofstream(p) << text;
  return p.string();
}

const std::string kHead = R"(part: stale
loops:
  fast: {period: 1ms}
groups:
  hand:
    loop: fast
    modules:
      features: {type: tactile.Features}
)";

std::unique_ptr<Part> load_text(const std::string& remote) {
  setenv("CYCLONEDDS_URI", kUri.c_str(), 1);
  const std::string f = write_config(kHead + remote);
  auto part = load_part(f);
  fs::remove(f);
  return part;
}

int64_t wall_ns() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

dds_entity_t ros_default_writer(dds_entity_t pp, const dds_topic_descriptor_t* desc, const char* topic) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  const dds_entity_t w = dds_create_writer(pp, dds_create_topic(pp, desc, topic, nullptr, nullptr), q, nullptr);
  dds_delete_qos(q);
  return w;
}

bool write_array(dds_entity_t w, double v, uint32_t n, dds_time_t source) {
  double values[8] = {v, v, v, v, v, v, v, v};
  std_msgs_msg_dds__Float64MultiArray_ m{};
  m.data._buffer = values;
  m.data._length = m.data._maximum = n;
  return dds_write_ts(w, &m, source) == DDS_RETCODE_OK;
}

bool matched(dds_entity_t w) {
  dds_publication_matched_status_t st;
  return dds_get_publication_matched_status(w, &st) == DDS_RETCODE_OK && st.current_count > 0;
}

template <class F>
bool cycle_until(Part& part, F done) {
  const auto end = std::chrono::steady_clock::now() + 20s;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    part.run_cycles(1);
  }
  return true;
}

}  // namespace

TEST(RemoteStaleness, OldSamplesAreStaleNeverAliveAndAliveFallsWithAge) {
  auto part = load_text(R"(remote:
  domain: 84
  subscribe:
    - {topic: mcakit_test/stale_in, to: "hand.features.si[0:8]", name: s, max_age: 200ms}
    - {topic: mcakit_test/stale_joints, to: "hand.features.si[8:10]", name: j, type: sensor_msgs/msg/JointState, max_age: 200ms}
)");
  part->use_sim_clock(true);
  DdsBridge bridge(*part);
  const double* value = part->element("hand.features.si." + part->get("hand.features").si().element(0).name);
  const double* alive = part->element("hand.s.so.s_alive");
  const double* age = part->element("hand.s.so.s_age_s");
  const double* received = part->element("hand.s.so.s_received");
  const double* stale = part->element("hand.s.so.s_stale");
  const double* rejected = part->element("hand.s.so.s_rejected");
  const double* jstale = part->element("hand.j.so.j_stale");
  const double* jalive = part->element("hand.j.so.j_alive");
  part->start();
  const dds_entity_t pp = dds_create_participant(84, nullptr, nullptr);
  dds_entity_t w = ros_default_writer(pp, &std_msgs_msg_dds__Float64MultiArray__desc, "rt/mcakit_test/stale_in");
  const dds_entity_t jw = ros_default_writer(pp, &sensor_msgs_msg_dds__JointState__desc, "rt/mcakit_test/stale_joints");
  ASSERT_TRUE(cycle_until(*part, [&] { return matched(w) && matched(jw); }));

  ASSERT_TRUE(write_array(w, 1.0, 8, wall_ns() - 3600LL * 1000000000));  // an hour old by its source timestamp
  ASSERT_TRUE(cycle_until(*part, [&] { return *stale == 1.0; }));
  EXPECT_EQ(*alive, 0.0);
  EXPECT_EQ(*value, 0.0) << "a stale sample was used";
  EXPECT_EQ(*received, 1.0);
  sensor_msgs_msg_dds__JointState_ js{};
  double pos[2] = {4, 5};
  js.position._buffer = pos;
  js.position._length = js.position._maximum = 2;
  js.header.stamp.sec = int32_t(wall_ns() / 1000000000 - 3600);  // a header stamp an hour old
  ASSERT_EQ(dds_write(jw, &js), DDS_RETCODE_OK);
  ASSERT_TRUE(cycle_until(*part, [&] { return *jstale == 1.0; }));
  EXPECT_EQ(*jalive, 0.0);

  ASSERT_TRUE(write_array(w, 2.0, 8, wall_ns()));  // fresh
  ASSERT_TRUE(cycle_until(*part, [&] { return *alive == 1.0; }));
  EXPECT_EQ(*value, 2.0);
  // Simulated time: 1 ms a cycle; alive holds until the sample is older than max_age, no longer.
  for (int i = 0; i < 400 && *alive == 1.0; ++i) {
    part->run_cycles(1);
    EXPECT_EQ(*alive, *age <= 0.2 ? 1.0 : 0.0) << "age " << *age;
  }
  EXPECT_EQ(*alive, 0.0);

  // The publisher goes; a new one sends only refused samples: `_alive` stays 0.
  ASSERT_TRUE(write_array(w, 3.0, 8, wall_ns()));
  ASSERT_TRUE(cycle_until(*part, [&] { return *alive == 1.0; }));
  dds_delete(w);
  ASSERT_TRUE(cycle_until(*part, [&] { return *alive == 0.0; })) << "alive did not fall when its publisher went";
  w = ros_default_writer(pp, &std_msgs_msg_dds__Float64MultiArray__desc, "rt/mcakit_test/stale_in");
  ASSERT_TRUE(cycle_until(*part, [&] { return matched(w); }));
  ASSERT_TRUE(write_array(w, 9.0, 7, wall_ns()));  // a wrong size
  ASSERT_TRUE(write_array(w, 9.0, 8, wall_ns() - 1000000000));  // a second old
  ASSERT_TRUE(cycle_until(*part, [&] { return *rejected == 1.0 && *stale == 2.0; }));
  part->run_cycles(20);
  EXPECT_EQ(*alive, 0.0) << "a publisher with only refused samples raised alive";
  EXPECT_EQ(*value, 3.0);
  EXPECT_EQ(*received, 5.0);
  std::ostringstream summary;
  bridge.print_summary(summary);
  EXPECT_NE(summary.str().find("mcakit_test/stale_in (std_msgs/msg/Float64MultiArray, 8 values into hand.features.si[0:8]): "
                               "received 5,"),
            std::string::npos)
      << summary.str();
  dds_delete(pp);
  part->stop();
}

// A publisher process (dds_stop_publisher) that stops (SIGSTOP) between capturing a sample
// and writing it, stays stopped for longer than max_age and is continued (SIGCONT): the
// sample it then writes, captured before the stop, is stale and never used; every sample
// used after the continue was captured after it. Each value is its capture's wall-clock time,
// so what was used is seen from the data itself. The subscription's mailbox is read here
// directly (the part's loops are not started).
TEST(RemoteStaleness, NoSampleFromBeforeASigstopIsUsedAfterSigcont) {
  setenv("CYCLONEDDS_URI", kUri.c_str(), 1);
  auto part = load_text(R"(remote:
  domain: 85
  subscribe:
    - {topic: mcakit_test/stop_out, to: "hand.features.si[0:8]", name: s, max_age: 50ms}
)");
  DdsBridge bridge(*part);
  auto& in = dynamic_cast<RemoteInput&>(part->get("hand.s"));
  mca::test::Child child({STOP_PUBLISHER, "85", "rt/mcakit_test/stop_out", "20"}, {"CYCLONEDDS_URI=" + kUri});
  auto state = [&] {
    std::ifstream f("/proc/" + std::to_string(child.pid()) + "/stat");
    std::string s;
    std::getline(f, s);
    const size_t p = s.rfind(')');
    return p == std::string::npos || p + 2 >= s.size() ? '?' : s[p + 2];
  };
  int64_t last_used = 0;  // the capture time of the newest sample used
  auto take = [&] {
    const double* v = in.mailbox().take();
    if (v) last_used = int64_t(v[0]);
    return v != nullptr;
  };
  const auto end = std::chrono::steady_clock::now() + 60s;
  while (state() != 'T' && std::chrono::steady_clock::now() < end) take();
  ASSERT_EQ(state(), 'T') << "the publisher did not stop itself; its stderr: " << child.err();
  const int64_t stopped = wall_ns();
  // Stopped for 4 max_age (the scenario itself: longer than max_age).
  while (wall_ns() - stopped < 200000000) take();
  EXPECT_GT(last_used, 0) << "no sample used before the stop";
  EXPECT_LT(last_used, stopped);
  const int64_t continued = wall_ns();
  ASSERT_EQ(::kill(child.pid(), SIGCONT), 0);
  int used = 0;
  while (used < 30 && std::chrono::steady_clock::now() < end) {
    if (!take()) continue;
    ++used;
    EXPECT_GE(last_used, continued) << "sample " << used << " used after SIGCONT was captured " << (continued - last_used) / 1e6
                                    << " ms before it";
  }
  EXPECT_EQ(used, 30);
  EXPECT_EQ(in.stale.load(), 1u) << "the sample captured before the stop is not counted stale";
  child.kill_group(SIGKILL);
  child.wait();
}
