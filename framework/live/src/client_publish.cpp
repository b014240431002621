// Client publishing (client_publish.h).
#include "client_publish.h"

#include <algorithm>

#include "live_limits.h"

namespace mca::live {

namespace {

// The index of the si or ci channel of this topic, or channels.size().
size_t input_channel(const std::vector<Channel>& channels, const std::string& topic) {
  size_t found = channels.size();
  for (size_t i = 0; i < channels.size(); ++i)
    if (channels[i].topic == topic) found = i;
  if (found == channels.size()) return found;
  const Channel& c = channels[found];
  if (c.kind != ChannelKind::kVector || (c.vector != VectorKind::kSI && c.vector != VectorKind::kCI))
    return channels.size();
  return found;
}

// One {"element": number} of a message on channel c.
void set_element(const Channel& c, const std::string& key, const json& value, const ProtocolContext& ctx,
                 Outcome& out) {
  const std::string where = "message data on '" + c.topic + "': ";
  if (std::find(c.elements.begin(), c.elements.end(), key) == c.elements.end()) {
    std::string names;
    for (const auto& e : c.elements) names += (names.empty() ? "" : ", ") + e;
    return out.error(where + "no element '" + clip(key, kEchoKey) + "'; elements: " + names);
  }
  if (!value.is_number()) return out.error(where + "element '" + key + "' needs a number, not " + json_type(value));
  Status set = ctx.set_value(c.module->path() + "." + to_string(c.vector) + "." + key, value.get<double>());
  if (!set) out.error(where + set.message());
}

}  // namespace

void client_advertise(const json& request, const ProtocolContext& ctx, ClientChannels& mine, Outcome& out) {
  if (!ctx.allow_writes)
    return out.error("advertise: client publishing is off on this server (live.allow_writes: true turns it on)");
  auto cs = request.find("channels");
  if (cs == request.end() || !cs->is_array())
    return out.error("advertise: needs \"channels\": [{id, topic, encoding, schemaName}, ...]");
  for (const json& c : *cs) {
    uint32_t id = 0;
    if (!c.is_object() || !c.contains("id") || !as_u32(c["id"], id) || !c.contains("topic") || !c["topic"].is_string()) {
      out.error("advertise: each channel needs a numeric \"id\" and a \"topic\"");
      continue;
    }
    const std::string topic = c["topic"];
    if (c.contains("encoding") && (!c["encoding"].is_string() || c["encoding"] != "json")) {
      out.error("advertise: channel '" + clip(topic, kEchoName) + "': only the \"json\" encoding is taken");
      continue;
    }
    const size_t found = input_channel(*ctx.channels, topic);
    if (found == ctx.channels->size()) {
      out.error("advertise: clients may publish to the inputs of a module only (/<module path>/si or /ci), not '" +
                clip(topic, kEchoName) + "'");
      continue;
    }
    if (mine.size() >= kMaxClientChannels && !mine.count(id))
      return out.error("advertise: at most " + std::to_string(kMaxClientChannels) + " client channels per client");
    mine[id] = found;
  }
}

void client_unadvertise(const json& request, ClientChannels& mine, Outcome& out) {
  auto cs = request.find("channelIds");
  if (cs == request.end() || !cs->is_array()) return out.error("unadvertise: needs \"channelIds\": [...]");
  for (const json& v : *cs) {
    uint32_t id = 0;
    if (!as_u32(v, id) || !mine.erase(id)) out.error("unadvertise: unknown client channel " + clip(v.dump(), kEchoValue));
  }
}

void client_message_data(const std::string& b, const ProtocolContext& ctx, const ClientChannels& mine, Outcome& out) {
  const auto* p = reinterpret_cast<const unsigned char*>(b.data());
  if (b.empty()) return out.error("empty binary frame");
  if (p[0] != kClientMessageData)
    return out.error("unknown binary opcode " + std::to_string(p[0]) + " (clients send 1: message data)");
  if (!ctx.allow_writes) return out.error("message data: client publishing is off on this server");
  if (b.size() < kClientMessageDataHeaderBytes)
    return out.error("message data: shorter than its " + std::to_string(kClientMessageDataHeaderBytes) + "-byte header");
  const uint32_t id = get_u32(p + 1);
  auto it = mine.find(id);
  if (it == mine.end())
    return out.error("message data: unknown client channel " + std::to_string(id) + " (advertise it first)");
  const Channel& c = (*ctx.channels)[it->second];
  const std::string text = b.substr(kClientMessageDataHeaderBytes);
  if (json_too_deep(text)) return out.error("message data on '" + c.topic + "': JSON nested too deeply");
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    return out.error("message data on '" + c.topic + "': expected a JSON object {\"element\": number, ...}");
  for (auto kv = j.begin(); kv != j.end(); ++kv) set_element(c, kv.key(), kv.value(), ctx, out);
}

}  // namespace mca::live
