// The type descriptions of mcakit's ROS 2 messages (type_hash.h) as REP 2011 writes them:
// field type ids are rosidl's (nested 1, uint8 3, int32 6, uint32 7, uint64 9, double 11,
// bool 15, string 17; plus 48 for a fixed array, whose length is its capacity, and 144 for an
// unbounded sequence), the hashed JSON has the keys in the order below with ", " and ": " as
// separators and no defaults, comments or constants.
#include "type_hash.h"

#include <algorithm>
#include <map>
#include <set>
#include <vector>

#include "sha256.h"

namespace mca {
namespace dds_detail {

namespace {

constexpr int kNested = 1, kUint8 = 3, kInt32 = 6, kUint32 = 7, kUint64 = 9, kDouble = 11, kBool = 15, kString = 17;
constexpr int kArray = 48, kSequence = 144;

struct Field {
  const char* name;
  int type_id;
  const char* nested;  // "" for none
  int capacity = 0;    // a fixed array's length
};

using Table = std::map<std::string, std::vector<Field>>;

void add_ros_types(Table& d) {
  d["builtin_interfaces/msg/Time"] = {{"sec", kInt32, ""}, {"nanosec", kUint32, ""}};
  d["rosgraph_msgs/msg/Clock"] = {{"clock", kNested, "builtin_interfaces/msg/Time"}};
  d["std_msgs/msg/Header"] = {{"stamp", kNested, "builtin_interfaces/msg/Time"}, {"frame_id", kString, ""}};
  d["std_msgs/msg/MultiArrayDimension"] = {{"label", kString, ""}, {"size", kUint32, ""}, {"stride", kUint32, ""}};
  d["std_msgs/msg/MultiArrayLayout"] = {{"dim", kNested + kSequence, "std_msgs/msg/MultiArrayDimension"},
                                        {"data_offset", kUint32, ""}};
  d["std_msgs/msg/Float64MultiArray"] = {{"layout", kNested, "std_msgs/msg/MultiArrayLayout"}, {"data", kDouble + kSequence, ""}};
  d["geometry_msgs/msg/Point"] = {{"x", kDouble, ""}, {"y", kDouble, ""}, {"z", kDouble, ""}};
  d["sensor_msgs/msg/JointState"] = {{"header", kNested, "std_msgs/msg/Header"},
                                     {"name", kString + kSequence, ""},
                                     {"position", kDouble + kSequence, ""},
                                     {"velocity", kDouble + kSequence, ""},
                                     {"effort", kDouble + kSequence, ""}};
  d["sensor_msgs/msg/Image"] = {{"header", kNested, "std_msgs/msg/Header"}, {"height", kUint32, ""}, {"width", kUint32, ""},
                                {"encoding", kString, ""},                 {"is_bigendian", kUint8, ""}, {"step", kUint32, ""},
                                {"data", kUint8 + kSequence, ""}};
  // Not sent by mcakit: here because rosidl publishes its hash, which checks the ids of fixed
  // arrays and booleans that the mcakit_msgs records use.
  d["sensor_msgs/msg/RegionOfInterest"] = {{"x_offset", kUint32, ""}, {"y_offset", kUint32, ""}, {"height", kUint32, ""},
                                           {"width", kUint32, ""},    {"do_rectify", kBool, ""}};
  d["sensor_msgs/msg/CameraInfo"] = {{"header", kNested, "std_msgs/msg/Header"}, {"height", kUint32, ""},
                                     {"width", kUint32, ""},                   {"distortion_model", kString, ""},
                                     {"d", kDouble + kSequence, ""},           {"k", kDouble + kArray, "", 9},
                                     {"r", kDouble + kArray, "", 9},           {"p", kDouble + kArray, "", 12},
                                     {"binning_x", kUint32, ""},               {"binning_y", kUint32, ""},
                                     {"roi", kNested, "sensor_msgs/msg/RegionOfInterest"}};
}

// framework/dds/ros/mcakit_msgs/msg/*.msg
void add_mcakit_types(Table& d) {
  const char* point = "mcakit_msgs/msg/ImagePoint";
  d[point] = {{"u", kDouble, ""}, {"v", kDouble, ""}};
  d["mcakit_msgs/msg/GraspFinger"] = {{"accepted", kBool, ""},
                                      {"left", kNested, point},
                                      {"right", kNested, point},
                                      {"position", kNested, "geometry_msgs/msg/Point"},
                                      {"normal", kNested, point},
                                      {"region", kNested + kSequence, point}};
  d["mcakit_msgs/msg/GraspPlan"] = {{"header", kNested, "std_msgs/msg/Header"},
                                    {"image_seq", kUint64, ""},
                                    {"k", kDouble + kArray, "", 9},
                                    {"width", kDouble, ""},
                                    {"fingers", kNested + kSequence, "mcakit_msgs/msg/GraspFinger"}};
  d["mcakit_msgs/msg/StereoMatch"] = {{"accepted", kBool, ""}, {"status", kUint8, ""},  {"left", kNested, point},
                                      {"right", kNested, point}, {"d_l", kDouble, ""},  {"d_r", kDouble, ""},
                                      {"cost", kDouble, ""},     {"score", kDouble, ""}, {"position", kNested, "geometry_msgs/msg/Point"}};
  d["mcakit_msgs/msg/StereoMatches"] = {{"header", kNested, "std_msgs/msg/Header"},
                                        {"image_seq", kUint64, ""},
                                        {"max_deviation", kDouble, ""},
                                        {"k", kDouble + kArray, "", 9},
                                        {"f", kDouble + kArray, "", 9},
                                        {"matches", kNested + kSequence, "mcakit_msgs/msg/StereoMatch"}};
}

const Table& descriptions() {
  static const Table d = [] {
    Table t;
    add_ros_types(t);
    add_mcakit_types(t);
    return t;
  }();
  return d;
}

std::string type_json(const std::string& name, const std::vector<Field>& fields) {
  std::string j = "{\"type_name\": \"" + name + "\", \"fields\": [";
  for (size_t i = 0; i < fields.size(); ++i) {
    const Field& f = fields[i];
    j += std::string(i ? ", " : "") + "{\"name\": \"" + f.name + "\", \"type\": {\"type_id\": " + std::to_string(f.type_id) +
         ", \"capacity\": " + std::to_string(f.capacity) + ", \"string_capacity\": 0, \"nested_type_name\": \"" + f.nested + "\"}}";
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
