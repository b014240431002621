// The encodings of vector channels (JSON with a JSON schema per vector) and the taps that
// encode on the consumer's thread (mca/channels.h).
#include <exception>

#include "mca/channels.h"
#include "mca/module.h"

namespace mca {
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
  std::vector<Channel> all = describe_channels(part);
  for (Channel& c : all) {
    if (c.kind != ChannelKind::kVector) continue;
    const DataVector& v = c.module->vec(c.vector);
    c.message_encoding = "json";
    c.schema_name = "mca." + schema_type(*c.module) + "." + to_string(c.vector);
    c.schema_encoding = "jsonschema";
    c.schema = vector_schema(*c.module, c.vector, v);
  }
  return all;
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

const std::string& compressed_image_schema() { return foxglove_schema("foxglove.CompressedImage"); }

ChannelTaps::ChannelTaps(Part& part, std::vector<Channel> channels, size_t budget_bytes)
    : rings_(part, std::move(channels), budget_bytes), encode_failures_(rings_.channels().size()) {}

ChannelTaps::~ChannelTaps() = default;

TapDrain ChannelTaps::drain(const std::function<void(const TapMessage&)>& fn) { return drain(fn, nullptr); }

TapDrain ChannelTaps::drain(const std::function<void(const TapMessage&)>& fn,
                            const std::function<bool(size_t, TimePoint)>& want) {
  TapDrain out;
  rings_.drain(
      [&](const RawTapMessage& m) {
        const Channel& c = rings_.channels()[m.channel];
        scratch_.clear();
        if (c.kind == ChannelKind::kVector) {
          append_vector_json(c, m.values, scratch_);
        } else {
          try {
            c.codec->encode(m.bytes, m.size, c.board->name(), uint64_t(m.time.count() + stamp_offset_ns_), scratch_);
          } catch (const std::exception& e) {
            if (out.status) out.status = Status::error(c.topic + ": " + e.what());
            encode_failures_[m.channel].fetch_add(1, std::memory_order_relaxed);
            return;
          }
        }
        fn(TapMessage{m.channel, m.time, m.sequence, &scratch_});
        ++out.messages;
      },
      want);
  return out;
}

uint64_t ChannelTaps::dropped(size_t i) const {
  return rings_.dropped(i) + encode_failures_[i].load(std::memory_order_relaxed);
}

uint64_t ChannelTaps::total_dropped() const {
  uint64_t d = 0;
  for (size_t i = 0; i < channels().size(); ++i) d += dropped(i);
  return d;
}

}  // namespace mca
