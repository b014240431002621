// One client's side of the protocol (client_protocol.h).
#include "client_protocol.h"

#include <algorithm>

#include "live_limits.h"

namespace mca::live {

Outcome ClientProtocol::on_text(const std::string& text) {
  Outcome out;
  try {
    Request r = parse_request(text);
    if (!r.ok()) out.error(r.error);
    else handle(r.op, r.body, out);
  } catch (const std::exception& e) {  // a bug of ours, not the client's: said, not fatal
    out.error(std::string("internal error handling the request: ") + e.what());
  }
  out.finish();
  return out;
}

Outcome ClientProtocol::on_binary(const std::string& frame) {
  Outcome out;
  try {
    client_message_data(frame, ctx_, client_channels_, out);
  } catch (const std::exception& e) {
    out.error(std::string("internal error handling the request: ") + e.what());
  }
  out.finish();
  return out;
}

void ClientProtocol::handle(Op op, const json& request, Outcome& out) {
  switch (op) {
    case Op::kSubscribe: return subscribe(request, out);
    case Op::kUnsubscribe: return unsubscribe(request, out);
    case Op::kGetParameters: return get_parameters(request, *ctx_.params, out);
    case Op::kSetParameters: return set_parameters(request, ctx_, out);
    case Op::kSubscribeParameterUpdates: return subscribe_parameters(request, true, *ctx_.params, param_subs_, out);
    case Op::kUnsubscribeParameterUpdates: return subscribe_parameters(request, false, *ctx_.params, param_subs_, out);
    case Op::kAdvertise: return client_advertise(request, ctx_, client_channels_, out);
    case Op::kUnadvertise: return client_unadvertise(request, client_channels_, out);
  }
}

void ClientProtocol::subscribe(const json& j, Outcome& out) {
  auto s = j.find("subscriptions");
  if (s == j.end() || !s->is_array()) return out.error("subscribe: needs \"subscriptions\": [{id, channelId}, ...]");
  for (const json& sub : *s) {
    uint32_t id = 0, ch = 0;
    if (!sub.is_object() || !sub.contains("id") || !sub.contains("channelId") || !as_u32(sub["id"], id) ||
        !as_u32(sub["channelId"], ch)) {
      out.error("subscribe: each subscription needs a numeric \"id\" and \"channelId\" (0 .. 2^32-1)");
      continue;
    }
    auto c = ctx_.channel_by_id.find(ch);
    if (c == ctx_.channel_by_id.end()) {
      out.error("subscribe: unknown channel id " + std::to_string(ch));
      continue;
    }
    if (channel_of_sub_.count(id)) {
      out.error("subscribe: subscription id " + std::to_string(id) + " is already in use");
      continue;
    }
    if (channel_of_sub_.size() >= kMaxSubscriptions)
      return out.error("subscribe: at most " + std::to_string(kMaxSubscriptions) + " subscriptions per client");
    channel_of_sub_[id] = c->second;
    subs_by_channel_[c->second].push_back(id);
    out.subscribed.push_back(c->second);
  }
}

void ClientProtocol::unsubscribe(const json& j, Outcome& out) {
  auto s = j.find("subscriptionIds");
  if (s == j.end() || !s->is_array()) return out.error("unsubscribe: needs \"subscriptionIds\": [...]");
  for (const json& v : *s) {
    uint32_t id = 0;
    if (!as_u32(v, id) || !channel_of_sub_.count(id)) {
      out.error("unsubscribe: unknown subscription id " + clip(v.dump(), kEchoValue));
      continue;
    }
    out.unsubscribed.push_back(drop(id));
  }
}

size_t ClientProtocol::drop(uint32_t id) {
  const size_t ch = channel_of_sub_[id];
  channel_of_sub_.erase(id);
  auto& v = subs_by_channel_[ch];
  v.erase(std::remove(v.begin(), v.end(), id), v.end());
  if (v.empty()) subs_by_channel_.erase(ch);
  return ch;
}

std::vector<size_t> ClientProtocol::unsubscribe_all() {
  std::vector<size_t> channels;
  while (!channel_of_sub_.empty()) channels.push_back(drop(channel_of_sub_.begin()->first));
  return channels;
}

}  // namespace mca::live
