// One client's side of the Foxglove protocol, without its socket: its subscriptions, its
// parameter subscriptions and advertised channels, and the handling of each of its frames
// into an Outcome (the replies for it, the subscriptions the server counts, the parameters
// the server broadcasts). The WebSocket session (session.h) owns one and sends its replies.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "client_publish.h"
#include "parameters.h"
#include "protocol.h"

namespace mca::live {

class ClientProtocol {
 public:
  explicit ClientProtocol(const ProtocolContext& ctx) : ctx_(ctx) {}

  // A text frame: parsed, then handled by its op. A bad frame gets a status error.
  Outcome on_text(const std::string& text);
  // A binary frame (client message data).
  Outcome on_binary(const std::string& frame);
  // A parsed request.
  void handle(Op op, const json& request, Outcome& out);

  // Per channel index: this client's subscription ids.
  const std::map<size_t, std::vector<uint32_t>>& subscriptions() const { return subs_by_channel_; }
  size_t subscription_count() const { return channel_of_sub_.size(); }
  bool wants_parameter(const std::string& name) const { return param_subs_.wants(name); }
  const ClientChannels& client_channels() const { return client_channels_; }
  // Drops every subscription (the client left); the channel of each one, as in Outcome::unsubscribed.
  std::vector<size_t> unsubscribe_all();

 private:
  void subscribe(const json& request, Outcome& out);
  void unsubscribe(const json& request, Outcome& out);
  size_t drop(uint32_t subscription);

  const ProtocolContext& ctx_;
  std::map<size_t, std::vector<uint32_t>> subs_by_channel_;
  std::map<uint32_t, size_t> channel_of_sub_;
  ParamSubs param_subs_;
  ClientChannels client_channels_;
};

}  // namespace mca::live
