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
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>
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
  EXPECT_EQ(dds_detail::rihs01("std_msgs/msg/Float64MultiArray"),
            "RIHS01_1025ddc6b9552d191f89ef1a8d2f60f3d373e28b283d8891ddcc974e8c55397f");
  EXPECT_EQ(dds_detail::rihs01("rosgraph_msgs/msg/Clock"), "RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564");
  // fixed arrays (float64[9]), a boolean, a nested type of another package: what mcakit_msgs uses
  EXPECT_EQ(dds_detail::rihs01("sensor_msgs/msg/CameraInfo"),
            "RIHS01_b3dfd68ff46c9d56c80fd3bd4ed22c7a4ddce8c8348f2f59c299e73118e7e275");
  EXPECT_EQ(dds_detail::rihs01("std_msgs/msg/String"), "");
}

namespace {

// An independent reading of .msg files (the interface package's, and the few ROS ones they use)
// into the REP 2011 type description JSON: each field's type id (rosidl's: primitives, nested
// 1; + 48 for T[N], capacity N; + 144 for T[]), constants and comments left out.
struct MsgField {
  std::string name, nested;
  int id = 0, capacity = 0;
};

std::vector<MsgField> parse_msg(const std::string& text, const std::string& package) {
  static const std::map<std::string, int> kPrimitive = {{"int8", 2},   {"uint8", 3},   {"int16", 4},  {"uint16", 5},
                                                        {"int32", 6},  {"uint32", 7},  {"int64", 8},  {"uint64", 9},
                                                        {"float32", 10}, {"float64", 11}, {"char", 13}, {"bool", 15},
                                                        {"byte", 16},  {"string", 17}};
  std::vector<MsgField> fields;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    line = line.substr(0, line.find('#'));
    std::istringstream words(line);
    std::string type, name;
    if (!(words >> type >> name) || line.find('=') != std::string::npos) continue;  // blank, or a constant
    MsgField f;
    f.name = name;
    const size_t bracket = type.find('[');
    if (bracket != std::string::npos) {
      const std::string inside = type.substr(bracket + 1, type.size() - bracket - 2);
      f.id = inside.empty() ? 144 : 48;
      f.capacity = inside.empty() ? 0 : std::stoi(inside);
      type = type.substr(0, bracket);
    }
    if (kPrimitive.count(type)) {
      f.id += kPrimitive.at(type);
    } else {
      f.id += 1;
      const size_t slash = type.find('/');
      f.nested = slash == std::string::npos ? package + "/msg/" + type : type.substr(0, slash) + "/msg/" + type.substr(slash + 1);
    }
    fields.push_back(f);
  }
  return fields;
}

std::string description_json(const std::string& name, const std::vector<MsgField>& fields) {
  std::string j = "{\"type_name\": \"" + name + "\", \"fields\": [";
  for (size_t i = 0; i < fields.size(); ++i)
    j += (i ? ", " : "") + std::string("{\"name\": \"") + fields[i].name + "\", \"type\": {\"type_id\": " +
         std::to_string(fields[i].id) + ", \"capacity\": " + std::to_string(fields[i].capacity) +
         ", \"string_capacity\": 0, \"nested_type_name\": \"" + fields[i].nested + "\"}}";
  return j + "]}";
}

}  // namespace

// The hashes of the mcakit_msgs records are those of the interface package's .msg files.
TEST(TypeHash, McakitMsgsHashesAreThoseOfTheirMsgFiles) {
  std::map<std::string, std::vector<MsgField>> types = {
      {"builtin_interfaces/msg/Time", parse_msg("int32 sec\nuint32 nanosec\n", "builtin_interfaces")},
      {"std_msgs/msg/Header", parse_msg("builtin_interfaces/Time stamp\nstring frame_id\n", "std_msgs")},
      {"geometry_msgs/msg/Point", parse_msg("float64 x\nfloat64 y\nfloat64 z\n", "geometry_msgs")},
  };
  const std::string dir = std::string(MCA_SOURCE_DIR) + "/framework/dds/ros/mcakit_msgs/msg/";
  for (const char* n : {"ImagePoint", "GraspFinger", "GraspPlan", "StereoMatch", "StereoMatches"}) {
    std::ifstream f(dir + n + ".msg");
    ASSERT_TRUE(f) << dir << n << ".msg";
    std::stringstream text;
    text << f.rdbuf();
    types["mcakit_msgs/msg/" + std::string(n)] = parse_msg(text.str(), "mcakit_msgs");
  }
  ASSERT_EQ(types["mcakit_msgs/msg/GraspPlan"].size(), 5u);
  ASSERT_EQ(types["mcakit_msgs/msg/StereoMatch"].size(), 9u);  // its constants are no fields
  for (const char* name : {"mcakit_msgs/msg/GraspPlan", "mcakit_msgs/msg/StereoMatches"}) {
    std::set<std::string> refs;
    std::vector<std::string> pending{name};
    while (!pending.empty()) {
      const std::string t = pending.back();
      pending.pop_back();
      for (const MsgField& f : types.at(t))
        if (!f.nested.empty() && refs.insert(f.nested).second) pending.push_back(f.nested);
    }
    std::string json = "{\"type_description\": " + description_json(name, types.at(name)) + ", \"referenced_type_descriptions\": [";
    bool first = true;
    for (const std::string& r : refs) json += (first ? "" : ", ") + description_json(r, types.at(r)), first = false;
    json += "]}";
    EXPECT_EQ(dds_detail::type_description_json(name), json) << name;
    EXPECT_EQ(dds_detail::rihs01(name), "RIHS01_" + dds_detail::sha256_hex(json)) << name;
  }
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
