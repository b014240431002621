// The bridge's listeners (dds_bridge_impl.h), called on Cyclone's listener thread: a
// subscription's samples are validated and the newest handed to its RemoteInput's mailbox (or
// an image into its board's), its writers' liveliness, deadlines and matches are counted, and
// the built-in publication and subscription topics reveal endpoints of a bridged topic name
// with another type.
#include <cmath>
#include <cstring>
#include <ctime>
#include <type_traits>

#include "dds_bridge_impl.h"
#include "ros_samples.h"
#include "mca/say.h"

namespace mca {

using dds_detail::image_mismatch;
using dds_detail::vector_values;

namespace {

// Built-in DCPSPublication / DCPSSubscription: a writer of a subscribed topic name, or a
// reader of a published one, with another type. `ends` are the subs or the pubs; `counter`
// gives an end's count of such endpoints.
template <class End, class Counter>
void foreign_endpoints(DdsBridge::Impl& b, dds_entity_t reader, const std::vector<std::unique_ptr<End>>& ends, Counter counter,
                       const char* who) {
  constexpr int kMax = 16;
  void* samples[kMax] = {nullptr};
  dds_sample_info_t infos[kMax];
  const int n = dds_take(reader, samples, infos, kMax, kMax);
  for (int i = 0; i < n; ++i) {
    if (!infos[i].valid_data || infos[i].instance_state != DDS_IST_ALIVE || infos[i].view_state != DDS_VST_NEW) continue;
    const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
    if (!e->topic_name || !e->type_name) continue;
    bool noted = false;
    for (auto& end : ends) {
      if (("rt/" + end->config.topic) != e->topic_name) continue;
      if (!noted) b.note_endpoint(*e, std::is_same<End, DdsBridge::Impl::Sub>::value);  // a writer of a subscribed topic
      noted = true;
      if (std::strcmp(e->type_name, dds_type_name(end->config.type)) == 0) continue;
      if (counter(*end).fetch_add(1) == 0)
        b.say(std::string("rt/") + end->config.topic + ": a " + who + " of type " + e->type_name + ", not " +
              dds_type_name(end->config.type) + ": it cannot match (counted in the summary)");
    }
  }
  if (n > 0) dds_return_loan(reader, samples, n);
}

// Whether a vector sample fits its input: the right number of values (and of names), all
// finite. A rejected one is counted and its first of each kind said.
bool accept_values(DdsBridge::Impl::Sub& s, const double* values, uint32_t length, bool named) {
  RemoteInput& in = *s.input;
  if (length != in.size() || !named) {
    if (in.rejected_size.fetch_add(1) == 0)
      s.impl->say("rt/" + s.config.topic + ": a sample of " + std::to_string(length) + " values" +
                  (named ? "" : " and another number of names") + ", expected " + std::to_string(in.size()) + " (" +
                  s.input->path() + "): rejected (counted in the summary)");
    return false;
  }
  bool finite = true;
  for (uint32_t k = 0; k < length; ++k) finite &= std::isfinite(values[k]);
  if (!finite) {
    if (in.rejected_nan.fetch_add(1) == 0)
      s.impl->say("rt/" + s.config.topic + ": a sample with NaN or infinity: rejected (counted in the summary)");
    return false;
  }
  return true;
}

// The newest accepted values into the input's mailbox, stamped with the moment they were
// sent (monotonic ns: their arrival less their age on arrival) and with their arrival.
void deliver(DdsBridge::Impl::Sub& s, const double* values, int64_t arrival, int64_t age, dds_instance_handle_t writer) {
  RemoteInput& in = *s.input;
  double* out = in.mailbox().write_buffer();
  std::memcpy(out, values, in.size() * sizeof(double));
  out[in.size()] = double(arrival - age);
  out[in.size() + 1] = double(arrival);
  in.mailbox().publish();
  s.last_writer.store(writer, std::memory_order_relaxed);
  in.writer_alive.store(true, std::memory_order_relaxed);
  if (in.notify) futex_wake(in.notify);
}

int64_t wall_now_ns() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// A JointState's or a record's header stamp (a Float64MultiArray has none).
const builtin_interfaces_msg_dds__Time_* stamp_of(RemoteType t, const void* sample) {
  if (record_size(t)) return dds_detail::record_stamp(t, sample);
  if (t != RemoteType::kJointState) return nullptr;
  return &static_cast<const sensor_msgs_msg_dds__JointState_*>(sample)->header.stamp;
}

// The values of a received sample: a Float64MultiArray's data, a JointState's positions, a
// record read into its flat vector (s.record_in). False, counted, when a record does not fit it.
bool sample_values(DdsBridge::Impl::Sub& s, const void* sample, const double*& values, uint32_t& length, bool& named) {
  if (!record_size(s.config.type)) {
    named = vector_values(s.config.type, sample, values, length);
    return true;
  }
  named = true;
  const char* why = "";
  if (!dds_detail::record_values(s.config.type, sample, s.impl->virtual_time, s.record_in.data(), why)) {
    s.input->rejected_size.fetch_add(1);
    if (s.record_refused.fetch_add(1) == 0)
      s.impl->say("rt/" + s.config.topic + ": a " + ros_type_name(s.config.type) + " with " + why +
                  ", more than the flat record holds: rejected (counted in the summary)");
    return false;
  }
  values = s.record_in.data();
  length = uint32_t(s.record_in.size());
  return true;
}

}  // namespace

void DdsBridge::Impl::say(const std::string& line) {
  say_line("mca: remote: " + line);
}

void DdsBridge::Impl::on_data(dds_entity_t reader, void* arg) {
  Sub& s = listener_arg<Sub>(arg);
  RemoteInput& in = *s.input;
  constexpr int kMax = 16;
  void* samples[kMax] = {nullptr};
  dds_sample_info_t infos[kMax];
  for (;;) {
    for (auto& p : samples) p = nullptr;  // loaned by Cyclone each time
    const int n = dds_take(reader, samples, infos, kMax, kMax);
    if (n <= 0) break;
    const int64_t arrival = monotonic_now().count(), wall = wall_now_ns();
    const double* newest = nullptr;
    int64_t newest_age = 0;
    dds_instance_handle_t newest_writer = 0;
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const double* values = nullptr;
      uint32_t length = 0;
      bool named = true;
      in.received.fetch_add(1, std::memory_order_relaxed);
      if (!sample_values(s, samples[i], values, length, named)) continue;
      if (!accept_values(s, values, length, named)) continue;
      const int64_t age = s.impl->age_on_arrival(s, reader, infos[i], stamp_of(s.config.type, samples[i]), wall);
      if (s.impl->stale(s, age)) continue;
      if (values == s.record_in.data()) {  // the next record is read into the same buffer
        s.record_newest.swap(s.record_in);
        values = s.record_newest.data();
      }
      newest = values;
      newest_age = age;
      newest_writer = infos[i].publication_handle;
    }
    if (newest) deliver(s, newest, arrival, newest_age, newest_writer);
    dds_return_loan(reader, samples, n);
    if (n < kMax) break;
  }
}

// An image subscription: each image is deserialised into the preallocated sample (one at a
// time; Cyclone reuses its pixel buffer when the image fits, so a fitting image costs no
// allocation of the sample's), checked against the board and, when it fits, its pixels
// copied into the module's preallocated mailbox. A rejected one is counted, never copied.
void DdsBridge::Impl::on_image(dds_entity_t reader, void* arg) {
  Sub& s = listener_arg<Sub>(arg);
  RemoteBoardInput& in = *s.board_input;
  sensor_msgs_msg_dds__Image_& m = *s.image;
  void* samples[1] = {&m};
  dds_sample_info_t info;
  while (dds_take(reader, samples, &info, 1, 1) == 1) {
    if (!info.valid_data) continue;
    in.received.fetch_add(1, std::memory_order_relaxed);
    const uint32_t step = uint32_t(in.cols()) * s.pixel_size;
    if (const char* why = image_mismatch(m, in.cols(), in.rows(), s.encoding, s.pixel_size, in.pixel_bytes())) {
      if (in.rejected.fetch_add(1) == 0)
        s.impl->say("rt/" + s.config.topic + ": an image of " + std::to_string(m.width) + "x" + std::to_string(m.height) + " " +
                    (m.encoding ? m.encoding : "(no encoding)") + ", step " + std::to_string(m.step) + ", " +
                    std::to_string(m.data._length) + " bytes: " + why + " (" + std::to_string(in.cols()) + "x" +
                    std::to_string(in.rows()) + " " + s.encoding + ", step " + std::to_string(step) + ", blackboard " +
                    in.board + "): rejected (counted in the summary)");
      continue;
    }
    const int64_t age = s.impl->age_on_arrival(s, reader, info, &m.header.stamp, wall_now_ns());
    if (s.impl->stale(s, age)) continue;
    dds_detail::copy_image(m, in.pixels(), s.pixel_size);
    in.set_arrival(monotonic_now().count() - age);
    in.publish();
    s.last_writer.store(info.publication_handle, std::memory_order_relaxed);
    in.writer_alive.store(true, std::memory_order_relaxed);
    if (in.notify) futex_wake(in.notify);
  }
}

// Liveliness only lowers `writer_alive` (an accepted sample raises it): when no writer is
// alive, or when the one whose sample is shown is lost. A new writer is not alive to the
// subscription before it sends a sample that is used.
void DdsBridge::Impl::on_liveliness(dds_entity_t, const dds_liveliness_changed_status_t status, void* arg) {
  Sub& s = listener_arg<Sub>(arg);
  if (status.alive_count == 0) s.status->writer_alive.store(false, std::memory_order_relaxed);
  if (status.alive_count_change < 0 || status.not_alive_count_change > 0) {
    if (status.last_publication_handle == s.last_writer.load(std::memory_order_relaxed))
      s.status->writer_alive.store(false, std::memory_order_relaxed);
    s.status->lost_writers.fetch_add(1);
    s.impl->say("rt/" + s.config.topic + ": publisher lost (" + std::to_string(status.alive_count) + " alive)");
  }
}

void DdsBridge::Impl::on_deadline(dds_entity_t, const dds_requested_deadline_missed_status_t status, void* arg) {
  Sub& s = listener_arg<Sub>(arg);
  s.status->deadline_missed.fetch_add(status.total_count_change);
}

void DdsBridge::Impl::on_sub_matched(dds_entity_t, const dds_subscription_matched_status_t status, void* arg) {
  Sub& s = listener_arg<Sub>(arg);
  s.matched.store(int(status.current_count));
  if (status.current_count == 0) s.status->writer_alive.store(false);
  s.impl->say("rt/" + s.config.topic + ": " + std::to_string(status.current_count) + " publisher(s) matched");
}

void DdsBridge::Impl::on_pub_matched(dds_entity_t, const dds_publication_matched_status_t status, void* arg) {
  Pub& p = listener_arg<Pub>(arg);
  p.matched.store(int(status.current_count));
  p.impl->say("rt/" + p.config.topic + ": " + std::to_string(status.current_count) + " subscriber(s) matched");
}

void DdsBridge::Impl::on_builtin_pub(dds_entity_t reader, void* arg) {
  Impl& b = listener_arg<Impl>(arg);
  foreign_endpoints(b, reader, b.subs, [](Sub& s) -> std::atomic<uint64_t>& { return s.status->foreign_type; }, "publisher");
}

void DdsBridge::Impl::on_builtin_sub(dds_entity_t reader, void* arg) {
  Impl& b = listener_arg<Impl>(arg);
  foreign_endpoints(b, reader, b.pubs, [](Pub& p) -> std::atomic<uint64_t>& { return p.foreign_type; }, "subscriber");
}

}  // namespace mca
