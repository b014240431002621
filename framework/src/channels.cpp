// Channels of a part (what the recorder and the live server expose) and their taps.
#include "mca/channels.h"

#include <fnmatch.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>

#include "mca/part.h"
#include "mca/registry.h"
#include "part_internal.h"

namespace mca {

// ---- description -----------------------------------------------------------------------

std::string vector_topic(const std::string& module_path, VectorKind kind) {
  std::string t = "/";
  for (char c : module_path) t += c == '.' ? '/' : c;
  return t + "/" + to_string(kind);
}

namespace {

std::string vector_schema(const Module& m, VectorKind k, const DataVector& v) {
  std::string s = "{\"$schema\":\"http://json-schema.org/draft-07/schema#\",\"title\":";
  append_json_string(s, m.path() + "." + to_string(k));
  s += ",\"description\":";
  append_json_string(s, std::string(to_string(k)) + " of " + (m.type_name().empty() ? "group" : m.type_name()) +
                            " '" + m.path() + "' (NaN and infinities are null)");
  s += ",\"type\":\"object\",\"properties\":{";
  for (size_t i = 0; i < v.size(); ++i) {
    const ElementSpec& e = v.element(i);
    if (i) s += ',';
    append_json_string(s, e.name);
    s += ":{\"type\":\"number\",\"description\":";
    std::string d = e.unit.empty() ? "(no unit)" : e.unit;
    if (!e.description.empty()) d += ": " + e.description;
    append_json_string(s, d);
    s += '}';
  }
  return s + "}}";
}

// The registered type name ("grasp.Controller"); "Group" for groups; "vector" for modules
// added in code under a C++ name.
std::string schema_type(const Module& m) {
  if (m.is_group()) return "Group";
  const std::string& t = m.type_name();
  if (t.empty() || t.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.") != std::string::npos)
    return "vector";
  return t;
}

}  // namespace

std::vector<Channel> part_channels(const Part& part) {
  std::vector<Channel> out;
  detail::visit(const_cast<Group&>(part.root()), [&](Module& m) {
    if (&m == &part.root()) return;
    Loop* l = part.loop_of(m);
    for (int k = 0; k < kVectorKinds; ++k) {
      const DataVector& v = m.vec(VectorKind(k));
      if (v.empty()) continue;
      Channel c;
      c.topic = vector_topic(m.path(), VectorKind(k));
      c.kind = ChannelKind::kVector;
      c.message_encoding = "json";
      c.schema_name = "mca." + schema_type(m) + "." + to_string(VectorKind(k));
      c.schema_encoding = "jsonschema";
      c.schema = vector_schema(m, VectorKind(k), v);
      c.loop = l ? l->name() : "";
      c.module = &m;
      c.vector = VectorKind(k);
      for (const auto& e : v.elements()) c.elements.push_back(e.name);
      out.push_back(std::move(c));
    }
  });
  for (const auto& kv : part.blackboards()) {
    const BlackboardType* t = Registry::instance().find_blackboard(kv.second->type());
    if (!t || !t->codec) continue;
    std::string loop;
    if (!kv.second->writer.empty())
      if (Module* w = part.find(kv.second->writer))
        if (Loop* l = part.loop_of(*w)) loop = l->name();
    auto add = [&](const std::shared_ptr<const BoardCodec>& codec, const std::string& topic) {
      Channel c;
      c.topic = topic;
      c.kind = ChannelKind::kBlackboard;
      c.message_encoding = "json";
      c.schema_name = codec->schema_name;
      c.schema_encoding = codec->schema_encoding;
      c.schema = codec->schema;
      c.board = kv.second.get();
      c.codec = codec;
      c.loop = loop;
      out.push_back(std::move(c));
    };
    add(t->codec, "/blackboards/" + kv.first);
    for (const auto& v : t->views) add(v, "/blackboards/" + kv.first + "/" + v->topic_suffix);
  }
  for (size_t i = 0; i < out.size(); ++i) out[i].id = uint16_t(i + 1);
  return out;
}

bool topic_matches(const std::string& pattern, const std::string& topic) {
  return fnmatch(pattern.c_str(), topic.c_str(), 0) == 0;
}

std::vector<Channel> select_channels(const std::vector<Channel>& all, const std::vector<std::string>& patterns) {
  if (patterns.empty()) return all;
  std::vector<Channel> out;
  for (const auto& c : all)
    for (const auto& p : patterns)
      if (topic_matches(p, c.topic)) {
        out.push_back(c);
        break;
      }
  return out;
}

void check_record_select(const std::vector<Channel>& all, const RecordConfig& config) {
  for (size_t i = 0; i < config.select.size(); ++i) {
    bool any = false;
    for (const auto& c : all) any = any || topic_matches(config.select[i], c.topic);
    if (any) continue;
    std::string topics;
    for (const auto& c : all) topics += (topics.empty() ? "" : ", ") + c.topic;
    auto w = config.where_of.find("select." + std::to_string(i));
    throw ConfigError(w != config.where_of.end() ? w->second : config.where,
                      "record select pattern '" + config.select[i] + "' matches no channel; channels: " + topics);
  }
}

// ---- JSON and base64 -------------------------------------------------------------------

void append_json_string(std::string& out, std::string_view s) {
  static const char* hex = "0123456789abcdef";
  out += '"';
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20) {
          out += "\\u00";
          out += hex[c >> 4];
          out += hex[c & 15];
        } else {
          out += char(c);
        }
    }
  }
  out += '"';
}

void append_json_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  out.append(buf, r.ptr);
}

void append_json_numbers(std::string& out, std::initializer_list<std::pair<const char*, double>> fields) {
  out += '{';
  for (const auto& [k, v] : fields) {
    if (out.back() != '{') out += ',';
    out += '"';
    out += k;
    out += "\":";
    append_json_number(out, v);
  }
  out += '}';
}

void append_vector_json(const Channel& c, const double* values, std::string& out) {
  out += '{';
  for (size_t i = 0; i < c.elements.size(); ++i) {
    if (i) out += ',';
    append_json_string(out, c.elements[i]);
    out += ':';
    append_json_number(out, values[i]);
  }
  out += '}';
}

static const char kB64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

std::string base64_encode(const unsigned char* d, size_t n) {
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < n; i += 3) {
    uint32_t v = uint32_t(d[i]) << 16 | uint32_t(d[i + 1]) << 8 | d[i + 2];
    out += kB64[v >> 18];
    out += kB64[(v >> 12) & 63];
    out += kB64[(v >> 6) & 63];
    out += kB64[v & 63];
  }
  if (i + 1 == n) {
    uint32_t v = uint32_t(d[i]) << 16;
    out += kB64[v >> 18];
    out += kB64[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == n) {
    uint32_t v = uint32_t(d[i]) << 16 | uint32_t(d[i + 1]) << 8;
    out += kB64[v >> 18];
    out += kB64[(v >> 12) & 63];
    out += kB64[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

bool base64_decode(std::string_view t, std::string& out) {
  out.clear();
  if (t.size() % 4) return false;
  int8_t map[256];
  std::memset(map, -1, sizeof map);
  for (int i = 0; i < 64; ++i) map[uint8_t(kB64[i])] = int8_t(i);
  out.reserve(t.size() / 4 * 3);
  for (size_t i = 0; i < t.size(); i += 4) {
    int pad = 0;
    uint32_t v = 0;
    for (size_t k = 0; k < 4; ++k) {
      char c = t[i + k];
      if (c == '=' && i + 4 == t.size() && k >= 2) {
        ++pad;
        v <<= 6;
        continue;
      }
      if (pad || map[uint8_t(c)] < 0) return false;
      v = v << 6 | uint32_t(map[uint8_t(c)]);
    }
    out += char(v >> 16);
    if (pad < 2) out += char((v >> 8) & 255);
    if (pad < 1) out += char(v & 255);
  }
  return true;
}

const std::string& compressed_image_schema() {
  // Fields and descriptions as in Foxglove's published foxglove.CompressedImage JSON schema.
  static const std::string s =
      R"({"title":"foxglove.CompressedImage","description":"A compressed image","$comment":"Generated by https://github.com/foxglove/foxglove-sdk","type":"object","properties":{)"
      R"("timestamp":{"type":"object","title":"time","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}},"description":"Timestamp of image"},)"
      R"("frame_id":{"type":"string","description":"Frame of reference for the image. The origin of the frame is the optical center of the camera. +x points to the right in the image, +y points down, and +z points into the plane of the image."},)"
      R"("data":{"type":"string","contentEncoding":"base64","description":"Compressed image data"},)"
      R"("format":{"type":"string","description":"Image format\n\nSupported values: `jpeg`, `png`, `webp`, `avif`"}},)"
      R"("required":["timestamp","frame_id","data","format"]})";
  return s;
}

// ---- taps ------------------------------------------------------------------------------

// ---- wake-up ---------------------------------------------------------------------------

TapWake::TapWake() : fd_(eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
  if (fd_ < 0) throw std::runtime_error(std::string("cannot make an eventfd for the taps' wake-up: ") + std::strerror(errno));
}
TapWake::~TapWake() { close(fd_); }

void TapWake::sleep() noexcept {
  sleeping_.store(true, std::memory_order_relaxed);
  // pairs with the fence in notify(): either the consumer's look at the rings sees the
  // push, or the producer sees the flag up
  std::atomic_thread_fence(std::memory_order_seq_cst);
}

void TapWake::consume() noexcept {
  uint64_t v;
  while (read(fd_, &v, sizeof v) < 0 && errno == EINTR) {
  }
}

void TapWake::notify() noexcept {
  std::atomic_thread_fence(std::memory_order_seq_cst);
  if (!sleeping_.load(std::memory_order_relaxed) || !sleeping_.exchange(false, std::memory_order_acq_rel)) return;
  const uint64_t one = 1;
  ssize_t r;
  do r = write(fd_, &one, sizeof one);  // EAGAIN: the counter is full, the consumer is awake anyway
  while (r < 0 && errno == EINTR);
  writes_.fetch_add(1, std::memory_order_relaxed);
}

// ---- taps ------------------------------------------------------------------------------

// What both kinds of tap share: the ring's indices, the drop count and the consumer's
// interest (the wake-up).
struct ChannelTaps::RingTap : Tap {
  size_t capacity = 0;
  TapWake* wake = nullptr;
  alignas(64) std::atomic<size_t> head{0};
  alignas(64) std::atomic<size_t> tail{0};
  std::atomic<uint64_t> dropped{0};
  std::atomic<int64_t> from_ns{0};  // push only in cycles at or after (steady clock)

  bool wanted() const {
    const int64_t from = from_ns.load(std::memory_order_relaxed);
    if (from == 0) return true;
    if (from == kNever) return false;
    return std::chrono::steady_clock::now().time_since_epoch().count() >= from;  // vDSO: no syscall
  }
  // The slot to fill, or nullptr (full: counted).
  bool reserve(size_t& h) {
    h = head.load(std::memory_order_relaxed);
    if (h - tail.load(std::memory_order_acquire) >= capacity) {
      dropped.fetch_add(1, std::memory_order_relaxed);
      if (wake) wake->notify();
      return false;
    }
    return true;
  }
  void publish(size_t h) {
    head.store(h + 1, std::memory_order_release);
    if (wake) wake->notify();
  }
};

// One ring per loop: every cycle the values of all tapped vectors of that loop.
struct ChannelTaps::LoopTap : RingTap {
  struct Span {
    const DataVector* src;  // its data() is read at capture time (values move into the arena at build)
    size_t n, offset, channel;
  };
  std::vector<Span> spans;
  size_t stride = 0;
  std::vector<double> values;
  std::vector<TimePoint> times;

  void capture(const CycleContext& ctx) override {
    size_t h;
    if (!wanted() || !reserve(h)) return;
    size_t slot = h % capacity;
    double* out = values.data() + slot * stride;
    for (const Span& s : spans) std::memcpy(out + s.offset, s.src->data(), s.n * sizeof(double));
    times[slot] = ctx.now;
    publish(h);
  }
};

// One ring per blackboard, filled by its writer's loop after a cycle that published a version.
struct ChannelTaps::BoardTap : RingTap {
  const BlackboardBase* board = nullptr;
  const BoardCodec* codec = nullptr;
  size_t channel = 0, slot_bytes = 0;
  std::vector<unsigned char> bytes;
  std::vector<size_t> sizes;
  std::vector<TimePoint> times;
  uint64_t last_seq = 0;  // loop thread only

  void capture(const CycleContext& ctx) override {
    uint64_t seq = board->sequence();
    if (seq == last_seq || !wanted()) return;  // not wanted yet: the newest version goes when it is
    last_seq = seq;
    size_t h;
    if (!reserve(h)) return;
    size_t slot = h % capacity;
    size_t n = codec->snapshot(*board, bytes.data() + slot * slot_bytes, slot_bytes);
    if (n == 0) {
      dropped.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    sizes[slot] = n;
    times[slot] = ctx.now;
    publish(h);
  }
};

ChannelTaps::RingTap* ChannelTaps::tap(size_t i) const {
  if (i < loop_taps_.size()) return loop_taps_[i];
  return board_taps_.at(i - loop_taps_.size());
}

void ChannelTaps::set_wake(TapWake* wake) {
  for (size_t i = 0; i < tap_count(); ++i) tap(i)->wake = wake;
}

void ChannelTaps::set_interest(size_t i, int64_t from_ns) { tap(i)->from_ns.store(from_ns, std::memory_order_relaxed); }

bool ChannelTaps::pending(size_t i) const {
  const RingTap* t = tap(i);
  return t->tail.load(std::memory_order_relaxed) != t->head.load(std::memory_order_acquire);
}

ChannelTaps::ChannelTaps(Part& part, std::vector<Channel> channels, size_t budget)
    : channels_(std::move(channels)), sequence_(channels_.size(), 0), encode_failures_(channels_.size()) {
  std::map<std::string, std::vector<size_t>> by_loop;
  std::vector<size_t> boards;
  for (size_t i = 0; i < channels_.size(); ++i) {
    const Channel& c = channels_[i];
    if (c.loop.empty()) continue;
    if (c.kind == ChannelKind::kVector) by_loop[c.loop].push_back(i);
    else boards.push_back(i);
  }
  const size_t vector_budget = boards.empty() ? budget : budget / 4;
  const size_t board_budget = budget - vector_budget;
  size_t doubles_per_cycle_all = 0;
  for (const auto& kv : by_loop)
    for (size_t i : kv.second) doubles_per_cycle_all += channels_[i].elements.size();
  for (const auto& kv : by_loop) {
    auto tap = std::make_unique<LoopTap>();
    for (size_t i : kv.second) {
      const DataVector& v = channels_[i].module->vec(channels_[i].vector);
      tap->spans.push_back({&v, v.size(), tap->stride, i});
      tap->stride += v.size();
    }
    // this loop's share of the budget, in proportion to its values per cycle
    const double share = double(vector_budget) * double(tap->stride) / double(std::max<size_t>(1, doubles_per_cycle_all));
    tap->capacity = std::clamp<size_t>(size_t(share / double(tap->stride * sizeof(double) + sizeof(TimePoint))), 16, 1 << 20);
    tap->values.assign(tap->capacity * tap->stride, 0.0);
    tap->times.assign(tap->capacity, TimePoint(0));
    ring_bytes_ += tap->values.size() * sizeof(double) + tap->times.size() * sizeof(TimePoint);
    tap_channels_.push_back(kv.second);
    loop_taps_.push_back(tap.get());
    part.add_tap(kv.first, std::move(tap));
  }
  for (size_t i : boards) {
    const Channel& c = channels_[i];
    auto tap = std::make_unique<BoardTap>();
    tap->board = c.board;
    tap->codec = c.codec.get();
    tap->channel = i;
    tap->slot_bytes = std::max<size_t>(1, c.codec->snapshot_size(*c.board));
    tap->capacity = std::clamp<size_t>(board_budget / boards.size() / tap->slot_bytes, 2, 256);
    tap->bytes.assign(tap->capacity * tap->slot_bytes, 0);
    tap->sizes.assign(tap->capacity, 0);
    tap->times.assign(tap->capacity, TimePoint(0));
    ring_bytes_ += tap->bytes.size();
    tap_channels_.push_back({i});
    board_taps_.push_back(tap.get());
    part.add_tap(c.loop, std::move(tap));
  }
}

ChannelTaps::~ChannelTaps() = default;

size_t ChannelTaps::drain(const std::function<void(const TapMessage&)>& fn, std::string* error) {
  return drain(fn, error, nullptr);
}

size_t ChannelTaps::drain(const std::function<void(const TapMessage&)>& fn, std::string* error,
                          const std::function<bool(size_t, TimePoint)>& want) {
  size_t n = 0;
  for (LoopTap* t : loop_taps_) {
    for (;;) {
      size_t tail = t->tail.load(std::memory_order_relaxed);
      if (tail == t->head.load(std::memory_order_acquire)) break;
      size_t slot = tail % t->capacity;
      const double* vals = t->values.data() + slot * t->stride;
      for (const auto& s : t->spans) {
        if (want && !want(s.channel, t->times[slot])) {
          ++sequence_[s.channel];
          continue;
        }
        scratch_.clear();
        append_vector_json(channels_[s.channel], vals + s.offset, scratch_);
        fn(TapMessage{s.channel, t->times[slot], sequence_[s.channel]++, &scratch_});
        ++n;
      }
      t->tail.store(tail + 1, std::memory_order_release);
    }
  }
  for (BoardTap* t : board_taps_) {
    for (;;) {
      size_t tail = t->tail.load(std::memory_order_relaxed);
      if (tail == t->head.load(std::memory_order_acquire)) break;
      size_t slot = tail % t->capacity;
      const Channel& c = channels_[t->channel];
      if (want && !want(t->channel, t->times[slot])) {
        ++sequence_[t->channel];
        t->tail.store(tail + 1, std::memory_order_release);
        continue;
      }
      scratch_.clear();
      bool ok = true;
      try {
        c.codec->encode(t->bytes.data() + slot * t->slot_bytes, t->sizes[slot], c.board->name(),
                        uint64_t(t->times[slot].count() + stamp_offset_ns_), scratch_);
      } catch (const std::exception& e) {
        ok = false;
        if (error && error->empty()) *error = c.topic + ": " + e.what();
        encode_failures_[t->channel].fetch_add(1, std::memory_order_relaxed);
      }
      t->tail.store(tail + 1, std::memory_order_release);
      if (ok) {
        fn(TapMessage{t->channel, t->times[slot], sequence_[t->channel]++, &scratch_});
        ++n;
      }
    }
  }
  return n;
}

uint64_t ChannelTaps::dropped(size_t i) const {
  uint64_t d = encode_failures_[i].load(std::memory_order_relaxed);
  for (const LoopTap* t : loop_taps_)
    for (const auto& s : t->spans)
      if (s.channel == i) d += t->dropped.load(std::memory_order_relaxed);
  for (const BoardTap* t : board_taps_)
    if (t->channel == i) d += t->dropped.load(std::memory_order_relaxed);
  return d;
}

uint64_t ChannelTaps::total_dropped() const {
  uint64_t d = 0;
  for (size_t i = 0; i < channels_.size(); ++i) d += dropped(i);
  return d;
}

}  // namespace mca
