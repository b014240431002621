// Endpoint and participant QoS of the bridge (dds_qos.h).
#include "dds_qos.h"

namespace mca {
namespace dds_detail {

namespace {

// USER_DATA of every endpoint, in the "key=value;" form ROS 2 uses (rmw_cyclonedds puts
// "typehash=RIHS01_...;" there; without a typehash ROS 2 treats the hash as unknown and still
// matches).
constexpr char kEndpointUserData[] = "mcakit=0.1;";
constexpr char kParticipantUserData[] = "enclave=/;";

dds_duration_t to_dds(Duration d) { return d.count() > 0 ? dds_duration_t(d.count()) : DDS_INFINITY; }

}  // namespace

std::string dds_error(const char* what, dds_return_t rc) {
  return std::string(what) + ": " + dds_strretcode(rc < 0 ? rc : -rc);
}

dds_qos_t* make_qos(const RemoteQos& q) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, q.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
  dds_qset_history(qos, q.keep_all ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST, q.depth);
  dds_qset_durability(qos, q.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_deadline(qos, to_dds(q.deadline));
  dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, to_dds(q.lease));
  dds_qset_userdata(qos, kEndpointUserData, sizeof kEndpointUserData - 1);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &xcdr1);
  return qos;
}

dds_qos_t* make_participant_qos() {
  dds_qos_t* pq = dds_create_qos();
  dds_qset_userdata(pq, kParticipantUserData, sizeof kParticipantUserData - 1);
  return pq;
}

}  // namespace dds_detail
}  // namespace mca
