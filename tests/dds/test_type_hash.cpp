// SHA-256 against the FIPS 180-2 example vectors, ROS 2 type hashes (REP 2011 RIHS01) of the
// messages mcakit sends against the hashes rosidl publishes for std_msgs, sensor_msgs and
// builtin_interfaces, and a part's endpoints carrying "typehash=RIHS01_...;" in their
// USER_DATA as rmw_cyclonedds writes it (read from the built-in publication topic by a bare
// participant; loopback, domain 87).
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "mca/config.h"
#include "mca/dds_bridge.h"
#include "mca/part.h"
#include "sha256.h"
#include "type_hash.h"

using namespace mca;
using namespace std::chrono_literals;

TEST(Sha256, FipsExampleVectors) {
  EXPECT_EQ(dds_detail::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(dds_detail::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(dds_detail::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(dds_detail::sha256_hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // Fed in pieces that straddle the 64-byte blocks: the same digest.
  dds_detail::Sha256 s;
  const std::string m = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  s.update(m.data(), 5);
  s.update(m.data() + 5, m.size() - 5);
  std::string hex;
  for (uint8_t b : s.finish()) {
    char buf[3];
    std::snprintf(buf, sizeof buf, "%02x", b);
    hex += buf;
  }
  EXPECT_EQ(hex, "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

// The hashes rosidl generates for these types (Jazzy and later; the definitions unchanged since).
TEST(TypeHash, PublishedRos2Hashes) {
  EXPECT_EQ(dds_detail::rihs01("builtin_interfaces/msg/Time"),
            "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197");
  EXPECT_EQ(dds_detail::rihs01("std_msgs/msg/Header"), "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01");
  EXPECT_EQ(dds_detail::rihs01("sensor_msgs/msg/JointState"),
            "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e");
  EXPECT_EQ(dds_detail::rihs01("sensor_msgs/msg/Image"), "RIHS01_d31d41a9a4c4bc8eae9be757b0beed306564f7526c88ea6a4588fb9582527d47");
  EXPECT_EQ(dds_detail::rihs01("std_msgs/msg/Float64MultiArray").size(), 7u + 64u);
  EXPECT_EQ(dds_detail::rihs01("std_msgs/msg/String"), "");
}

TEST(TypeHash, EndpointsCarryTheHashInUserData) {
  setenv("CYCLONEDDS_URI", ("file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml").c_str(), 1);
  const std::filesystem::path f = std::filesystem::temp_directory_path() / ("mca_type_hash_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(f) << R"(part: th
loops:
  fast: {period: 1ms}
groups:
  hand:
    loop: fast
    modules:
      features: {type: tactile.Features}
remote:
  domain: 87
  publish:
    - {topic: mcakit_test/joints_hash, from: "hand.features.si[0:2]", type: sensor_msgs/msg/JointState}
)";
  auto part = load_part(f.string());
  std::filesystem::remove(f);
  DdsBridge bridge(*part);
  const dds_entity_t pp = dds_create_participant(87, nullptr, nullptr);
  const dds_entity_t r = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  std::string user;
  const auto end = std::chrono::steady_clock::now() + 20s;
  while (user.empty() && std::chrono::steady_clock::now() < end) {
    void* samples[16] = {nullptr};
    dds_sample_info_t infos[16];
    const dds_entity_t ws = dds_create_waitset(pp);
    dds_waitset_attach(ws, dds_create_readcondition(r, DDS_ANY_STATE), 0);
    dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100));
    dds_delete(ws);
    const int n = dds_take(r, samples, infos, 16, 16);
    for (int i = 0; i < n; ++i) {
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      if (!infos[i].valid_data || std::string(e->topic_name) != "rt/mcakit_test/joints_hash") continue;
      void* ud = nullptr;
      size_t sz = 0;
      if (dds_qget_userdata(e->qos, &ud, &sz) && ud) user.assign(static_cast<char*>(ud), sz);
      dds_free(ud);
    }
    if (n > 0) dds_return_loan(r, samples, n);
  }
  dds_delete(pp);
  EXPECT_NE(user.find("typehash=RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e;"), std::string::npos)
      << "USER_DATA: " << user;
}
