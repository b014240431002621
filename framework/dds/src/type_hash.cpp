// The type descriptions of mcakit's ROS 2 messages (type_hash.h) as REP 2011 writes them:
// field type ids are rosidl's (nested 1, uint8 3, int32 6, uint32 7, double 11, string 17;
// plus 144 for an unbounded sequence), the hashed JSON has the keys in the order below with
// ", " and ": " as separators and no defaults.
#include "type_hash.h"

#include <algorithm>
#include <map>
#include <set>
#include <vector>

#include "sha256.h"

namespace mca {
namespace dds_detail {

namespace {

constexpr int kNested = 1, kUint8 = 3, kInt32 = 6, kUint32 = 7, kDouble = 11, kString = 17, kSequence = 144;

struct Field {
  const char* name;
  int type_id;
  const char* nested;  // "" for none
};

const std::map<std::string, std::vector<Field>>& descriptions() {
  static const std::map<std::string, std::vector<Field>> d = {
      {"builtin_interfaces/msg/Time", {{"sec", kInt32, ""}, {"nanosec", kUint32, ""}}},
      {"std_msgs/msg/Header", {{"stamp", kNested, "builtin_interfaces/msg/Time"}, {"frame_id", kString, ""}}},
      {"std_msgs/msg/MultiArrayDimension", {{"label", kString, ""}, {"size", kUint32, ""}, {"stride", kUint32, ""}}},
      {"std_msgs/msg/MultiArrayLayout",
       {{"dim", kNested + kSequence, "std_msgs/msg/MultiArrayDimension"}, {"data_offset", kUint32, ""}}},
      {"std_msgs/msg/Float64MultiArray", {{"layout", kNested, "std_msgs/msg/MultiArrayLayout"}, {"data", kDouble + kSequence, ""}}},
      {"sensor_msgs/msg/JointState",
       {{"header", kNested, "std_msgs/msg/Header"},
        {"name", kString + kSequence, ""},
        {"position", kDouble + kSequence, ""},
        {"velocity", kDouble + kSequence, ""},
        {"effort", kDouble + kSequence, ""}}},
      {"sensor_msgs/msg/Image",
       {{"header", kNested, "std_msgs/msg/Header"},
        {"height", kUint32, ""},
        {"width", kUint32, ""},
        {"encoding", kString, ""},
        {"is_bigendian", kUint8, ""},
        {"step", kUint32, ""},
        {"data", kUint8 + kSequence, ""}}},
  };
  return d;
}

std::string type_json(const std::string& name, const std::vector<Field>& fields) {
  std::string j = "{\"type_name\": \"" + name + "\", \"fields\": [";
  for (size_t i = 0; i < fields.size(); ++i) {
    const Field& f = fields[i];
    j += std::string(i ? ", " : "") + "{\"name\": \"" + f.name + "\", \"type\": {\"type_id\": " + std::to_string(f.type_id) +
         ", \"capacity\": 0, \"string_capacity\": 0, \"nested_type_name\": \"" + f.nested + "\"}}";
  }
  return j + "]}";
}

// Every type `name` refers to, directly or not.
void referenced(const std::string& name, std::set<std::string>& out) {
  for (const Field& f : descriptions().at(name))
    if (*f.nested && out.insert(f.nested).second) referenced(f.nested, out);
}

}  // namespace

std::string type_description_json(const std::string& ros_type) {
  const auto it = descriptions().find(ros_type);
  if (it == descriptions().end()) return "";
  std::set<std::string> refs;  // sorted by name, as REP 2011 orders them
  referenced(ros_type, refs);
  std::string j = "{\"type_description\": " + type_json(ros_type, it->second) + ", \"referenced_type_descriptions\": [";
  bool first = true;
  for (const std::string& r : refs) {
    j += std::string(first ? "" : ", ") + type_json(r, descriptions().at(r));
    first = false;
  }
  return j + "]}";
}

std::string rihs01(const std::string& ros_type) {
  const std::string j = type_description_json(ros_type);
  return j.empty() ? "" : "RIHS01_" + sha256_hex(j);
}

}  // namespace dds_detail
}  // namespace mca
