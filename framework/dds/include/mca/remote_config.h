// What a part publishes to and subscribes from other parts (`remote:` in a config, checked at
// load); the real-time ends of the edges are in mca/remote.h, the middleware in mcakit::dds.
#pragma once
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "mca/error.h"
#include "mca/part.h"
#include "mca/time.h"

namespace mca {

// QoS of one endpoint. The defaults are ROS 2's default profile (rmw_qos_profile_default:
// reliable, volatile, keep last 10, no deadline), what a publication offers so that every ROS 2
// subscriber matches it; a subscription starts from reader_default() instead.
struct RemoteQos {
  bool reliable = true;          // reliability: reliable | best_effort
  bool keep_all = false;         // history: keep_all | keep_last (depth)
  int depth = 10;
  bool transient_local = false;  // durability: volatile | transient_local
  Duration deadline{0};          // 0 = none (infinite)
  Duration lease{0};             // liveliness lease (automatic); 0 = infinite

  // A reader that matches every common ROS 2 writer (the default and the sensor-data profiles):
  // best effort, volatile, keep last 10, no deadline, no lease. Staleness is judged by the
  // subscription's max_age on each sample's own time, not by a deadline.
  static RemoteQos reader_default() {
    RemoteQos q;
    q.reliable = false;
    return q;
  }
  // ROS 2's sensor-data profile (rmw_qos_profile_sensor_data): best effort, volatile, keep last 5.
  static RemoteQos sensor_data() {
    RemoteQos q;
    q.reliable = false;
    q.depth = 5;
    return q;
  }
};

// The ROS 2 types a remote edge may carry. The mcakit_msgs records (framework/dds/ros/
// mcakit_msgs) travel as a flat vector inside a part, in the layout of the module that makes it
// (GraspPlan: vision.PlanOut, record_size() values; StereoMatches: vision.MatchesOut), and as
// their named fields on the wire.
enum class RemoteType { kFloat64MultiArray, kJointState, kImage, kGraspPlan, kStereoMatches };
const char* ros_type_name(RemoteType t);  // "std_msgs/msg/Float64MultiArray"
const char* dds_type_name(RemoteType t);  // "std_msgs::msg::dds_::Float64MultiArray_"
// nullptr when unknown; `known` lists the accepted names.
const RemoteType* parse_ros_type(const std::string& name);
const std::string& known_ros_types();
// The values of a record type's flat vector (0 for the other types).
size_t record_size(RemoteType t);
// The module whose SO is a record type's flat vector ("vision.PlanOut"; "" for the others).
const char* record_module(RemoteType t);
// Throws ConfigError at `where` when a record type's vector (`what`, n values) does not have
// the record's size; nothing for the other types.
void check_record_size(RemoteType t, size_t n, const std::string& what, const SourceLocation& where);

struct RemotePublish {
  std::string topic;  // ROS name without the leading slash: "grasp/plan" (DDS: "rt/grasp/plan")
  RemoteType type = RemoteType::kFloat64MultiArray;
  std::string from;             // "vision.matcher.so[a, b]" (a vector, from the part root) ...
  std::string from_blackboard;  // ... or a blackboard (images)
  double rate_hz = 0;           // 0 = every cycle of the source's loop
  // The header's frame_id (JointState, Image, the records): "" = the type's default (an image:
  // the board's name; a record: "hcs", the stereo head's frame; JointState: none).
  std::string frame_id;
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
  // A sample older than this is stale (0 = never; default: the deadline), its age counted from
  // its source time (the header stamp, else the DDS source timestamp) when the publisher shares
  // this host's clock (Cyclone's participant hostname) or clock_tolerance is given, else from
  // its arrival. A stale sample is counted and never used.
  Duration max_age{0};
  // > 0: the publishers' clocks agree with this one within this much (synchronised hosts), so
  // the source time counts for every publisher; a source time further in the future than this
  // falls back to the arrival.
  Duration clock_tolerance{0};
  RemoteQos qos = RemoteQos::reader_default();
  SourceLocation where;
  std::map<std::string, SourceLocation> where_of;
};

struct RemoteConfig : PartExtension {
  bool enabled = false;
  int domain = -1;          // the DDS domain; -1: not given (resolve_domain picks one)
  std::string domain_from;  // why that domain: "--domain", "remote.domain at file:line", ...
  // The ROS 2 node the part announces on ros_discovery_info: its name ("" = the part's name,
  // made a valid node name) and namespace ("/" default).
  std::string node_name;
  std::string node_namespace = "/";
  // Publish the part's ROS time on /clock (rosgraph_msgs/msg/Clock) every cycle of its fastest
  // loop: the wall clock, or the virtual time under the simulated clock (`remote.publish_clock`).
  bool publish_clock = false;
  std::vector<RemotePublish> publish;
  std::vector<RemoteSubscribe> subscribe;
  SourceLocation where;
};

// The domain a part joins: `--domain` (domain_from says so), else the config's `remote.domain`,
// else the environment's ROS_DOMAIN_ID (0..232), else 0. Sets domain and domain_from; throws
// ConfigError for a ROS_DOMAIN_ID that is not a domain id.
void resolve_domain(RemoteConfig& c);

// The part's remote edges, read by the `remote:` config section of mcakit::dds (made empty,
// enabled false, on first use).
inline RemoteConfig& remote_config(Part& part) { return part.extension<RemoteConfig>(); }
const RemoteConfig& remote_config(const Part& part);  // a default (disabled) when none

}  // namespace mca
