// What a part publishes to and subscribes from other parts (`remote:` in a config, checked at
// load); the real-time ends of the edges are in mca/remote.h, the middleware in mcakit::dds.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "mca/error.h"
#include "mca/part.h"
#include "mca/time.h"

namespace mca {

// QoS of one endpoint; the defaults are ROS 2's (rmw_qos_profile_default).
struct RemoteQos {
  bool reliable = true;          // reliability: reliable | best_effort
  bool keep_all = false;         // history: all | N (keep last N)
  int depth = 10;
  bool transient_local = false;  // durability: volatile | transient_local
  Duration deadline{0};          // 0 = none (infinite)
  Duration lease{0};             // liveliness lease (automatic); 0 = infinite
};

// The ROS 2 types a remote edge may carry.
enum class RemoteType { kFloat64MultiArray, kJointState, kImage };
const char* ros_type_name(RemoteType t);  // "std_msgs/msg/Float64MultiArray"
const char* dds_type_name(RemoteType t);  // "std_msgs::msg::dds_::Float64MultiArray_"
// nullptr when unknown; `known` lists the accepted names.
const RemoteType* parse_ros_type(const std::string& name);
const std::string& known_ros_types();

struct RemotePublish {
  std::string topic;  // ROS name without the leading slash: "grasp/plan" (DDS: "rt/grasp/plan")
  RemoteType type = RemoteType::kFloat64MultiArray;
  std::string from;             // "vision.matcher.so[a, b]" (a vector, from the part root) ...
  std::string from_blackboard;  // ... or a blackboard (images)
  double rate_hz = 0;           // 0 = every cycle of the source's loop
  RemoteQos qos;
  SourceLocation where;
  std::map<std::string, SourceLocation> where_of;  // per key
};

struct RemoteSubscribe {
  std::string topic;
  RemoteType type = RemoteType::kFloat64MultiArray;
  std::string name;   // the subscription module's name (default: the topic's last word)
  std::string group;  // the top-level group it joins (default: the target's; to_blackboard: the only group)
  std::string to;     // "hand.controller.si[plan_ok, width]"; "" = only the module's SO
  std::string to_blackboard;  // ... or an image blackboard it writes (type sensor_msgs/msg/Image)
  int size = 0;       // elements expected when there is no target (0 = from the target)
  Duration max_age{0};  // a sample older than this is stale (0 = never); default: the deadline
  RemoteQos qos;
  SourceLocation where;
  std::map<std::string, SourceLocation> where_of;
};

struct RemoteConfig : PartExtension {
  bool enabled = false;
  int domain = 0;
  std::vector<RemotePublish> publish;
  std::vector<RemoteSubscribe> subscribe;
  SourceLocation where;
};

// The part's remote edges, read by the `remote:` config section of mcakit::dds (made empty,
// enabled false, on first use).
inline RemoteConfig& remote_config(Part& part) { return part.extension<RemoteConfig>(); }
const RemoteConfig& remote_config(const Part& part);  // a default (disabled) when none

}  // namespace mca
