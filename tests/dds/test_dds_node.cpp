// A part as a ROS 2 node: it publishes rmw_dds_common/msg/ParticipantEntitiesInfo on
// ros_discovery_info as rmw_cyclonedds does, read here by a bare participant with this test's
// own IDL (tests/dds/idl) and a reliable, transient-local reader that joins late: the
// participant's gid, the node's name and namespace, and the gids of exactly the part's
// reader and writer as the built-in topics show them. Loopback, domain 88.
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "ParticipantEntitiesInfo.h"
#include "mca/config.h"
#include "mca/dds_bridge.h"
#include "mca/part.h"

using namespace mca;
using namespace std::chrono_literals;

namespace {

std::string load_error(const std::string& remote) {
  const std::filesystem::path f = std::filesystem::temp_directory_path() / ("mca_node_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(f) << "part: n\nloops:\n  fast: {period: 1ms}\ngroups:\n  hand:\n    loop: fast\n    modules:\n      features: "
                      "{type: tactile.Features}\n"
                   << remote;
  try {
    load_part(f.string());
    std::filesystem::remove(f);
    return "";
  } catch (const ConfigError& e) {
    std::filesystem::remove(f);
    return e.what();
  }
}

// The key (GUID) of the endpoint of `topic` on a built-in topic reader, or all zero.
dds_guid_t endpoint_key(dds_entity_t builtin, const char* topic, dds_guid_t* participant) {
  dds_guid_t key{};
  void* samples[32] = {nullptr};
  dds_sample_info_t infos[32];
  const int n = dds_read(builtin, samples, infos, 32, 32);
  for (int i = 0; i < n; ++i) {
    const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
    if (!infos[i].valid_data || std::strcmp(e->topic_name, topic) != 0) continue;
    key = e->key;
    if (participant) *participant = e->participant_key;
  }
  if (n > 0) dds_return_loan(builtin, samples, n);
  return key;
}

bool same(const uint8_t* gid, const dds_guid_t& g) { return std::memcmp(gid, g.v, 16) == 0; }

}  // namespace

TEST(RosNode, BadNodeNamesSayFileLine) {
  std::string e = load_error("remote:\n  node_name: 3hands\n  publish:\n    - {topic: a, from: hand.features.so}\n");
  EXPECT_NE(e.find(".yaml:10:"), std::string::npos) << e;
  EXPECT_NE(e.find("remote.node_name '3hands' is not a ROS 2 node name"), std::string::npos) << e;
  e = load_error("remote:\n  node_namespace: robot\n  publish:\n    - {topic: a, from: hand.features.so}\n");
  EXPECT_NE(e.find("remote.node_namespace 'robot' is not a ROS 2 namespace"), std::string::npos) << e;
}

TEST(RosNode, ThePartIsANodeOnRosDiscoveryInfo) {
  setenv("CYCLONEDDS_URI", ("file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml").c_str(), 1);
  const std::filesystem::path f = std::filesystem::temp_directory_path() / ("mca_node_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(f) << R"(part: node-test
loops:
  fast: {period: 1ms}
groups:
  hand:
    loop: fast
    modules:
      features: {type: tactile.Features}
remote:
  domain: 88
  node_namespace: /mcakit
  publish:
    - {topic: mcakit_test/node_out, from: "hand.features.si[0:2]"}
  subscribe:
    - {topic: mcakit_test/node_in, to: "hand.features.si[2:4]", name: nin}
)";
  auto part = load_part(f.string());
  std::filesystem::remove(f);
  DdsBridge bridge(*part);
  const dds_entity_t pp = dds_create_participant(88, nullptr, nullptr);
  const dds_entity_t pubs = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  const dds_entity_t subs = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t r = dds_create_reader(
      pp, dds_create_topic(pp, &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc, "ros_discovery_info", nullptr, nullptr), q,
      nullptr);
  dds_delete_qos(q);
  ASSERT_GT(r, 0);
  dds_guid_t part_pp{}, writer{}, reader{};
  const auto end = std::chrono::steady_clock::now() + 20s;
  bool found = false;
  while (!found && std::chrono::steady_clock::now() < end) {
    const dds_entity_t ws = dds_create_waitset(pp);
    dds_waitset_attach(ws, dds_create_readcondition(r, DDS_ANY_STATE), 0);
    dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100));
    dds_delete(ws);
    writer = endpoint_key(pubs, "rt/mcakit_test/node_out", &part_pp);
    reader = endpoint_key(subs, "rt/mcakit_test/node_in", nullptr);
    void* samples[8] = {nullptr};
    dds_sample_info_t infos[8];
    const int n = dds_read(r, samples, infos, 8, 8);
    for (int i = 0; i < n && !found; ++i) {
      const auto* m = static_cast<const rmw_dds_common_msg_dds__ParticipantEntitiesInfo_*>(samples[i]);
      if (!infos[i].valid_data || m->node_entities_info_seq._length != 1) continue;
      const auto& node = m->node_entities_info_seq._buffer[0];
      if (std::string(node.node_name) != "node_test") continue;
      found = true;
      EXPECT_EQ(std::string(node.node_namespace), "/mcakit");
      EXPECT_TRUE(same(m->gid.data, part_pp)) << "the gid is not the part's participant GUID";
      ASSERT_EQ(node.writer_gid_seq._length, 1u);
      ASSERT_EQ(node.reader_gid_seq._length, 1u);
      EXPECT_TRUE(same(node.writer_gid_seq._buffer[0].data, writer)) << "writer gid";
      EXPECT_TRUE(same(node.reader_gid_seq._buffer[0].data, reader)) << "reader gid";
    }
    if (n > 0) dds_return_loan(r, samples, n);
  }
  EXPECT_TRUE(found) << "no ParticipantEntitiesInfo with node node_test on ros_discovery_info";
  dds_delete(pp);
}
