// The core side of remote edges (mca/remote.h): the subscription module, the publication
// tap, and the checks of a `remote:` block against a built part.
#include "mca/remote.h"

#include <linux/futex.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cmath>
#include <ostream>
#include <set>
#include <sstream>

#include "mca/channel.h"
#include "mca/part.h"
#include "mca/registry.h"
#include "mca/resolve.h"

namespace mca {

namespace {
struct TypeName {
  RemoteType type;
  const char* ros;
  const char* dds;
};
const TypeName kTypes[] = {
    {RemoteType::kFloat64MultiArray, "std_msgs/msg/Float64MultiArray", "std_msgs::msg::dds_::Float64MultiArray_"},
    {RemoteType::kJointState, "sensor_msgs/msg/JointState", "sensor_msgs::msg::dds_::JointState_"},
    {RemoteType::kImage, "sensor_msgs/msg/Image", "sensor_msgs::msg::dds_::Image_"},
    {RemoteType::kGraspPlan, "mcakit_msgs/msg/GraspPlan", "mcakit_msgs::msg::dds_::GraspPlan_"},
    {RemoteType::kStereoMatches, "mcakit_msgs/msg/StereoMatches", "mcakit_msgs::msg::dds_::StereoMatches_"},
};
}  // namespace

const char* ros_type_name(RemoteType t) { return kTypes[int(t)].ros; }
const char* dds_type_name(RemoteType t) { return kTypes[int(t)].dds; }
const RemoteType* parse_ros_type(const std::string& name) {
  for (const auto& t : kTypes)
    if (name == t.ros) return &t.type;
  return nullptr;
}
const std::string& known_ros_types() {
  static const std::string s = [] {
    std::string r;
    for (const auto& t : kTypes) r += (r.empty() ? "" : ", ") + std::string(t.ros);
    return r;
  }();
  return s;
}

void futex_wake(std::atomic<int>* word) {
  word->fetch_add(1, std::memory_order_release);
  syscall(SYS_futex, reinterpret_cast<int*>(word), FUTEX_WAKE | FUTEX_PRIVATE_FLAG, 1, nullptr, nullptr, 0);
}

void WakeWord::wake() {
  seq.fetch_add(1, std::memory_order_seq_cst);
  if (sleeping.load(std::memory_order_seq_cst))
    syscall(SYS_futex, reinterpret_cast<int*>(&seq), FUTEX_WAKE | FUTEX_PRIVATE_FLAG, 1, nullptr, nullptr, 0);
}

void WakeWord::wait(int seen, Duration timeout) {
  sleeping.store(1, std::memory_order_seq_cst);
  if (seq.load(std::memory_order_seq_cst) == seen) {  // a wake after this sees `sleeping`
    timespec ts{time_t(timeout.count() / 1000000000LL), long(timeout.count() % 1000000000LL)};
    syscall(SYS_futex, reinterpret_cast<int*>(&seq), FUTEX_WAIT | FUTEX_PRIVATE_FLAG, seen, &ts, nullptr, 0);
  }
  sleeping.store(0, std::memory_order_seq_cst);
}

bool WakeWord::wait_spinning(int seen, TimePoint spin_from, Duration spin_for, Duration timeout, int64_t* late_ns) {
  TimePoint now = monotonic_now();
  if (spin_from > now) {
    wait(seen, spin_from - now);
    if (seq.load(std::memory_order_seq_cst) != seen) return false;  // woken before the window
    now = monotonic_now();
    if (late_ns) *late_ns = (now - spin_from).count();
  }
  const TimePoint end = spin_from + spin_for;
  while (now < end) {
    if (seq.load(std::memory_order_acquire) != seen) return true;
    // Not a busy pause: on a CPU shared with the loop's thread that held the loop back until
    // the window closed (bench_dds saw a third of the samples wait up to 50 us for it). A
    // yield costs about 2 us on the 2-vCPU VM, so the sample is seen within that.
    sched_yield();
    now = monotonic_now();
  }
  wait(seen, timeout);
  return false;
}

void futex_wait(std::atomic<int>* word, int seen, Duration timeout) {
  if (word->load(std::memory_order_acquire) != seen) return;
  timespec ts{time_t(timeout.count() / 1000000000LL), long(timeout.count() % 1000000000LL)};
  syscall(SYS_futex, reinterpret_cast<int*>(word), FUTEX_WAIT | FUTEX_PRIVATE_FLAG, seen, &ts, nullptr, 0);
}

// ---- RemoteInput ------------------------------------------------------------------------

void RemoteInput::configure() {
  names_.clear();
  if (!target.empty()) {
    Endpoint ep = parse_endpoint(target, where);
    Group* g = parent();
    Module& m = detail::walk(*g, ep.path, where, target);
    const std::string vname = m.path() + "." + to_string(ep.kind);
    if (is_output(ep.kind))
      throw ConfigError(where, "subscription '" + name() + "': 'to: " + vname + "' is an output; a subscription writes an input (si or ci)");
    const DataVector& v = m.vec(ep.kind);
    for (uint32_t i : detail::select_elements(v, ep, vname, where)) names_.push_back(v.element(i).name);
  } else {
    for (size_t i = 0; i < fixed_size; ++i) names_.push_back("v" + std::to_string(i));
  }
  n_ = names_.size();
  if (n_ == 0) throw ConfigError(where, "subscription '" + name() + "' has no elements (an empty target, or size 0)");
  std::vector<ElementSpec> spec;
  for (const auto& e : names_) spec.push_back(ElementSpec{e, "", 0.0, "received on rt/" + topic});
  for (const auto& e : spec)
    if (e.name == name() + "_age_s" || e.name == name() + "_alive" || e.name == name() + "_received" ||
        e.name == name() + "_rejected" || e.name == name() + "_foreign" || e.name == name() + "_incompatible" ||
        e.name == name() + "_stale")
      throw ConfigError(where, "subscription '" + name() + "': target element '" + e.name + "' clashes with a status element");
  spec.push_back(ElementSpec{name() + "_age_s", "s", -1.0, "age of the newest sample (-1: none yet)"});
  spec.push_back(ElementSpec{name() + "_alive", "", 0.0, "1 while a sample younger than max_age is there and its publisher lives"});
  spec.push_back(ElementSpec{name() + "_received", "", 0.0, "samples arrived (accepted, rejected or stale)"});
  spec.push_back(ElementSpec{name() + "_rejected", "", 0.0, "samples rejected: a wrong size, NaN or infinity"});
  spec.push_back(ElementSpec{name() + "_foreign", "", 0.0, "publishers of the topic name with another type (they cannot match)"});
  spec.push_back(ElementSpec{name() + "_incompatible", "", 0.0, "publishers refused for incompatible QoS (events)"});
  spec.push_back(ElementSpec{name() + "_stale", "", 0.0, "samples older than max_age on arrival (never used)"});
  declare(VectorKind::kSO, std::move(spec));
  mailbox_ = std::make_unique<Mailbox>(n_ + 2);
  if (!target.empty()) {
    // The edge into the target, resolved with the part's other edges after configure().
    EdgeSpec e;
    e.from = name() + ".so[0:" + std::to_string(n_) + "]";
    e.to = target;
    e.where = where;
    parent()->connect(std::move(e));
  }
}

void RemoteInput::start() {
  have_ = false;
  taken_ = 0;
  while (mailbox_->take()) {
  }
}

void RemoteInput::sense() {
  if (const double* in = mailbox_->take()) {
    so().write(0, in, n_);
    // Under the simulated clock virtual time has no relation to the arrival: the cycle that
    // takes the sample is its arrival.
    arrival_ = simulated_clock() ? now() : TimePoint(int64_t(in[n_]));
    have_ = true;
    ++taken_;
  }
  double age = -1;
  bool alive = false;
  if (have_) {
    age = std::max(0.0, to_seconds(now() - arrival_));
    alive = (max_age.count() == 0 || age <= to_seconds(max_age)) && writer_alive.load(std::memory_order_relaxed);
  }
  so().set(n_, age);
  so().set(n_ + 1, alive ? 1.0 : 0.0);
  so().set(n_ + 3, double(rejected_size.load(std::memory_order_relaxed) + rejected_nan.load(std::memory_order_relaxed)));
  so().set(n_ + 4, double(foreign_type.load(std::memory_order_relaxed)));
  so().set(n_ + 2, double(received.load(std::memory_order_relaxed)));
  so().set(n_ + 5, double(incompatible.load(std::memory_order_relaxed)));
  so().set(n_ + 6, double(stale.load(std::memory_order_relaxed)));
}

void RemoteInput::health(std::ostream& out) const {
  out << "rt/" << topic << ": received " << received.load() << ", rejected " << rejected_size.load()
      << " of a wrong size, " << rejected_nan.load() << " with NaN/inf; deadline missed " << deadline_missed.load()
      << ", publishers lost " << lost_writers.load() << ", publishers of another type " << foreign_type.load()
      << ", refused for incompatible QoS " << incompatible.load() << ", stale on arrival " << stale.load();
}

// ---- RemoteBoardInput -------------------------------------------------------------------

RemoteBoardInput::RemoteBoardInput(std::type_index board_type, const Registry& registry)
    : port_(this, "image", board_type, "the image board the subscription writes (its one writer)"), registry_(registry) {}

void RemoteBoardInput::configure() {
  BlackboardBase* b = port_.board();
  if (!b) throw ConfigError(board_where, "subscription '" + name() + "': blackboard '" + board + "' is not bound");
  const BlackboardType* t = registry_.find_blackboard(b->type_name());
  codec_ = t && t->codec && t->codec->layout && t->codec->restore ? t->codec.get() : nullptr;
  if (!codec_)
    throw ConfigError(board_where, "subscription rt/" + topic + ": blackboard '" + board + "' of type '" + b->type_name() +
                                       "' cannot be written from received messages (only image boards can)");
  unsigned char hdr[kHeader];
  const size_t total = codec_->snapshot_size(*b);
  if (codec_->layout(*b, hdr, kHeader) != kHeader || total < kHeader)
    throw ConfigError(board_where, "subscription rt/" + topic + ": blackboard '" + board + "' has no raw image layout");
  std::memcpy(layout_, hdr, kHeader);
  pixel_bytes_ = total - kHeader;
  std::vector<ElementSpec> spec;
  spec.push_back(ElementSpec{name() + "_age_s", "s", -1.0, "age of the newest image (-1: none yet)"});
  spec.push_back(ElementSpec{name() + "_alive", "", 0.0, "1 while an image younger than max_age is there and its publisher lives"});
  spec.push_back(ElementSpec{name() + "_received", "", 0.0, "images arrived for blackboard " + board + " (accepted, rejected or stale)"});
  spec.push_back(ElementSpec{name() + "_rejected", "", 0.0,
                             "images rejected: width, height, encoding, step or data length not those of the board"});
  spec.push_back(ElementSpec{name() + "_foreign", "", 0.0, "publishers of the topic name with another type (they cannot match)"});
  spec.push_back(ElementSpec{name() + "_incompatible", "", 0.0, "publishers refused for incompatible QoS (events)"});
  spec.push_back(ElementSpec{name() + "_stale", "", 0.0, "samples older than max_age on arrival (never used)"});
  declare(VectorKind::kSO, std::move(spec));
  mailbox_ = std::make_unique<Mailbox>(1 + (kHeader + pixel_bytes_ + 7) / 8);
}

void RemoteBoardInput::start() {
  have_ = false;
  taken_ = 0;
  while (mailbox_->take()) {
  }
}

void RemoteBoardInput::sense() {
  if (const double* in = mailbox_->take()) {
    // As RemoteInput: the arrival, or under the simulated clock the cycle that takes it.
    const TimePoint arrival = simulated_clock() ? now() : TimePoint(int64_t(in[0]));
    if (codec_->restore(*port_.board(), reinterpret_cast<const unsigned char*>(in + 1), kHeader + pixel_bytes_, arrival)) {
      arrival_ = arrival;
      have_ = true;
      ++taken_;
    } else {
      restore_failed.fetch_add(1, std::memory_order_relaxed);
    }
  }
  double age = -1;
  bool alive = false;
  if (have_) {
    age = std::max(0.0, to_seconds(now() - arrival_));
    alive = (max_age.count() == 0 || age <= to_seconds(max_age)) && writer_alive.load(std::memory_order_relaxed);
  }
  so().set(0, age);
  so().set(1, alive ? 1.0 : 0.0);
  so().set(3, double(rejected.load(std::memory_order_relaxed) + restore_failed.load(std::memory_order_relaxed)));
  so().set(4, double(foreign_type.load(std::memory_order_relaxed)));
  so().set(2, double(received.load(std::memory_order_relaxed)));
  so().set(5, double(incompatible.load(std::memory_order_relaxed)));
  so().set(6, double(stale.load(std::memory_order_relaxed)));
}

void RemoteBoardInput::health(std::ostream& out) const {
  out << "rt/" << topic << " into blackboard " << board << ": received " << received.load() << ", rejected "
      << rejected.load() << " not fitting the board (" << cols() << "x" << rows() << "); deadline missed "
      << deadline_missed.load() << ", publishers lost " << lost_writers.load() << ", publishers of another type "
      << foreign_type.load() << ", refused for incompatible QoS " << incompatible.load() << ", stale on arrival " << stale.load();
  if (restore_failed.load()) out << ", " << restore_failed.load() << " the board refused";
}

// ---- RemoteOutlet -----------------------------------------------------------------------

RemoteOutlet::RemoteOutlet(const DataVector* src, std::vector<uint32_t> idx, uint64_t every_n, WakeWord* wake)
    : src_(src), idx_(std::move(idx)), every_n_(every_n ? every_n : 1), wake_(wake), mailbox_(idx_.size() + 1) {}

void RemoteOutlet::capture(const CycleContext& ctx) {
  if (count_++ % every_n_ != 0) return;
  double* out = mailbox_.write_buffer();
  const double* s = src_->data();
  const size_t n = idx_.size();
  for (size_t k = 0; k < n; ++k) out[k] = s[idx_[k]];
  const TimePoint real = monotonic_now();
  out[n] = double((ctx.simulated ? ctx.now : real).count());
  captured_at_.store(real.count(), std::memory_order_release);
  mailbox_.publish();
  if (wake_) wake_->wake();
}

// ---- RemoteBoardOutlet ------------------------------------------------------------------

RemoteBoardOutlet::RemoteBoardOutlet(const BlackboardBase* board, std::shared_ptr<const BoardCodec> codec, uint64_t every_n,
                                     WakeWord* wake)
    : board_(board), codec_(std::move(codec)), capacity_(codec_->snapshot_size(*board)), every_n_(every_n ? every_n : 1),
      wake_(wake), mailbox_((capacity_ + 7) / 8 + 2) {}

void RemoteBoardOutlet::capture(const CycleContext& ctx) {
  if (count_++ % every_n_ != 0) return;
  double* out = mailbox_.write_buffer();
  const size_t n = codec_->snapshot(*board_, reinterpret_cast<unsigned char*>(out + 2), capacity_);
  if (n == 0) return;  // nothing published yet
  out[0] = double(n);
  const TimePoint real = monotonic_now();
  out[1] = double((ctx.simulated ? ctx.now : real).count());
  captured_at_.store(real.count(), std::memory_order_release);
  mailbox_.publish();
  if (wake_) wake_->wake();
}

const unsigned char* RemoteBoardOutlet::take(size_t& n, int64_t& stamp_ns) {
  const double* in = mailbox_.take();
  if (!in) return nullptr;
  n = size_t(in[0]);
  stamp_ns = int64_t(in[1]);
  return reinterpret_cast<const unsigned char*>(in + 2);
}

// ---- checks -----------------------------------------------------------------------------

static std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

RemoteSource resolve_remote_source(const Part& part, const RemotePublish& p) {
  auto it = p.where_of.find("from");
  const SourceLocation w = it != p.where_of.end() ? it->second : p.where;
  Endpoint ep = parse_endpoint(p.from, w);
  RemoteSource s;
  Module& m = detail::walk(const_cast<Group&>(part.root()), ep.path, w, p.from);
  s.module = &m;
  s.kind = ep.kind;
  const std::string vname = m.path() + "." + to_string(ep.kind);
  const DataVector& v = m.vec(ep.kind);
  s.indices = detail::select_elements(v, ep, vname, w);
  if (s.indices.empty()) throw ConfigError(w, "publication rt/" + p.topic + ": " + vname + " has no elements to publish");
  for (uint32_t i : s.indices) s.names.push_back(v.element(i).name);
  Loop* l = part.loop_of(m);
  if (!l) throw ConfigError(w, "publication rt/" + p.topic + ": " + m.path() + " belongs to no loop");
  s.loop = l->name();
  s.loop_period = l->config().period;
  return s;
}

RemoteBoardSource resolve_remote_board(const Part& part, const RemotePublish& p) {
  const SourceLocation w = p.where_of.count("from_blackboard") ? p.where_of.at("from_blackboard") : p.where;
  for (const Channel& c : describe_channels(part)) {
    if (c.kind != ChannelKind::kBlackboard || !c.board || c.board->name() != p.from_blackboard) continue;
    if (c.loop.empty())
      throw ConfigError(w, "publication rt/" + p.topic + ": no module writes blackboard '" + p.from_blackboard + "'");
    RemoteBoardSource s;
    s.board = c.board;
    s.codec = c.codec;
    s.loop = c.loop;
    s.loop_period = part.loop(c.loop)->config().period;
    return s;
  }
  throw ConfigError(w, "publication rt/" + p.topic + ": blackboard '" + p.from_blackboard + "' has no raw form to publish");
}

void check_remote(const Part& part) {
  const RemoteConfig& rc = remote_config(part);
  if (!rc.enabled) return;
  struct Seen {
    RemoteType type;
    size_t size;  // 0 = unknown
    SourceLocation where;
  };
  std::map<std::string, Seen> topics;
  auto note = [&](const std::string& topic, RemoteType type, size_t size, const SourceLocation& where) {
    auto it = topics.find(topic);
    if (it == topics.end()) {
      topics[topic] = Seen{type, size, where};
      return;
    }
    if (it->second.type != type)
      throw ConfigError(where, "topic rt/" + topic + " is " + ros_type_name(type) + " here but " + ros_type_name(it->second.type) +
                                   " at " + it->second.where.str() + "; one topic has one type");
    if (size && it->second.size && size != it->second.size)
      throw ConfigError(where, "topic rt/" + topic + " carries " + std::to_string(size) + " values here but " +
                                   std::to_string(it->second.size) + " at " + it->second.where.str());
    if (!it->second.size) it->second.size = size;
  };
  for (const RemotePublish& p : rc.publish) {
    if (!p.from.empty()) {
      RemoteSource s = resolve_remote_source(part, p);
      if (p.type == RemoteType::kImage)
        throw ConfigError(p.where_of.count("type") ? p.where_of.at("type") : p.where,
                          "publication rt/" + p.topic + ": a vector is published as std_msgs/msg/Float64MultiArray, "
                          "sensor_msgs/msg/JointState or an mcakit_msgs record, not sensor_msgs/msg/Image (images come from_blackboard)");
      if (p.rate_hz > 0 && p.rate_hz > 1.0 / to_seconds(s.loop_period) * 1.000001)
        throw ConfigError(p.where_of.count("rate") ? p.where_of.at("rate") : p.where,
                          "publication rt/" + p.topic + ": rate " + number_text(p.rate_hz) + " Hz is above the rate of loop '" +
                              s.loop + "' (" + format_duration(s.loop_period) + " period)");
      check_record_size(p.type, s.indices.size(), "publication rt/" + p.topic + " from " + p.from, p.where_of.count("type") ? p.where_of.at("type") : p.where);
      note(p.topic, p.type, s.indices.size(), p.where);
    } else {
      const SourceLocation w = p.where_of.count("from_blackboard") ? p.where_of.at("from_blackboard") : p.where;
      BlackboardBase* b = part.blackboard(p.from_blackboard);
      if (!b) {
        std::string names;
        for (const auto& kv : part.blackboards()) names += (names.empty() ? "" : ", ") + kv.first;
        throw ConfigError(w, unknown_message("blackboard", p.from_blackboard, " for the publication rt/" + p.topic, names));
      }
      if (p.type != RemoteType::kImage)
        throw ConfigError(p.where_of.count("type") ? p.where_of.at("type") : p.where,
                          "publication rt/" + p.topic + ": a blackboard is published as sensor_msgs/msg/Image; give 'type: sensor_msgs/msg/Image'");
      if (b->type_name() != "image")
        throw ConfigError(w, "publication rt/" + p.topic + ": blackboard '" + p.from_blackboard + "' is of type '" + b->type_name() +
                                 "'; only image boards are published (as sensor_msgs/msg/Image)");
      RemoteBoardSource s = resolve_remote_board(part, p);
      if (p.rate_hz > 0 && p.rate_hz > 1.0 / to_seconds(s.loop_period) * 1.000001)
        throw ConfigError(p.where_of.count("rate") ? p.where_of.at("rate") : p.where,
                          "publication rt/" + p.topic + ": rate " + number_text(p.rate_hz) + " Hz is above the rate of loop '" +
                              s.loop + "' that writes blackboard '" + p.from_blackboard + "' (" + format_duration(s.loop_period) + " period)");
      note(p.topic, p.type, 0, p.where);
    }
  }
  for (const RemoteSubscribe& s : rc.subscribe) {
    const SourceLocation tw = s.where_of.count("type") ? s.where_of.at("type") : s.where;
    if (!s.to_blackboard.empty()) {  // the board and its writer were checked at load (config.cpp, bind)
      if (s.type != RemoteType::kImage)
        throw ConfigError(tw, "subscription rt/" + s.topic + ": a blackboard receives sensor_msgs/msg/Image, not " +
                                  ros_type_name(s.type) + "; give 'type: sensor_msgs/msg/Image'");
      note(s.topic, s.type, 0, s.where);
      continue;
    }
    if (s.type == RemoteType::kImage)
      throw ConfigError(tw, std::string("subscription rt/") + s.topic + ": a vector receives std_msgs/msg/Float64MultiArray or "
                        "sensor_msgs/msg/JointState (its positions), not " + ros_type_name(s.type) +
                        "; an image goes into an image blackboard ('to_blackboard: BOARD' instead of 'to')");
    const RemoteInput* in = nullptr;
    if (Module* m = part.find(s.group + "." + s.name)) in = dynamic_cast<const RemoteInput*>(m);
    if (in) check_record_size(s.type, in->size(), "subscription rt/" + s.topic + " into " + (s.to.empty() ? in->path() : s.to), tw);
    note(s.topic, s.type, in ? in->size() : 0, s.where);
  }
}

}  // namespace mca
