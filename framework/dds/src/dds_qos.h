// How mcakit's DDS endpoints present themselves to ROS 2: the QoS of a writer or reader from
// its `qos:` settings (XCDR1 data, USER_DATA as rmw_cyclonedds writes it), the participant's
// USER_DATA, and error text from a Cyclone return code.
#pragma once
#include <dds/dds.h>

#include <string>

#include "mca/remote_config.h"

namespace mca {
namespace dds_detail {

// "what: the return code's name".
std::string dds_error(const char* what, dds_return_t rc);
// The QoS of one endpoint of the ROS 2 type `ros_type` (its USER_DATA carries the type's
// RIHS01 hash, and "clock=sim;" when the part's header stamps are virtual time, so that an
// mcakit subscriber does not age its samples by them); the caller deletes it (dds_delete_qos).
dds_qos_t* make_qos(const RemoteQos& q, const char* ros_type, bool virtual_time = false);
// The USER_DATA mark of an endpoint whose header stamps are virtual time.
constexpr char kVirtualClockMark[] = "clock=sim;";
// "reliable, volatile, keep last 10, no deadline, no lease": what matching compares.
std::string qos_text(const RemoteQos& q);
std::string qos_text(const dds_qos_t* q);
// A GUID's participant prefix as Cyclone prints it: "0110abcd:12345678:9abcdef0".
std::string guid_prefix_text(const dds_guid_t& g);
// "DEADLINE", "RELIABILITY", ... (DDS's policy names).
const char* policy_name(uint32_t policy_id);
// The participant's QoS (its USER_DATA); the caller deletes it.
dds_qos_t* make_participant_qos();

}  // namespace dds_detail
}  // namespace mca
