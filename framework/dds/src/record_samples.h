// mcakit's records as their ROS 2 messages (mcakit_msgs/msg/GraspPlan, StereoMatches; IDL in
// framework/dds/idl/mcakit_msgs.idl): a flat record vector (remote_config.h record_size, the
// layout of vision.PlanOut or vision.MatchesOut) written as the message with named fields,
// and a received message read back into the flat vector, so that a part's modules see the
// same values either way. Used by the bridge's publishing thread and its listeners; nothing
// here allocates.
#pragma once
#include <dds/dds.h>

#include <cstddef>
#include <cstdint>

#include "mca/remote_config.h"
#include "mcakit_msgs.h"

namespace mca {
namespace dds_detail {

// The sequences a sample points into while it is written (one per publication).
struct RecordScratch {
  static constexpr int kFingers = 3, kRegion = 256;
  mcakit_msgs_msg_dds__GraspFinger_ fingers[kFingers];
  mcakit_msgs_msg_dds__ImagePoint_ region[kFingers][kRegion];
  mcakit_msgs_msg_dds__StereoMatch_ matches[kFingers];
};

// Writes the flat record `v` (record_size(type) values) as its message: header stamp the
// record's own time (its element 1, the part's clock in ns) as ROS time, that is the wall clock
// of that moment, or the virtual time itself when `virtual_time`; header frame_id `frame_id`;
// DDS source timestamp `source` (the wall-clock time of the capture).
dds_return_t write_record(dds_entity_t writer, RemoteType type, const double* v, const char* frame_id, bool virtual_time,
                          dds_time_t source, RecordScratch& scratch);

// A received record message into the flat layout `out` (record_size(type) values): its time
// element the header stamp on this part's clock (the monotonic moment of that wall-clock time,
// or the stamp itself when `virtual_time`). False, with `why` said, for a message that does not
// fit the layout (more fingers or region points than it holds).
bool record_values(RemoteType type, const void* sample, bool virtual_time, double* out, const char*& why);

// The header stamp of a received record message.
const builtin_interfaces_msg_dds__Time_* record_stamp(RemoteType type, const void* sample);

// ROS time of a moment `t_ns` on the part's clock: the wall clock of that monotonic moment, or
// `t_ns` itself under the simulated clock.
void ros_stamp(int64_t t_ns, bool virtual_time, builtin_interfaces_msg_dds__Time_& out);

}  // namespace dds_detail
}  // namespace mca
