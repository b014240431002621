// QoS and domain as a ROS 2 user meets them: a subscription's default QoS matches writers with
// ROS 2's default and sensor-data profiles (bare Cyclone writers with those profiles, the
// wire tests' own types), `qos:` profile names and maps read with file:line errors, every
// incompatible-QoS event reported (stderr line with topic, policy and the remote participant;
// a status element; the summary), and the domain picked by --domain, remote.domain,
// ROS_DOMAIN_ID, 0. Loopback only (config/dds/loopback.xml); domains 80-83 are this file's.
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "Float64MultiArray.h"  // the wire tests' own idlc types (tests/dds/idl)
#include "mca/config.h"
#include "mca/dds_bridge.h"
#include "mca/part.h"
#include "mca/remote.h"

namespace fs = std::filesystem;
using namespace mca;
using namespace std::chrono_literals;

namespace {

const std::string kHead = R"(part: q
loops:
  fast: {period: 1ms}
groups:
  hand:
    loop: fast
    modules:
      features: {type: tactile.Features}
)";

std::string write_config(const std::string& text) {
  static int n = 0;
  fs::path p = fs::temp_directory_path() / ("mca_dds_qos_" + std::to_string(::getpid()) + "_" + std::to_string(n++) + ".yaml");
  std::ofstream(p) << text;
  return p.string();
}

std::unique_ptr<Part> load_text(const std::string& remote) {
  setenv("CYCLONEDDS_URI", ("file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml").c_str(), 1);
  const std::string f = write_config(kHead + remote);
  auto part = load_part(f);
  fs::remove(f);
  part->use_sim_clock(true);
  return part;
}

std::string load_error(const std::string& remote) {
  try {
    load_text(remote);
    return "";
  } catch (const ConfigError& e) {
    return e.what();
  }
}

// A bare participant with a writer or reader of rt/<topic> (std_msgs/msg/Float64MultiArray).
struct Bare {
  dds_entity_t pp = 0, tp = 0;
  Bare(int domain, const std::string& topic) {
    pp = dds_create_participant(dds_domainid_t(domain), nullptr, nullptr);
    tp = dds_create_topic(pp, &std_msgs_msg_dds__Float64MultiArray__desc, ("rt/" + topic).c_str(), nullptr, nullptr);
  }
  ~Bare() { dds_delete(pp); }
  // ROS 2's profiles as rmw_qos_profile_default (reliable, volatile, keep last 10) and
  // rmw_qos_profile_sensor_data (best effort, volatile, keep last 5) set them.
  static dds_qos_t* profile(bool sensor_data) {
    dds_qos_t* q = dds_create_qos();
    if (sensor_data) dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    else dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, sensor_data ? 5 : 10);
    return q;
  }
  dds_entity_t writer(dds_qos_t* q) {
    dds_entity_t w = dds_create_writer(pp, tp, q, nullptr);
    dds_delete_qos(q);
    return w;
  }
  dds_entity_t reader(dds_qos_t* q) {
    dds_entity_t r = dds_create_reader(pp, tp, q, nullptr);
    dds_delete_qos(q);
    return r;
  }
  std::string guid_prefix() const {
    dds_guid_t g;
    dds_get_guid(pp, &g);
    char buf[40];
    std::snprintf(buf, sizeof buf, "%02x%02x%02x%02x:%02x%02x%02x%02x:%02x%02x%02x%02x", g.v[0], g.v[1], g.v[2], g.v[3], g.v[4],
                  g.v[5], g.v[6], g.v[7], g.v[8], g.v[9], g.v[10], g.v[11]);
    return buf;
  }
};

bool write_values(dds_entity_t w, double v) {
  double values[8];
  for (double& x : values) x = v;
  std_msgs_msg_dds__Float64MultiArray_ m{};
  m.data._buffer = values;
  m.data._length = m.data._maximum = 8;
  return dds_write(w, &m) == DDS_RETCODE_OK;
}

bool writer_matched(dds_entity_t w) {
  dds_publication_matched_status_t st;
  return dds_get_publication_matched_status(w, &st) == DDS_RETCODE_OK && st.current_count > 0;
}

// Cycles the part until `done` or 20 s of wall time.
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

TEST(RemoteQosConfig, DefaultsProfilesAndMaps) {
  auto part = load_text(R"(remote:
  publish:
    - {topic: a, from: "hand.features.si[0:8]"}
    - {topic: b, from: "hand.features.si[0:8]", qos: sensor_data}
    - {topic: c, from: "hand.features.si[0:8]", qos: {history: keep_last, depth: 3, durability: transient_local}}
  subscribe:
    - {topic: d, to: "hand.features.si[0:2]", name: d}
    - {topic: e, to: "hand.features.si[2:4]", name: e, qos: default}
    - {topic: f, to: "hand.features.si[4:6]", name: f, qos: {deadline: 100ms, history: keep_all}}
)");
  const RemoteConfig& c = remote_config(*part);
  ASSERT_EQ(c.publish.size(), 3u);
  ASSERT_EQ(c.subscribe.size(), 3u);
  EXPECT_TRUE(c.publish[0].qos.reliable);  // ROS 2's default profile: what its subscribers request
  EXPECT_EQ(c.publish[0].qos.depth, 10);
  EXPECT_FALSE(c.publish[1].qos.reliable);
  EXPECT_EQ(c.publish[1].qos.depth, 5);
  EXPECT_EQ(c.publish[2].qos.depth, 3);
  EXPECT_TRUE(c.publish[2].qos.transient_local);
  EXPECT_TRUE(c.publish[2].qos.reliable);  // a map starts from the entry's default
  EXPECT_FALSE(c.subscribe[0].qos.reliable);  // a best-effort reader matches every writer
  EXPECT_FALSE(c.subscribe[0].qos.transient_local);
  EXPECT_EQ(c.subscribe[0].qos.deadline.count(), 0);
  EXPECT_TRUE(c.subscribe[1].qos.reliable);
  EXPECT_FALSE(c.subscribe[2].qos.reliable);
  EXPECT_TRUE(c.subscribe[2].qos.keep_all);
  EXPECT_EQ(c.subscribe[2].qos.deadline, Duration(100ms));
}

TEST(RemoteQosConfig, UnknownProfileAndBadDepthSayFileLine) {
  std::string e = load_error("remote:\n  subscribe:\n    - {topic: a, to: hand.features.si, qos: sensors}\n");
  EXPECT_NE(e.find(".yaml:11:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown QoS profile 'sensors'"), std::string::npos) << e;
  EXPECT_NE(e.find("default, sensor_data"), std::string::npos) << e;
  e = load_error("remote:\n  publish:\n    - {topic: a, from: hand.features.so, qos: {depth: 0}}\n");
  EXPECT_NE(e.find(".yaml:11:"), std::string::npos) << e;
  EXPECT_NE(e.find("qos.depth '0': expected a depth 1..10000"), std::string::npos) << e;
}

// (From test_remote.cpp, with this file's head: one module, a 1 ms loop.)
TEST(RemoteQosConfig, BadQosValues) {
  std::string e = load_error(R"(remote:
  subscribe:
    - {topic: a, to: hand.features.si, qos: {reliability: sometimes}}
)");
  EXPECT_NE(e.find(".yaml:11:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown reliability 'sometimes'"), std::string::npos) << e;
  EXPECT_NE(e.find("reliable, best_effort"), std::string::npos) << e;
  e = load_error("remote:\n  subscribe:\n    - {topic: a, to: hand.features.si, qos: {history: 0}}\n");
  EXPECT_NE(e.find("qos.history '0': expected 'all' or a depth 1..10000"), std::string::npos) << e;
  e = load_error("remote:\n  subscribe:\n    - {topic: a, to: hand.features.si, qos: {deadline: soon}}\n");
  EXPECT_NE(e.find(".yaml:11:"), std::string::npos) << e;
  EXPECT_NE(e.find("qos.deadline"), std::string::npos) << e;
  e = load_error("remote:\n  subscribe:\n    - {topic: a, to: hand.features.si, qos: {durability: forever}}\n");
  EXPECT_NE(e.find("unknown durability 'forever'"), std::string::npos) << e;
  e = load_error("remote:\n  subscribe:\n    - {topic: a, to: hand.features.si, qos: {ownership: exclusive}}\n");
  EXPECT_NE(e.find("unknown key 'ownership'"), std::string::npos) << e;
}

TEST(RemoteQosConfig, BadRatesAndDurations) {
  std::string e = load_error("remote:\n  publish:\n    - {topic: a, from: hand.features.so, rate: ten}\n");
  EXPECT_NE(e.find(".yaml:11:"), std::string::npos) << e;
  EXPECT_NE(e.find("rate 'ten': expected a rate like '10Hz'"), std::string::npos) << e;
  e = load_error("remote:\n  publish:\n    - {topic: a, from: hand.features.so, rate: 2000Hz}\n");
  EXPECT_NE(e.find("rate 2000 Hz is above the rate of loop 'fast' (1 ms period)"), std::string::npos) << e;
  e = load_error("remote:\n  subscribe:\n    - {topic: a, to: hand.features.si, max_age: -5ms}\n");
  EXPECT_NE(e.find(".yaml:11:"), std::string::npos) << e;
  EXPECT_NE(e.find("max_age"), std::string::npos) << e;
}

TEST(RemoteDomain, CommandLineThenConfigThenRosDomainIdThenZero) {
  unsetenv("ROS_DOMAIN_ID");
  RemoteConfig c;
  resolve_domain(c);
  EXPECT_EQ(c.domain, 0);
  EXPECT_NE(c.domain_from.find("default"), std::string::npos) << c.domain_from;
  setenv("ROS_DOMAIN_ID", "42", 1);
  RemoteConfig e;
  resolve_domain(e);
  EXPECT_EQ(e.domain, 42);
  EXPECT_EQ(e.domain_from, "ROS_DOMAIN_ID");
  auto part = load_text("remote:\n  domain: 7\n  publish:\n    - {topic: a, from: hand.features.so}\n");
  RemoteConfig& fromfile = remote_config(*part);
  resolve_domain(fromfile);
  EXPECT_EQ(fromfile.domain, 7);  // the config wins over the environment
  EXPECT_NE(fromfile.domain_from.find("remote.domain at "), std::string::npos) << fromfile.domain_from;
  setenv("ROS_DOMAIN_ID", "lots", 1);
  RemoteConfig bad;
  EXPECT_THROW(resolve_domain(bad), ConfigError);
  unsetenv("ROS_DOMAIN_ID");
}

// The bridge says which domain it joined and why (here: ROS_DOMAIN_ID, the config has none).
TEST(RemoteDomain, StartupLineNamesTheSource) {
  setenv("ROS_DOMAIN_ID", "80", 1);
  auto part = load_text("remote:\n  publish:\n    - {topic: mcakit_test/domain, from: hand.features.so}\n");
  testing::internal::CaptureStderr();
  { DdsBridge bridge(*part); }
  const std::string err = testing::internal::GetCapturedStderr();
  unsetenv("ROS_DOMAIN_ID");
  EXPECT_NE(err.find("mca: remote: DDS domain 80 (from ROS_DOMAIN_ID)"), std::string::npos) << err;
}

// Writers with ROS 2's default and sensor-data profiles both feed a default subscription.
TEST(RemoteQos, DefaultSubscriptionMatchesRosDefaultAndSensorDataWriters) {
  auto part = load_text("remote:\n  domain: 81\n  subscribe:\n    - {topic: mcakit_test/qos_in, to: \"hand.features.si[0:8]\", "
                        "name: qin, max_age: 1s}\n");
  DdsBridge bridge(*part);
  const double* received = part->element("hand.qin.so.qin_received");
  const double* incompatible = part->element("hand.qin.so.qin_incompatible");
  part->start();
  bridge.start();
  Bare bare(81, "mcakit_test/qos_in");
  for (bool sensor : {false, true}) {
    const dds_entity_t w = bare.writer(Bare::profile(sensor));
    ASSERT_GT(w, 0);
    ASSERT_TRUE(cycle_until(*part, [&] { return writer_matched(w); })) << (sensor ? "sensor-data" : "default") << " writer";
    const double before = *received;
    ASSERT_TRUE(write_values(w, sensor ? 2.0 : 1.0));
    ASSERT_TRUE(cycle_until(*part, [&] { return *received > before; })) << (sensor ? "sensor-data" : "default") << " sample";
    dds_delete(w);
  }
  EXPECT_EQ(*incompatible, 0.0);
  bridge.stop();
  part->stop();
}

// A subscription that asks for a deadline refuses a ROS 2 default writer (no deadline): the
// event is said on stderr with the policy and the writer's participant, and counted.
TEST(RemoteQos, RequestedIncompatibleIsReportedAndCounted) {
  auto part = load_text("remote:\n  domain: 82\n  subscribe:\n    - {topic: mcakit_test/qos_strict, to: \"hand.features.si[0:8]\", "
                        "name: strict, qos: {reliability: reliable, deadline: 200ms}}\n");
  DdsBridge bridge(*part);
  const double* incompatible = part->element("hand.strict.so.strict_incompatible");
  part->start();
  bridge.start();
  testing::internal::CaptureStderr();
  Bare bare(82, "mcakit_test/qos_strict");
  const dds_entity_t w = bare.writer(Bare::profile(false));
  ASSERT_GT(w, 0);
  const bool seen = cycle_until(*part, [&] { return *incompatible >= 1.0; });
  const std::string err = testing::internal::GetCapturedStderr();
  ASSERT_TRUE(seen) << err;
  EXPECT_NE(err.find("rt/mcakit_test/qos_strict: a publisher with incompatible QoS, policy DEADLINE, from participant " +
                     bare.guid_prefix()),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("it offers reliable, volatile, keep last 10, deadline none"), std::string::npos) << err;
  EXPECT_FALSE(writer_matched(w));
  std::ostringstream summary;
  bridge.print_summary(summary);
  EXPECT_NE(summary.str().find("1 with incompatible QoS"), std::string::npos) << summary.str();
  bridge.stop();
  part->stop();
}

// A reader that asks for transient-local data is refused by a default (volatile) publication.
TEST(RemoteQos, OfferedIncompatibleIsReportedAndCounted) {
  auto part = load_text("remote:\n  domain: 83\n  publish:\n    - {topic: mcakit_test/qos_out, from: \"hand.features.si[0:8]\"}\n");
  DdsBridge bridge(*part);
  part->start();
  bridge.start();
  testing::internal::CaptureStderr();
  Bare bare(83, "mcakit_test/qos_out");
  dds_qos_t* q = Bare::profile(false);
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  const dds_entity_t r = bare.reader(q);
  ASSERT_GT(r, 0);
  std::ostringstream summary;
  const bool seen = cycle_until(*part, [&] {
    summary.str("");
    bridge.print_summary(summary);
    return summary.str().find("1 with incompatible QoS") != std::string::npos;
  });
  const std::string err = testing::internal::GetCapturedStderr();
  ASSERT_TRUE(seen) << summary.str() << err;
  EXPECT_NE(err.find("rt/mcakit_test/qos_out: a subscriber with incompatible QoS, policy DURABILITY, from participant " +
                     bare.guid_prefix() + " (it requests reliable, transient_local"),
            std::string::npos)
      << err;
  bridge.stop();
  part->stop();
}
