// The mcakit_msgs records' flat vectors (mca/remote_config.h): their sizes, the modules that
// make them, and the load-time check that a record's vector is one.
#include "mca/remote_config.h"

namespace mca {

// The flat layouts of modules/vision/plan_vector.cpp (vision.PlanOut: 14 values, then 3
// fingers of 11 + 2 x 256) and modules/vision/matches_vector.cpp (vision.MatchesOut: 22, then
// 3 points of 13). record_samples.cpp reads and writes them.
size_t record_size(RemoteType t) {
  switch (t) {
    case RemoteType::kGraspPlan: return 14 + 3 * (11 + 2 * 256);
    case RemoteType::kStereoMatches: return 22 + 3 * 13;
    default: return 0;
  }
}

const char* record_module(RemoteType t) {
  switch (t) {
    case RemoteType::kGraspPlan: return "vision.PlanOut";
    case RemoteType::kStereoMatches: return "vision.MatchesOut";
    default: return "";
  }
}

void check_record_size(RemoteType t, size_t n, const std::string& what, const SourceLocation& where) {
  const size_t want = record_size(t);
  if (want == 0 || n == want) return;
  throw ConfigError(where, what + ": a " + ros_type_name(t) + " travels as the flat record of " + record_module(t) + " (" +
                               std::to_string(want) + " values: its whole SO, or an input of that size), but this vector has " +
                               std::to_string(n) + "; publish " + record_module(t) + "'s SO, or use std_msgs/msg/Float64MultiArray");
}

}  // namespace mca
