// ROS 2's type hash (REP 2011, "RIHS01_<sha256 hex>") of the message types mcakit sends: the
// SHA-256 of the type description as canonical JSON (the type's fields, each with its type id,
// capacity, string capacity and nested type name, and every type it refers to, sorted by
// name), which rmw_cyclonedds puts in an endpoint's USER_DATA as "typehash=...;".
#pragma once
#include <string>

namespace mca {
namespace dds_detail {

// "RIHS01_..." for a type mcakit knows ("std_msgs/msg/Header", "sensor_msgs/msg/Image", ...),
// "" for another.
std::string rihs01(const std::string& ros_type);
// The canonical JSON the hash is taken of ("" for an unknown type).
std::string type_description_json(const std::string& ros_type);

}  // namespace dds_detail
}  // namespace mca
