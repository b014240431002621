// Endpoint and participant QoS of the bridge (dds_qos.h).
#include "dds_qos.h"

#include "type_hash.h"

#include <cstdio>

namespace mca {
namespace dds_detail {

namespace {

// USER_DATA of every endpoint, in the "key=value;" form ROS 2 uses: rmw_cyclonedds puts
// "typehash=RIHS01_...;" there (type_hash.h), and mcakit its own version.
constexpr char kEndpointUserData[] = "mcakit=0.1;";
constexpr char kParticipantUserData[] = "enclave=/;";

dds_duration_t to_dds(Duration d) { return d.count() > 0 ? dds_duration_t(d.count()) : DDS_INFINITY; }

}  // namespace

std::string dds_error(const char* what, dds_return_t rc) {
  return std::string(what) + ": " + dds_strretcode(rc < 0 ? rc : -rc);
}

dds_qos_t* make_qos(const RemoteQos& q, const char* ros_type, bool virtual_time) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, q.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
  dds_qset_history(qos, q.keep_all ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST, q.depth);
  dds_qset_durability(qos, q.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_deadline(qos, to_dds(q.deadline));
  dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, to_dds(q.lease));
  const std::string user =
      "typehash=" + rihs01(ros_type) + ";" + kEndpointUserData + (virtual_time ? kVirtualClockMark : "");
  dds_qset_userdata(qos, user.data(), user.size());
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &xcdr1);
  return qos;
}

namespace {

std::string duration_text(dds_duration_t d, const char* none) {
  if (d == DDS_INFINITY) return none;
  char buf[48];
  if (d % DDS_MSECS(1) == 0) std::snprintf(buf, sizeof buf, "%lld ms", static_cast<long long>(d / DDS_MSECS(1)));
  else std::snprintf(buf, sizeof buf, "%.3f ms", double(d) / 1e6);
  return buf;
}

std::string qos_words(bool reliable, bool transient_local, bool keep_all, int depth, dds_duration_t deadline,
                      dds_duration_t lease) {
  return std::string(reliable ? "reliable" : "best_effort") + ", " + (transient_local ? "transient_local" : "volatile") + ", " +
         (keep_all ? std::string("keep all") : "keep last " + std::to_string(depth)) + ", deadline " +
         duration_text(deadline, "none") + ", liveliness lease " + duration_text(lease, "none");
}

}  // namespace

std::string qos_text(const RemoteQos& q) {
  return qos_words(q.reliable, q.transient_local, q.keep_all, q.depth, to_dds(q.deadline), to_dds(q.lease));
}

std::string qos_text(const dds_qos_t* q) {
  if (!q) return "(unknown QoS)";
  dds_reliability_kind_t rel = DDS_RELIABILITY_BEST_EFFORT;
  dds_durability_kind_t dur = DDS_DURABILITY_VOLATILE;
  dds_history_kind_t hist = DDS_HISTORY_KEEP_LAST;
  dds_liveliness_kind_t live = DDS_LIVELINESS_AUTOMATIC;
  dds_duration_t blocking = 0, deadline = DDS_INFINITY, lease = DDS_INFINITY;
  int32_t depth = 1;
  dds_qget_reliability(q, &rel, &blocking);
  dds_qget_durability(q, &dur);
  dds_qget_history(q, &hist, &depth);
  dds_qget_deadline(q, &deadline);
  dds_qget_liveliness(q, &live, &lease);
  return qos_words(rel == DDS_RELIABILITY_RELIABLE, dur != DDS_DURABILITY_VOLATILE, hist == DDS_HISTORY_KEEP_ALL, depth,
                   deadline, lease);
}

std::string guid_prefix_text(const dds_guid_t& g) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%02x%02x%02x%02x:%02x%02x%02x%02x:%02x%02x%02x%02x", g.v[0], g.v[1], g.v[2], g.v[3], g.v[4],
                g.v[5], g.v[6], g.v[7], g.v[8], g.v[9], g.v[10], g.v[11]);
  return buf;
}

const char* policy_name(uint32_t id) {
  switch (id) {
    case DDS_DURABILITY_QOS_POLICY_ID: return "DURABILITY";
    case DDS_PRESENTATION_QOS_POLICY_ID: return "PRESENTATION";
    case DDS_DEADLINE_QOS_POLICY_ID: return "DEADLINE";
    case DDS_LATENCYBUDGET_QOS_POLICY_ID: return "LATENCY_BUDGET";
    case DDS_OWNERSHIP_QOS_POLICY_ID: return "OWNERSHIP";
    case DDS_LIVELINESS_QOS_POLICY_ID: return "LIVELINESS";
    case DDS_PARTITION_QOS_POLICY_ID: return "PARTITION";
    case DDS_RELIABILITY_QOS_POLICY_ID: return "RELIABILITY";
    case DDS_DESTINATIONORDER_QOS_POLICY_ID: return "DESTINATION_ORDER";
    case DDS_HISTORY_QOS_POLICY_ID: return "HISTORY";
    case DDS_TYPE_CONSISTENCY_ENFORCEMENT_QOS_POLICY_ID: return "TYPE_CONSISTENCY_ENFORCEMENT";
    case DDS_DATA_REPRESENTATION_QOS_POLICY_ID: return "DATA_REPRESENTATION";
    default: return "(another policy)";
  }
}

dds_qos_t* make_participant_qos() {
  dds_qos_t* pq = dds_create_qos();
  dds_qset_userdata(pq, kParticipantUserData, sizeof kParticipantUserData - 1);
  return pq;
}

}  // namespace dds_detail
}  // namespace mca
