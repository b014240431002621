// Wire tests of remote edges: this program knows nothing of mcakit. It talks to a part (`mca
// run`, a child process) through the Cyclone DDS C API with its own idlc-generated std_msgs
// types (tests/dds/idl, one file per message as in a ROS 2 install) and checks what ROS 2
// would see: topic and type names, QoS and USER_DATA of the part's writer, the CDR bytes
// (XCDR1 little-endian, payload header 00 01 00 00) and the values, both ways.
// Loopback only (config/dds/loopback.xml), a domain id of its own per test, bounded in time.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "Float64MultiArray.h"
#include "Image.h"
#include "JointState.h"
#include "dds/child.h"

namespace {

using namespace std::chrono_literals;
using mca::test::Child;
using Clock = std::chrono::steady_clock;

const std::string kUri = "CYCLONEDDS_URI=file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml";

// The element names of tactile.Features' first 8 SI cells, as `mca modules` lists them.
std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> r;
  size_t a = 0;
  for (;;) {
    size_t b = s.find(sep, a);
    r.push_back(s.substr(a, b - a));
    if (b == std::string::npos) return r;
    a = b + 1;
  }
}

// A minimal reader of XCDR1 little-endian, aligned relative to the start of the body.
struct Cdr {
  const std::vector<unsigned char>& b;
  size_t pos = 4;  // after the payload header
  bool ok = true;
  void align(size_t n) { pos = 4 + ((pos - 4 + n - 1) / n) * n; }
  uint32_t u32() {
    align(4);
    if (pos + 4 > b.size()) return ok = false, 0;
    uint32_t v = uint32_t(b[pos]) | uint32_t(b[pos + 1]) << 8 | uint32_t(b[pos + 2]) << 16 | uint32_t(b[pos + 3]) << 24;
    pos += 4;
    return v;
  }
  double f64() {
    align(8);
    if (pos + 8 > b.size()) return ok = false, 0.0;
    uint64_t v = 0;
    for (int k = 7; k >= 0; --k) v = v << 8 | b[pos + size_t(k)];
    pos += 8;
    double d;
    std::memcpy(&d, &v, 8);
    return d;
  }
  std::string str() {
    uint32_t n = u32();  // length with the terminating NUL
    if (!ok || n == 0 || pos + n > b.size()) return ok = false, "";
    std::string s(reinterpret_cast<const char*>(&b[pos]), n - 1);
    ok = ok && b[pos + n - 1] == 0;
    pos += n;
    return s;
  }
};

struct Decoded {
  std::vector<std::string> labels;
  std::vector<uint32_t> sizes, strides;
  uint32_t data_offset = 0;
  std::vector<double> data;
};
bool decode(const std::vector<unsigned char>& bytes, Decoded& d) {
  Cdr c{bytes};
  const uint32_t ndim = c.u32();
  for (uint32_t i = 0; c.ok && i < ndim && i < 100; ++i) {
    d.labels.push_back(c.str());
    d.sizes.push_back(c.u32());
    d.strides.push_back(c.u32());
  }
  d.data_offset = c.u32();
  const uint32_t n = c.u32();
  for (uint32_t i = 0; c.ok && i < n && i < 100000; ++i) d.data.push_back(c.f64());
  return c.ok && c.pos <= bytes.size();
}

class Peer {
 public:
  explicit Peer(int domain) {
    setenv("CYCLONEDDS_URI", kUri.substr(std::strlen("CYCLONEDDS_URI=")).c_str(), 1);
    pp = dds_create_participant(dds_domainid_t(domain), nullptr, nullptr);
    ws = dds_create_waitset(pp);
  }
  ~Peer() { dds_delete(pp); }
  // ROS 2's default QoS: reliable, volatile, keep last 10.
  dds_qos_t* ros_default() {
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
    return q;
  }
  dds_entity_t writer(const std::string& topic, const dds_topic_descriptor_t* desc, dds_entity_t part = 0) {
    dds_entity_t t = dds_create_topic(part ? part : pp, desc, topic.c_str(), nullptr, nullptr);
    dds_qos_t* q = ros_default();
    dds_entity_t w = dds_create_writer(part ? part : pp, t, q, nullptr);
    dds_delete_qos(q);
    return w;
  }
  dds_entity_t reader(const std::string& topic, const dds_topic_descriptor_t* desc, dds_entity_t part = 0) {
    dds_entity_t t = dds_create_topic(part ? part : pp, desc, topic.c_str(), nullptr, nullptr);
    dds_qos_t* q = ros_default();
    dds_entity_t r = dds_create_reader(part ? part : pp, t, q, nullptr);
    dds_delete_qos(q);
    return r;
  }
  // Waits for the status of `e` (a DDS signal, not a sleep).
  bool wait_status(dds_entity_t e, uint32_t mask, dds_duration_t timeout) {
    dds_set_status_mask(e, mask);
    dds_waitset_attach(ws, e, e);
    const dds_time_t end = dds_time() + timeout;
    bool ok = false;
    for (;;) {
      uint32_t st = 0;
      dds_get_status_changes(e, &st);
      if (mask == DDS_PUBLICATION_MATCHED_STATUS) {
        dds_publication_matched_status_t s;
        dds_get_publication_matched_status(e, &s);
        ok = s.current_count > 0;
      } else if (mask == DDS_SUBSCRIPTION_MATCHED_STATUS) {
        dds_subscription_matched_status_t s;
        dds_get_subscription_matched_status(e, &s);
        ok = s.current_count > 0;
      } else {
        ok = (st & mask) != 0;
      }
      if (ok || dds_time() >= end) break;
      dds_waitset_wait_until(ws, nullptr, 0, std::min<dds_time_t>(end, dds_time() + DDS_MSECS(100)));
    }
    dds_waitset_detach(ws, e);
    return ok;
  }
  // The part's readers are best effort (ROS's sensor-data match): until a reader has discovered a
  // writer of ours, which may come after our writer saw it, what we write is dropped. Writes with
  // `write` (a sample that echoes as `echo` on `r`) until one comes back; returns how many were
  // written, 0 if none came back in 20 s. Counts the part keeps after this are then exact.
  template <class Write>
  int prime(dds_entity_t r, const std::vector<double>& echo, Write write);
  // Takes the waiting samples of `r` as CDR bytes (payload header included).
  std::vector<std::vector<unsigned char>> take_cdr(dds_entity_t r, dds_duration_t timeout) {
    std::vector<std::vector<unsigned char>> out;
    if (!wait_status(r, DDS_DATA_AVAILABLE_STATUS, timeout)) return out;
    struct ddsi_serdata* sd[16];
    dds_sample_info_t si[16];
    int n = dds_takecdr(r, sd, 16, si, 0);
    for (int i = 0; i < n; ++i) {
      if (si[i].valid_data) {
        std::vector<unsigned char> b(ddsi_serdata_size(sd[i]));
        ddsi_serdata_to_ser(sd[i], 0, b.size(), b.data());
        out.push_back(std::move(b));
      }
      ddsi_serdata_unref(sd[i]);
    }
    return out;
  }
  void write_values(dds_entity_t w, std::vector<double> v) {
    std_msgs_msg_dds__Float64MultiArray_ m{};
    m.data._length = m.data._maximum = uint32_t(v.size());
    m.data._buffer = v.data();
    ASSERT_EQ(dds_write(w, &m), DDS_RETCODE_OK);
  }
  dds_entity_t pp = 0, ws = 0;
};

template <class Write>
int Peer::prime(dds_entity_t r, const std::vector<double>& echo, Write write) {
  int written = 0;
  for (auto until = Clock::now() + 20s; Clock::now() < until;) {
    write();
    ++written;
    for (auto t = Clock::now() + 200ms; Clock::now() < t;)
      for (auto& b : take_cdr(r, DDS_MSECS(50))) {
        Decoded d;
        if (decode(b, d) && d.data == echo) return written;
      }
  }
  return 0;
}

std::vector<std::string> mca_run(const std::string& config) {
  return {MCA_TOOL, "run", config, "--duration", "60s"};
}

// The part's writer of rt/mcakit_test/echo_out as discovery announces it (built-in topic).
TEST(DdsWire, PartTopicsAreRos2Topics) {
  Child part(mca_run("config/tests/dds_echo.yaml"), {kUri});
  ASSERT_TRUE(part.wait_for("mca: running", 20000ms)) << part.err();
  Peer peer(61);
  dds_entity_t w = peer.writer("rt/mcakit_test/echo_in", &std_msgs_msg_dds__Float64MultiArray__desc);
  dds_entity_t r = peer.reader("rt/mcakit_test/echo_out", &std_msgs_msg_dds__Float64MultiArray__desc);
  ASSERT_GT(w, 0);
  ASSERT_GT(r, 0);
  ASSERT_TRUE(peer.wait_status(r, DDS_SUBSCRIPTION_MATCHED_STATUS, DDS_SECS(20))) << part.err();
  ASSERT_TRUE(peer.wait_status(w, DDS_PUBLICATION_MATCHED_STATUS, DDS_SECS(20))) << part.err();

  // discovery data of the part's writer: type name, QoS, USER_DATA
  dds_entity_t bp = dds_create_reader(peer.pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  bool found = false;
  for (const auto until = Clock::now() + 20s; (!found) && Clock::now() < until;) {
    peer.wait_status(bp, DDS_DATA_AVAILABLE_STATUS, DDS_MSECS(200));
    void* s[32] = {nullptr};
    dds_sample_info_t si[32];
    int n = dds_read(bp, s, si, 32, 32);
    for (int i = 0; i < n; ++i) {
      auto* e = static_cast<dds_builtintopic_endpoint_t*>(s[i]);
      if (!si[i].valid_data || std::string(e->topic_name) != "rt/mcakit_test/echo_out") continue;
      found = true;
      EXPECT_STREQ(e->type_name, "std_msgs::msg::dds_::Float64MultiArray_");
      dds_reliability_kind_t rel;
      dds_duration_t blk;
      ASSERT_TRUE(dds_qget_reliability(e->qos, &rel, &blk));
      EXPECT_EQ(rel, DDS_RELIABILITY_RELIABLE);
      dds_history_kind_t hk;
      int32_t depth = 0;
      ASSERT_TRUE(dds_qget_history(e->qos, &hk, &depth));
      EXPECT_EQ(hk, DDS_HISTORY_KEEP_LAST);
      EXPECT_EQ(depth, 10);
      dds_durability_kind_t dk;
      ASSERT_TRUE(dds_qget_durability(e->qos, &dk));
      EXPECT_EQ(dk, DDS_DURABILITY_VOLATILE);
      void* ud = nullptr;
      size_t usz = 0;
      ASSERT_TRUE(dds_qget_userdata(e->qos, &ud, &usz));
      EXPECT_GT(usz, 0u);
      std::string user(static_cast<char*>(ud), usz);
      dds_free(ud);
      EXPECT_NE(user.find('='), std::string::npos) << user;
      EXPECT_EQ(user.back(), ';') << user;
    }
    if (n > 0) dds_return_loan(bp, s, n);
  }
  EXPECT_TRUE(found) << "no discovery data of rt/mcakit_test/echo_out";

  // both ways: our sample goes into echo.features.si[0:8], the part publishes it back
  const std::vector<double> sent{1.5, -2.0, 3.25, 1e-300, -0.0, 42.0, 6.02214076e23, 7.0};
  Decoded got;
  std::vector<unsigned char> bytes;
  for (const auto until = Clock::now() + 20s; (got.data != sent) && Clock::now() < until;) {
    peer.write_values(w, sent);
    for (auto& b : peer.take_cdr(r, DDS_MSECS(50))) {
      Decoded d;
      ASSERT_TRUE(decode(b, d));
      if (d.data == sent) got = d, bytes = b;
    }
  }
  ASSERT_EQ(got.data, sent) << part.err();
  ASSERT_GE(bytes.size(), 4u);
  EXPECT_EQ(bytes[0], 0x00);  // CDR_LE, XCDR1
  EXPECT_EQ(bytes[1], 0x01);
  EXPECT_EQ(bytes[2], 0x00);
  EXPECT_EQ(bytes[3], 0x00);
  // the layout: one dimension labelled with the element names, size = stride = 8
  ASSERT_EQ(got.labels.size(), 1u);
  EXPECT_EQ(split(got.labels[0], ',').size(), 8u) << got.labels[0];
  EXPECT_EQ(got.sizes[0], 8u);
  EXPECT_EQ(got.strides[0], 8u);
  EXPECT_EQ(got.data_offset, 0u);
  // the -0.0 went through bit for bit
  EXPECT_TRUE(std::signbit(got.data[4]));

  // the same values as sensor_msgs/msg/JointState: element names as joint names
  dds_entity_t jr = peer.reader("rt/mcakit_test/echo_joints", &sensor_msgs_msg_dds__JointState__desc);
  ASSERT_TRUE(peer.wait_status(jr, DDS_SUBSCRIPTION_MATCHED_STATUS, DDS_SECS(20))) << part.err();
  bool joints = false;
  for (const auto until = Clock::now() + 20s; (!joints) && Clock::now() < until;) {
    if (!peer.wait_status(jr, DDS_DATA_AVAILABLE_STATUS, DDS_MSECS(100))) continue;
    void* s[8] = {nullptr};
    dds_sample_info_t si[8];
    int n = dds_take(jr, s, si, 8, 8);
    for (int i = 0; i < n; ++i) {
      auto* m = static_cast<sensor_msgs_msg_dds__JointState_*>(s[i]);
      if (!si[i].valid_data || m->position._length != 8) continue;
      std::vector<double> pos(m->position._buffer, m->position._buffer + 8);
      if (pos != sent) continue;
      joints = true;
      ASSERT_EQ(m->name._length, 8u);
      std::string names;
      for (uint32_t k = 0; k < 8; ++k) names += (k ? "," : "") + std::string(m->name._buffer[k]);
      EXPECT_EQ(names, got.labels[0]);  // the same element names as the layout's label
      EXPECT_EQ(m->velocity._length, 0u);
      EXPECT_GT(m->header.stamp.sec, 1600000000);
    }
    if (n > 0) dds_return_loan(jr, s, n);
  }
  EXPECT_TRUE(joints) << "no JointState with the sent values";

  part.kill_group(SIGINT);
  EXPECT_EQ(part.wait(), 0) << part.err();
  EXPECT_NE(part.out().find("subscribe rt/mcakit_test/echo_in (std_msgs/msg/Float64MultiArray, 8 values into echo.features.si[0:8])"),
            std::string::npos) << part.out();
  EXPECT_NE(part.out().find("rejected 0 of a wrong size and 0 with NaN/inf"), std::string::npos) << part.out();
}

// Samples of the wrong size, with NaN or infinity, and a publisher of the topic name with
// another type: counted and reported, never copied into the module, the part runs on.
TEST(DdsWire, BadSamplesAreCountedNeverDelivered) {
  Child part(mca_run("config/tests/dds_bad_input.yaml"), {kUri});
  ASSERT_TRUE(part.wait_for("mca: running", 20000ms)) << part.err();
  Peer peer(62);
  dds_entity_t w = peer.writer("rt/mcakit_test/bad_in", &std_msgs_msg_dds__Float64MultiArray__desc);
  dds_entity_t r = peer.reader("rt/mcakit_test/bad_out", &std_msgs_msg_dds__Float64MultiArray__desc);
  ASSERT_TRUE(peer.wait_status(r, DDS_SUBSCRIPTION_MATCHED_STATUS, DDS_SECS(20))) << part.err();
  ASSERT_TRUE(peer.wait_status(w, DDS_PUBLICATION_MATCHED_STATUS, DDS_SECS(20))) << part.err();
  const std::vector<double> prime(8, 7.0);
  const int primes = peer.prime(r, prime, [&] { peer.write_values(w, prime); });
  ASSERT_GT(primes, 0) << "no primed sample came back in 20 s\n" << part.err();
  // same topic name, another type, from a participant of its own
  dds_entity_t other = dds_create_participant(62, nullptr, nullptr);
  dds_entity_t jw = peer.writer("rt/mcakit_test/bad_in", &sensor_msgs_msg_dds__JointState__desc, other);
  ASSERT_GT(jw, 0);
  ASSERT_TRUE(part.wait_for("a publisher of type sensor_msgs::msg::dds_::JointState_", 20000ms)) << part.err();
  // and a reader of the published topic name with another type
  dds_entity_t jr = peer.reader("rt/mcakit_test/bad_out", &sensor_msgs_msg_dds__JointState__desc, other);
  ASSERT_GT(jr, 0);
  ASSERT_TRUE(part.wait_for("rt/mcakit_test/bad_out: a subscriber of type sensor_msgs::msg::dds_::JointState_", 20000ms))
      << part.err();

  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  peer.write_values(w, {1, 2, 3, 4, 5});                  // 5 values into 8
  peer.write_values(w, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10});  // 10 into 8
  peer.write_values(w, {1, 2, nan, 4, 5, 6, 7, 8});
  peer.write_values(w, {1, 2, 3, 4, 5, 6, 7, -inf});
  const std::vector<double> good{8, 7, 6, 5, 4, 3, 2, 1};
  peer.write_values(w, good);  // one writer, reliable: after the bad ones
  bool seen_good = false;
  for (const auto until = Clock::now() + 20s; (!seen_good) && Clock::now() < until;)
    for (auto& b : peer.take_cdr(r, DDS_MSECS(100))) {
      Decoded d;
      ASSERT_TRUE(decode(b, d));
      ASSERT_EQ(d.data.size(), 8u);
      if (d.data == good) {
        seen_good = true;
        continue;
      }
      if (d.data == prime) continue;
      for (double v : d.data) ASSERT_EQ(v, 0.0) << "a bad sample reached the module";
    }
  ASSERT_TRUE(seen_good) << part.err();
  // the status elements bad_in_rejected, bad_in_foreign
  dds_entity_t st = peer.reader("rt/mcakit_test/bad_status", &std_msgs_msg_dds__Float64MultiArray__desc);
  std::vector<double> status;
  for (const auto until = Clock::now() + 20s; (status != std::vector<double>{4, 1}) && Clock::now() < until;)
    for (auto& b : peer.take_cdr(st, DDS_MSECS(100))) {
      Decoded d;
      ASSERT_TRUE(decode(b, d));
      status = d.data;
    }
  EXPECT_EQ(status, (std::vector<double>{4, 1})) << part.err();
  part.kill_group(SIGINT);
  EXPECT_EQ(part.wait(), 0) << part.err();
  // received: the 5 above (the rejected ones count) and the primes that arrived (at least the one echoed)
  const std::string head = "subscribe rt/mcakit_test/bad_in (std_msgs/msg/Float64MultiArray, 8 values into ";
  const auto at = part.out().find(head);
  ASSERT_NE(at, std::string::npos) << part.out();
  const auto counts = part.out().find("): received ", at);
  ASSERT_NE(counts, std::string::npos) << part.out();
  const int received = std::atoi(part.out().c_str() + counts + std::strlen("): received "));
  EXPECT_GE(received, 5 + 1) << part.out();
  EXPECT_LE(received, 5 + primes) << part.out();
  EXPECT_NE(part.out().find(", rejected 2 of a wrong size and 2 with NaN/inf, 1 publisher(s) of another type", counts),
            std::string::npos) << part.out();
  EXPECT_NE(part.out().find("1 subscriber(s), 1 subscriber(s) of another type"), std::string::npos) << part.out();
  dds_delete(other);
}

// sensor_msgs/msg/JointState into a vector: the positions; a sample with another number of
// positions, with names that do not match the positions, or with NaN: counted, not delivered.
TEST(DdsWire, JointStatePositionsIntoAVector) {
  Child part(mca_run("config/tests/dds_joints.yaml"), {kUri});
  ASSERT_TRUE(part.wait_for("mca: running", 20000ms)) << part.err();
  Peer peer(69);
  dds_entity_t w = peer.writer("rt/mcakit_test/joints_in", &sensor_msgs_msg_dds__JointState__desc);
  dds_entity_t r = peer.reader("rt/mcakit_test/joints_out", &std_msgs_msg_dds__Float64MultiArray__desc);
  ASSERT_TRUE(peer.wait_status(r, DDS_SUBSCRIPTION_MATCHED_STATUS, DDS_SECS(20))) << part.err();
  ASSERT_TRUE(peer.wait_status(w, DDS_PUBLICATION_MATCHED_STATUS, DDS_SECS(20))) << part.err();
  auto send = [&](std::vector<double> pos, std::vector<std::string> names) {
    sensor_msgs_msg_dds__JointState_ m{};
    m.header.frame_id = const_cast<char*>("");
    std::vector<char*> np;
    for (auto& n : names) np.push_back(n.data());
    m.name._length = m.name._maximum = uint32_t(np.size());
    m.name._buffer = np.data();
    m.position._length = m.position._maximum = uint32_t(pos.size());
    m.position._buffer = pos.data();
    ASSERT_EQ(dds_write(w, &m), DDS_RETCODE_OK);
  };
  const std::vector<double> prime{9.0, 9.0, 9.0};
  const int primes = peer.prime(r, prime, [&] { send(prime, {"a", "b", "c"}); });
  ASSERT_GT(primes, 0) << "no primed sample came back in 20 s\n" << part.err();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  send({1, 2}, {"a", "b"});              // 2 positions into 3
  send({1, 2, 3}, {"a", "b"});           // 2 names for 3 positions
  send({1, nan, 3}, {"a", "b", "c"});    // NaN
  const std::vector<double> good{0.5, -1.25, 3.0};
  send(good, {"a", "b", "c"});
  send({0.25, 0.5, 0.75}, {});  // no names: fine
  bool seen_unnamed = false;
  for (auto until = Clock::now() + 20s; !seen_unnamed && Clock::now() < until;)
    for (auto& b : peer.take_cdr(r, DDS_MSECS(100))) {
      Decoded d;
      ASSERT_TRUE(decode(b, d));
      ASSERT_EQ(d.data.size(), 3u);
      if (d.data == good || d.data == prime) continue;
      if (d.data == std::vector<double>{0.25, 0.5, 0.75}) seen_unnamed = true;
      else for (double v : d.data) ASSERT_EQ(v, 0.0) << "a bad sample reached the module";
    }
  EXPECT_TRUE(seen_unnamed) << part.err();  // (the good one before it may be overtaken in the latest-value mailbox)
  part.kill_group(SIGINT);
  EXPECT_EQ(part.wait(), 0) << part.err();
  // received: the 5 above (the rejected ones count) and the primes that arrived (at least the one echoed)
  const std::string head =
      "subscribe rt/mcakit_test/joints_in (sensor_msgs/msg/JointState, 3 values into echo.features.si[0:3]): received ";
  const auto at = part.out().find(head);
  ASSERT_NE(at, std::string::npos) << part.out();
  const int received = std::atoi(part.out().c_str() + at + head.size());
  EXPECT_GE(received, 5 + 1) << part.out();
  EXPECT_LE(received, 5 + primes) << part.out();
  EXPECT_NE(part.out().find(", rejected 2 of a wrong size and 1 with NaN/inf", at), std::string::npos) << part.out();
}

// Liveliness: a publisher with a 500 ms lease (manual by topic: only its writes assert it) that
// stops writing: `<name>_alive` drops within the lease (plus the status sample's way; the part
// has no max_age), the loss is counted; writing again makes it alive again.
TEST(DdsWire, APublisherThatStopsAssertingIsNotAliveWithinTheLease) {
  Child part(mca_run("config/tests/dds_liveliness.yaml"), {kUri});
  ASSERT_TRUE(part.wait_for("mca: running", 20000ms)) << part.err();
  Peer peer(68);
  dds_entity_t t = dds_create_topic(peer.pp, &std_msgs_msg_dds__Float64MultiArray__desc, "rt/mcakit_test/live_in", nullptr, nullptr);
  dds_qos_t* q = peer.ros_default();
  dds_qset_liveliness(q, DDS_LIVELINESS_MANUAL_BY_TOPIC, DDS_MSECS(500));
  dds_entity_t w = dds_create_writer(peer.pp, t, q, nullptr);
  dds_delete_qos(q);
  dds_entity_t r = peer.reader("rt/mcakit_test/live_status", &std_msgs_msg_dds__Float64MultiArray__desc);
  ASSERT_GT(w, 0);
  ASSERT_TRUE(peer.wait_status(r, DDS_SUBSCRIPTION_MATCHED_STATUS, DDS_SECS(20))) << part.err();
  ASSERT_TRUE(peer.wait_status(w, DDS_PUBLICATION_MATCHED_STATUS, DDS_SECS(20))) << part.err();
  double alive = -1;
  auto status = [&](dds_duration_t wait) {
    for (auto& b : peer.take_cdr(r, wait)) {
      Decoded d;
      ASSERT_TRUE(decode(b, d));
      ASSERT_EQ(d.data.size(), 3u);
      alive = d.data[1];
    }
  };
  const std::vector<double> v{1, 2, 3, 4, 5, 6, 7, 8};
  // writing every 50 ms: alive, and stays alive for a second (twice the lease)
  for (const auto until = Clock::now() + 20s; (alive != 1) && Clock::now() < until;) peer.write_values(w, v), status(DDS_MSECS(50));
  ASSERT_EQ(alive, 1) << part.err();
  bool dipped = false;
  for (auto end = Clock::now() + 1000ms; Clock::now() < end;) {
    peer.write_values(w, v);
    status(DDS_MSECS(50));
    dipped |= alive != 1;
  }
  EXPECT_FALSE(dipped) << "not alive while the publisher asserted its liveliness";
  // silent: not alive within the lease
  const auto stopped = Clock::now();
  while (alive == 1 && Clock::now() < stopped + 3000ms) status(DDS_MSECS(50));
  const double dropped_ms = std::chrono::duration<double, std::milli>(Clock::now() - stopped).count();
  ASSERT_EQ(alive, 0) << part.err();
  EXPECT_GT(dropped_ms, 300.0) << "alive fell before the lease could expire";
  EXPECT_LT(dropped_ms, 800.0) << "live_in_alive fell " << dropped_ms << " ms after the last write (lease 500 ms)";
  std::cout << "live_in_alive fell " << dropped_ms << " ms after the publisher's last write (lease 500 ms)\n";
  ASSERT_TRUE(part.wait_for("rt/mcakit_test/live_in: publisher lost", 5000ms, false, true)) << part.err();
  // writing again: alive again
  for (const auto until = Clock::now() + 20s; (alive != 1) && Clock::now() < until;) peer.write_values(w, v), status(DDS_MSECS(50));
  EXPECT_EQ(alive, 1) << part.err();
  part.kill_group(SIGINT);
  EXPECT_EQ(part.wait(), 0) << part.err();
  EXPECT_NE(part.out().find("1 publisher(s) lost"), std::string::npos) << part.out();
}

// An image blackboard as sensor_msgs/msg/Image at the configured rate (10 Hz from a 30 Hz loop).
TEST(DdsWire, ImageBoardIsASensorMsgsImage) {
  Child part(mca_run("config/tests/dds_image.yaml"), {kUri});
  ASSERT_TRUE(part.wait_for("mca: running", 30000ms)) << part.err();
  Peer peer(66);
  dds_entity_t r = peer.reader("rt/mcakit_test/left", &sensor_msgs_msg_dds__Image__desc);
  ASSERT_TRUE(peer.wait_status(r, DDS_SUBSCRIPTION_MATCHED_STATUS, DDS_SECS(20))) << part.err();
  std::vector<double> arrivals;  // the samples' header stamps, in seconds
  for (const auto until = Clock::now() + 20s; (arrivals.size() < 6) && Clock::now() < until;) {
    if (!peer.wait_status(r, DDS_DATA_AVAILABLE_STATUS, DDS_MSECS(200))) continue;
    void* s[4] = {nullptr};
    dds_sample_info_t si[4];
    int n = dds_take(r, s, si, 4, 4);
    for (int i = 0; i < n; ++i) {
      if (!si[i].valid_data) continue;
      auto* m = static_cast<sensor_msgs_msg_dds__Image_*>(s[i]);
      arrivals.push_back(m->header.stamp.sec + 1e-9 * m->header.stamp.nanosec);
      EXPECT_EQ(m->height, 480u);
      EXPECT_EQ(m->width, 640u);
      EXPECT_STREQ(m->encoding, "mono8");
      EXPECT_EQ(m->step, 640u);
      EXPECT_EQ(m->is_bigendian, 0);
      EXPECT_STREQ(m->header.frame_id, "left_image");
      EXPECT_GT(m->header.stamp.sec, 1600000000);  // the wall clock, as ROS stamps
      ASSERT_EQ(m->data._length, 640u * 480u);
      size_t bright = 0;
      for (uint32_t k = 0; k < m->data._length; ++k) bright += m->data._buffer[k] > 128;
      EXPECT_GT(bright, 1000u) << "the objects of the scene are not in the image";
      EXPECT_LT(bright, 640u * 480u);
    }
    if (n > 0) dds_return_loan(r, s, n);
  }
  ASSERT_EQ(arrivals.size(), 6u) << part.err();
  // 5 intervals at 10 Hz: 0.5 s of capture time (the loop's 30 Hz would be 0.17 s). The stamps
  // are the publisher's: a reader that a loaded machine delays takes several samples at once,
  // but their capture times keep the rate's spacing.
  EXPECT_GT(arrivals.back() - arrivals.front(), 0.35);
  part.kill_group(SIGINT);
  EXPECT_EQ(part.wait(), 0) << part.err();
  EXPECT_NE(part.out().find("publish   rt/mcakit_test/left (sensor_msgs/msg/Image, blackboard left_image)"), std::string::npos)
      << part.out();
}

}  // namespace
