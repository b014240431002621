// Incompatible QoS, as the bridge reports it (dds_bridge_impl.h): Cyclone tells a reader that
// it refused a writer (REQUESTED_INCOMPATIBLE_QOS) and a writer that it refused a reader
// (OFFERED_INCOMPATIBLE_QOS), with the policy but not the peer. The peer is found among the
// endpoints of the topic the built-in topics revealed (note_endpoint): those of the same type
// the local end has not matched. Each event is one stderr line and a count (the summary, the
// subscription's `<name>_incompatible` element).
#include <cstring>

#include "dds_bridge_impl.h"
#include "dds_qos.h"

namespace mca {

using dds_detail::guid_prefix_text;
using dds_detail::policy_name;
using dds_detail::qos_text;

namespace {

bool same_guid(const dds_guid_t& a, const dds_guid_t& b) { return std::memcmp(a.v, b.v, sizeof a.v) == 0; }
bool same_participant(const dds_guid_t& a, const dds_guid_t& b) { return std::memcmp(a.v, b.v, 12) == 0; }

// The GUIDs of the endpoints `end` (a reader or a writer) has matched.
std::vector<dds_guid_t> matched_guids(dds_entity_t end, bool end_is_reader) {
  dds_instance_handle_t handles[64];
  const dds_return_t n = end_is_reader ? dds_get_matched_publications(end, handles, 64)
                                       : dds_get_matched_subscriptions(end, handles, 64);
  std::vector<dds_guid_t> out;
  for (dds_return_t i = 0; i < n && i < 64; ++i) {
    dds_builtintopic_endpoint_t* e = end_is_reader ? dds_get_matched_publication_data(end, handles[i])
                                                   : dds_get_matched_subscription_data(end, handles[i]);
    if (!e) continue;
    out.push_back(e->key);
    dds_builtintopic_free_endpoint(e);
  }
  return out;
}

}  // namespace

void DdsBridge::Impl::note_endpoint(const dds_builtintopic_endpoint_t& e, bool writer) {
  if (same_participant(e.participant_key, own_guid)) return;
  std::lock_guard<std::mutex> lock(seen_mutex);
  std::vector<SeenEndpoint>& list = writer ? seen_writers : seen_readers;
  for (const SeenEndpoint& s : list)
    if (same_guid(s.key, e.key)) return;
  list.push_back(SeenEndpoint{e.topic_name, e.type_name, qos_text(e.qos), e.key, e.participant_key});
}

std::string DdsBridge::Impl::unmatched_peers(dds_entity_t end, bool end_is_reader, const std::string& topic, const char* type) {
  // The built-in topic's samples not yet taken (the refused endpoint was just discovered).
  if (end_is_reader && builtin_pubs > 0) on_builtin_pub(builtin_pubs, this);
  if (!end_is_reader && builtin_subs > 0) on_builtin_sub(builtin_subs, this);
  const std::vector<dds_guid_t> matched = matched_guids(end, end_is_reader);
  std::string out;
  std::lock_guard<std::mutex> lock(seen_mutex);
  for (const SeenEndpoint& s : end_is_reader ? seen_writers : seen_readers) {
    if (s.topic != "rt/" + topic || s.type != type) continue;
    bool is_matched = false;
    for (const dds_guid_t& g : matched) is_matched |= same_guid(g, s.key);
    if (is_matched) continue;
    out += std::string(out.empty() ? "" : "; ") + "participant " + guid_prefix_text(s.participant) + " (" +
           (end_is_reader ? "it offers " : "it requests ") + s.qos + ")";
  }
  return out.empty() ? std::string("a participant not yet seen on the built-in topics") : out;
}

void DdsBridge::Impl::on_requested_incompatible(dds_entity_t reader, const dds_requested_incompatible_qos_status_t st,
                                                void* arg) {
  Sub& s = listener_arg<Sub>(arg);
  if (st.total_count_change <= 0) return;
  s.status->incompatible.fetch_add(uint64_t(st.total_count_change));
  const std::string peers = s.impl->unmatched_peers(reader, true, s.config.topic, dds_type_name(s.config.type));
  s.impl->say("rt/" + s.config.topic + ": a publisher with incompatible QoS, policy " + policy_name(st.last_policy_id) +
              ", from " + peers + "; this subscription requests " + qos_text(s.config.qos) +
              ": not matched (counted in the summary and " + s.config.name + "_incompatible)");
}

void DdsBridge::Impl::on_offered_incompatible(dds_entity_t writer, const dds_offered_incompatible_qos_status_t st, void* arg) {
  Pub& p = listener_arg<Pub>(arg);
  if (st.total_count_change <= 0) return;
  p.incompatible.fetch_add(uint64_t(st.total_count_change));
  const std::string peers = p.impl->unmatched_peers(writer, false, p.config.topic, dds_type_name(p.config.type));
  p.impl->say("rt/" + p.config.topic + ": a subscriber with incompatible QoS, policy " + policy_name(st.last_policy_id) +
              ", from " + peers + "; this publication offers " + qos_text(p.config.qos) +
              ": not matched (counted in the summary)");
}

}  // namespace mca
