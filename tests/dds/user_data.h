// The USER_DATA of the writer of `topic` as DDS discovery announces it (the built-in
// publication topic), read by the participant `pp`; "" when none was seen within `timeout`.
// rmw_cyclonedds puts "typehash=RIHS01_...;" there.
#pragma once
#include <dds/dds.h>

#include <chrono>
#include <string>

namespace mca::test {

inline std::string writer_user_data(dds_entity_t pp, const std::string& topic, std::chrono::milliseconds timeout) {
  const dds_entity_t r = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  const dds_entity_t ws = dds_create_waitset(pp);
  dds_waitset_attach(ws, dds_create_readcondition(r, DDS_ANY_STATE), 0);
  std::string user;
  for (const auto end = std::chrono::steady_clock::now() + timeout; user.empty() && std::chrono::steady_clock::now() < end;) {
    dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100));
    void* s[16] = {nullptr};
    dds_sample_info_t si[16];
    const int n = dds_take(r, s, si, 16, 16);
    for (int i = 0; i < n; ++i) {
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(s[i]);
      if (!si[i].valid_data || !e->topic_name || topic != e->topic_name) continue;
      void* ud = nullptr;
      size_t sz = 0;
      if (dds_qget_userdata(e->qos, &ud, &sz) && ud) user.assign(static_cast<char*>(ud), sz);
      dds_free(ud);
    }
    if (n > 0) dds_return_loan(r, s, n);
  }
  dds_delete(ws);
  dds_delete(r);
  return user;
}

}  // namespace mca::test
