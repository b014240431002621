// The Cyclone DDS side of remote edges (mca/dds_bridge.h): one participant per part, a
// writer per publication fed by a publishing thread from the loops' taps (dds_publishing.cpp),
// a reader per subscription whose listener (Cyclone's thread, dds_listeners.cpp) validates
// samples and hands the newest to the RemoteInput's mailbox, and a reader of the built-in
// publication topic that notices publishers of a subscribed topic name with another type.
// This file builds those entities and answers the bridge's public calls.
#include <algorithm>
#include <cmath>
#include <ostream>
#include <stdexcept>

#include "dds_bridge_impl.h"
#include "dds_qos.h"
#include "mca/part.h"
#include "ros_samples.h"

namespace mca {

using dds_detail::dds_error;
using dds_detail::make_qos;

namespace {

// Every how many cycles of a loop of `period` a publication of `rate_hz` (0: every cycle) is written.
uint64_t every_cycles(double rate_hz, Duration period) {
  if (rate_hz <= 0) return 1;
  return std::max<uint64_t>(1, uint64_t(std::llround(1.0 / (rate_hz * to_seconds(period)))));
}

}  // namespace

void DdsBridge::Impl::stop_thread() {
  if (!thread.joinable()) return;
  stop.store(true);
  wake.wake();
  thread.join();
}

void DdsBridge::Impl::create_participant(int domain) {
  dds_qos_t* pq = dds_detail::make_participant_qos();
  participant = dds_create_participant(dds_domainid_t(domain), pq, nullptr);
  dds_delete_qos(pq);
  if (participant < 0)
    throw std::runtime_error(dds_error(("remote: cannot create a DDS participant on domain " + std::to_string(domain) +
                                        " (is CYCLONEDDS_URI a valid configuration?)").c_str(),
                                       participant));
  dds_get_guid(participant, &own_guid);
}

dds_entity_t DdsBridge::Impl::create_topic(const std::string& name, RemoteType t) {
  dds_entity_t tp = dds_create_topic(participant, dds_detail::descriptor(t), ("rt/" + name).c_str(), nullptr, nullptr);
  if (tp < 0) throw std::runtime_error(dds_error(("remote: cannot create topic rt/" + name).c_str(), tp));
  return tp;
}

void DdsBridge::Impl::create_writer(Pub& pub) {
  pub.topic = create_topic(pub.config.topic, pub.config.type);
  dds_qos_t* q = make_qos(pub.config.qos, ros_type_name(pub.config.type), virtual_time);
  pub.handed_over.store(true, std::memory_order_release);
  dds_listener_t* l = dds_create_listener(&pub);
  dds_lset_publication_matched(l, on_pub_matched);
  dds_lset_offered_incompatible_qos(l, on_offered_incompatible);
  pub.writer = dds_create_writer(participant, pub.topic, q, l);
  dds_delete_listener(l);
  dds_delete_qos(q);
  if (pub.writer < 0)
    throw std::runtime_error(dds_error(("remote: cannot create a writer for rt/" + pub.config.topic).c_str(), pub.writer));
}

// A publication: its source (an image board, or elements of a module's vector), its writer and
// the tap on the source's loop that feeds the publishing thread.
void DdsBridge::Impl::add_publication(const RemotePublish& p) {
  auto pub = std::make_unique<Pub>();
  pub->config = p;
  pub->impl = this;
  if (!p.from_blackboard.empty()) {
    RemoteBoardSource src = resolve_remote_board(part, p);
    pub->frame_id = p.frame_id.empty() ? p.from_blackboard : p.frame_id;
    create_writer(*pub);
    auto tap = std::make_unique<RemoteBoardOutlet>(src.board, src.codec, every_cycles(p.rate_hz, src.loop_period), &wake);
    pub->board_outlet = tap.get();
    part.add_tap(src.loop, std::move(tap));
    pubs.push_back(std::move(pub));
    return;
  }
  pub->source = resolve_remote_source(part, p);
  if (record_size(p.type)) pub->record = std::make_unique<dds_detail::RecordScratch>();
  pub->frame_id = !p.frame_id.empty() ? p.frame_id : record_size(p.type) ? "hcs" : "";
  // The layout's one dimension is labelled with the element names, "a,b,c"; a long vector
  // (a flat record) with its first and last, "p0..p1582", to keep every sample small.
  for (size_t i = 0; i < pub->source.names.size(); ++i) pub->label += (i ? "," : "") + pub->source.names[i];
  if (pub->label.size() > 1024) pub->label = pub->source.names.front() + ".." + pub->source.names.back();
  for (const auto& nm : pub->source.names) pub->names.push_back(const_cast<char*>(nm.c_str()));
  create_writer(*pub);
  const RemoteSource& src = pub->source;
  auto tap = std::make_unique<RemoteOutlet>(&src.module->vec(src.kind), src.indices, every_cycles(p.rate_hz, src.loop_period), &wake);
  pub->outlet = tap.get();
  part.add_tap(src.loop, std::move(tap));
  pubs.push_back(std::move(pub));
}

// An image subscription's encoding (the board's format must have one) and the sample Cyclone
// deserialises into.
void DdsBridge::Impl::prepare_image_sample(Sub& sub) {
  RemoteBoardInput& in = *sub.board_input;
  int bytes = 0;
  sub.encoding = dds_detail::image_encoding(in.cv_type(), in.rgb(), bytes);
  if (!sub.encoding)
    throw ConfigError(in.board_where, "subscription rt/" + sub.config.topic + ": blackboard '" + in.board +
                                          "' has a format with no sensor_msgs/msg/Image encoding");
  sub.pixel_size = uint32_t(bytes);
  sub.image = dds_detail::new_image_sample(in.pixel_bytes());
}

void DdsBridge::Impl::create_reader(Sub& sub) {
  sub.topic = create_topic(sub.config.topic, sub.config.type);
  dds_qos_t* q = make_qos(sub.config.qos, ros_type_name(sub.config.type));
  sub.handed_over.store(true, std::memory_order_release);
  dds_listener_t* l = dds_create_listener(&sub);
  dds_lset_data_available(l, sub.board_input ? on_image : on_data);
  dds_lset_liveliness_changed(l, on_liveliness);
  dds_lset_requested_deadline_missed(l, on_deadline);
  dds_lset_subscription_matched(l, on_sub_matched);
  dds_lset_requested_incompatible_qos(l, on_requested_incompatible);
  sub.reader = dds_create_reader(participant, sub.topic, q, l);
  dds_delete_listener(l);
  dds_delete_qos(q);
  if (sub.reader < 0)
    throw std::runtime_error(dds_error(("remote: cannot create a reader for rt/" + sub.config.topic).c_str(), sub.reader));
}

// A subscription: the RemoteInput (or RemoteBoardInput) module the loader built for it, and
// its reader.
void DdsBridge::Impl::add_subscription(const RemoteSubscribe& s) {
  auto sub = std::make_unique<Sub>();
  sub->config = s;
  sub->impl = this;
  Module* m = part.find(s.group + "." + s.name);
  if (s.to_blackboard.empty()) {
    sub->input = dynamic_cast<RemoteInput*>(m);
    sub->status = sub->input;
  } else {
    sub->board_input = dynamic_cast<RemoteBoardInput*>(m);
    sub->status = sub->board_input;
  }
  if (!sub->status) throw std::logic_error("remote: subscription module " + s.group + "." + s.name + " is missing");
  if (sub->board_input) prepare_image_sample(*sub);
  if (record_size(s.type)) sub->record_in.assign(record_size(s.type), 0.0), sub->record_newest = sub->record_in;
  sub->status->writer_alive.store(false);
  create_reader(*sub);
  subs.push_back(std::move(sub));
}

// Readers of the built-in topics, for endpoints of a bridged topic name with another type.
void DdsBridge::Impl::watch_foreign_types() {
  handed_over.store(true, std::memory_order_release);
  if (!subs.empty()) {
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_data_available(l, on_builtin_pub);
    builtin_pubs = dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, l);
    dds_delete_listener(l);
  }
  if (!pubs.empty()) {
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_data_available(l, on_builtin_sub);
    builtin_subs = dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, l);
    dds_delete_listener(l);
  }
}

// /clock as ROS 2 publishes it (rosbag2, simulators): rosgraph_msgs/msg/Clock, reliable,
// volatile, keep last 1 (a best-effort reader, rclcpp's ClockQoS, matches it too), written by
// the publishing thread with the newest cycle time of the part's fastest loop.
void DdsBridge::Impl::add_clock() {
  const Loop* fastest = nullptr;
  for (const auto& l : part.loops())
    if (!fastest || l->config().period < fastest->config().period) fastest = l.get();
  if (!fastest) return;
  const dds_entity_t tp = dds_create_topic(participant, &rosgraph_msgs_msg_dds__Clock__desc, "rt/clock", nullptr, nullptr);
  if (tp < 0) throw std::runtime_error(dds_error("remote: cannot create topic rt/clock", tp));
  RemoteQos q;
  q.depth = 1;
  dds_qos_t* qos = make_qos(q, "rosgraph_msgs/msg/Clock", virtual_time);
  clock_writer = dds_create_writer(participant, tp, qos, nullptr);
  dds_delete_qos(qos);
  if (clock_writer < 0) throw std::runtime_error(dds_error("remote: cannot create the writer of rt/clock", clock_writer));
  auto tap = std::make_unique<ClockOutlet>(&wake);
  clock_outlet = tap.get();
  part.add_tap(fastest->name(), std::move(tap));
  say(std::string("publishing the part's ROS time on /clock (") + (virtual_time ? "virtual time" : "the wall clock") +
      ", every cycle of loop '" + fastest->name() + "')");
}

DdsBridge::DdsBridge(Part& part) : impl_(std::make_unique<Impl>(part)) {
  check_remote(part);
  resolve_domain(remote_config(part));
  const RemoteConfig& rc = remote_config(static_cast<const Part&>(part));
  impl_->say("DDS domain " + std::to_string(rc.domain) + " (from " + rc.domain_from + ")");
  impl_->virtual_time = part.sim_clock();
  impl_->create_participant(rc.domain);
  impl_->watch_participants(!rc.subscribe.empty());
  if (rc.publish_clock) impl_->add_clock();
  for (const RemotePublish& p : rc.publish) impl_->add_publication(p);
  for (const RemoteSubscribe& s : rc.subscribe) impl_->add_subscription(s);
  impl_->watch_foreign_types();
  impl_->announce_node();
}

DdsBridge::~DdsBridge() = default;

void DdsBridge::start() {
  if (impl_->thread.joinable() || (impl_->pubs.empty() && !impl_->clock_outlet)) return;
  impl_->stop.store(false);
  impl_->thread = start_named_thread("mca:dds", [this] { impl_->publish_loop(); });
}

void DdsBridge::stop() { impl_->stop_thread(); }

void DdsBridge::set_polling(bool on) {
  if (!impl_->thread.joinable()) impl_->poll = on;
}

DdsBridge::HandOver DdsBridge::hand_over() const { return {impl_->caught.load(), impl_->woken.load()}; }

uint64_t DdsBridge::written(size_t i) const { return impl_->pubs.at(i)->written.load(); }

int DdsBridge::publishers(size_t i) const { return impl_->subs.at(i)->matched.load(); }

bool DdsBridge::all_matched() const {
  for (const auto& p : impl_->pubs)
    if (p->matched.load() == 0) return false;
  for (const auto& s : impl_->subs)
    if (s->matched.load() == 0) return false;
  return true;
}

void DdsBridge::print_summary(std::ostream& out) const {
  const Impl& b = *impl_;
  const RemoteConfig& rc = remote_config(static_cast<const Part&>(b.part));
  out << "remote (DDS domain " << rc.domain << ", from " << rc.domain_from << "):\n";
  for (const auto& p : b.pubs) {
    out << "  publish   rt/" << p->config.topic << " (" << ros_type_name(p->config.type) << ", ";
    if (p->board_outlet) out << "blackboard " << p->config.from_blackboard;
    else out << p->outlet->size() << " values from " << p->config.from;
    out << "): " << p->written.load() << " written, " << p->failed.load() << " failed, " << p->matched.load() << " subscriber(s), "
        << p->foreign_type.load() << " subscriber(s) of another type, " << p->incompatible.load() << " with incompatible QoS\n";
  }
  if (b.clock_outlet)
    out << "  publish   rt/clock (rosgraph_msgs/msg/Clock, " << (b.virtual_time ? "virtual time" : "the wall clock")
        << "): " << b.clock_written.load() << " written\n";
  if (!b.pubs.empty())
    out << "  publishing thread: " << b.caught.load() << " hand-over(s) found while polling, " << b.woken.load()
        << " after a sleep\n";
  for (const auto& s : b.subs) {
    if (const RemoteBoardInput* bi = s->board_input) {
      out << "  subscribe rt/" << s->config.topic << " (" << ros_type_name(s->config.type) << ", into blackboard "
          << s->config.to_blackboard << ", " << bi->cols() << "x" << bi->rows() << " " << s->encoding << "): received "
          << bi->received.load() << ", rejected " << bi->rejected.load() << " not fitting the board, " << bi->foreign_type.load()
          << " publisher(s) of another type, " << bi->incompatible.load() << " with incompatible QoS, " << bi->lost_writers.load()
          << " publisher(s) lost, " << bi->deadline_missed.load()
          << " deadline(s) missed\n";
      continue;
    }
    const RemoteInput& in = *s->input;
    out << "  subscribe rt/" << s->config.topic << " (" << ros_type_name(s->config.type) << ", " << in.size() << " values into "
        << (s->config.to.empty() ? in.path() : s->config.to) << "): received " << in.received.load() << ", rejected "
        << in.rejected_size.load() << " of a wrong size and " << in.rejected_nan.load() << " with NaN/inf, "
        << in.foreign_type.load() << " publisher(s) of another type, " << in.incompatible.load() << " with incompatible QoS, "
        << in.lost_writers.load() << " publisher(s) lost, "
        << in.deadline_missed.load() << " deadline(s) missed\n";
  }
}

}  // namespace mca
