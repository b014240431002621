// A sample's age by its own time (dds_bridge_impl.h): the header stamp a ROS 2 publisher sets
// (JointState, Image), else the DDS source timestamp (the writer's clock when it wrote; mcakit
// writes the capture time there). Both are wall-clock times of the writer's host, so they
// count only when that host's clock is this one: the writer's participant announces this
// hostname (Cyclone's __Hostname property) or the subscription says the clocks agree within
// clock_tolerance. Otherwise the age counts from the arrival. A sample already older than
// max_age on arrival is stale: counted, its first said, never used.
#include <unistd.h>

#include <cstring>
#include <cstdio>
#include <ctime>
#include <string>

#include "dds_bridge_impl.h"
#include "dds_qos.h"

namespace mca {

namespace {

// The participant `key`'s __Hostname, read from the built-in participant reader ("" if unknown).
std::string participant_host(dds_entity_t reader, const dds_guid_t& key) {
  constexpr int kMax = 64;
  void* samples[kMax] = {nullptr};
  dds_sample_info_t infos[kMax];
  const int n = dds_read(reader, samples, infos, kMax, kMax);
  std::string host;
  for (int i = 0; i < n; ++i) {
    if (!infos[i].valid_data) continue;
    const auto* p = static_cast<const dds_builtintopic_participant_t*>(samples[i]);
    if (std::memcmp(p->key.v, key.v, sizeof key.v) != 0) continue;
    char* v = nullptr;
    if (dds_qget_prop(p->qos, "__Hostname", &v) && v) {
      host = v;
      dds_free(v);
    }
  }
  if (n > 0) dds_return_loan(reader, samples, n);
  return host;
}

std::string ms_text(int64_t ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f ms", double(ns) / 1e6);
  return buf;
}

}  // namespace

void DdsBridge::Impl::watch_participants(bool any_subscription) {
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) == 0) hostname = host;
  if (any_subscription) builtin_participants = dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr);
}

DdsBridge::Impl::Sub::WriterClock DdsBridge::Impl::writer_clock(Sub& s, dds_entity_t reader, dds_instance_handle_t writer) {
  for (size_t i = 0; i < s.clocks_known; ++i)
    if (s.clocks[i].writer == writer) return s.clocks[i];
  Sub::WriterClock c{writer, false, false};
  dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader, writer);
  if (!e) return c;
  void* ud = nullptr;
  size_t n = 0;
  if (dds_qget_userdata(e->qos, &ud, &n) && ud) {
    c.virtual_stamps = std::string(static_cast<const char*>(ud), n).find(dds_detail::kVirtualClockMark) != std::string::npos;
    dds_free(ud);
  }
  const std::string host = builtin_participants > 0 ? participant_host(builtin_participants, e->participant_key) : "";
  dds_builtintopic_free_endpoint(e);
  if (host.empty() || hostname.empty()) return c;  // not yet known: asked again with its next sample
  c.same = host == hostname;
  s.clocks[s.clocks_known < s.clocks.size() ? s.clocks_known++ : writer % s.clocks.size()] = c;
  return c;
}

// A writer whose header stamps are virtual time (a part on the simulated clock) is aged by its
// DDS source timestamp, the wall clock of its capture, as ROS 2 writes it also under sim time.
int64_t DdsBridge::Impl::age_on_arrival(Sub& s, dds_entity_t reader, const dds_sample_info_t& info,
                                        const builtin_interfaces_msg_dds__Time_* stamp, int64_t wall_now) {
  const int64_t tolerance = s.config.clock_tolerance.count();
  const Sub::WriterClock c = writer_clock(s, reader, info.publication_handle);
  if (tolerance <= 0 && !c.same) return 0;
  int64_t source = info.source_timestamp;
  if (stamp && !c.virtual_stamps && (stamp->sec != 0 || stamp->nanosec != 0))
    source = int64_t(stamp->sec) * 1000000000 + stamp->nanosec;
  const int64_t age = wall_now - source;
  if (age < -tolerance) return 0;  // from the future: not this clock after all
  return age > 0 ? age : 0;
}

bool DdsBridge::Impl::stale(Sub& s, int64_t age) {
  const int64_t max_age = s.config.max_age.count();
  if (max_age <= 0 || age <= max_age) return false;
  if (s.status->stale.fetch_add(1) == 0)
    say("rt/" + s.config.topic + ": a sample " + ms_text(age) + " old by its source time, older than max_age " +
        ms_text(max_age) + ": stale, not used (counted in the summary and " + s.config.name + "_stale)");
  return true;
}

}  // namespace mca
