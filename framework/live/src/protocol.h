// The Foxglove WebSocket protocol as plain functions on JSON, without sockets: reading a
// client's text frame into an op, status messages, and the messages the server sends first
// (serverInfo, advertise). What a request does is gathered in an Outcome (the replies for that
// client and the changes the server applies), so that the protocol can be tested alone.
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mca/channels.h"
#include "mca/live_config.h"
#include "mca/live_protocol.h"
#include "mca/status.h"

namespace mca::live {

using json = nlohmann::json;

// The text ops a client sends.
enum class Op {
  kSubscribe,
  kUnsubscribe,
  kGetParameters,
  kSetParameters,
  kSubscribeParameterUpdates,
  kUnsubscribeParameterUpdates,
  kAdvertise,
  kUnadvertise,
};

// A text frame read as a request: its op and JSON object, or (error not empty) why not.
struct Request {
  Op op = Op::kSubscribe;
  json body;
  std::string error;
  bool ok() const { return error.empty(); }
};
Request parse_request(const std::string& text);

// {"op":"status","level":..,"message":..} (and "id" unless null).
json status_message(StatusLevel level, const std::string& message, const json& id = nullptr);

// What one request did: the messages for its client (its one status, then its answers), one
// channel index per subscription added or removed, and the parameters it changed (by index).
// However many problems a request has, its client gets one status: the first few quoted, the
// rest counted (a request of 50,000 bad names is one message, not 50,000).
struct Outcome {
  static constexpr size_t kQuotedErrors = 5;
  std::vector<json> replies;
  std::vector<size_t> subscribed, unsubscribed;
  std::vector<size_t> changed;
  void error(const std::string& message, const json& id = nullptr);
  // Said at the end of the status, after the errors (what became of the request).
  void conclude(const std::string& what) { conclusion_ = what; }
  // Puts the status of every error() so far before the answers (ClientProtocol calls it).
  void finish();
  size_t errors() const { return errors_; }

 private:
  size_t errors_ = 0;
  std::vector<std::string> quoted_;
  std::string conclusion_;
  json error_id_;
};

struct ParamTable;  // parameters.h

// What the protocol sees of the server: the channels, the parameters, whether writes are on,
// and the part's two ways in (Part::set_parameter and Part::set_value: ok or why not).
struct ProtocolContext {
  const std::vector<Channel>* channels = nullptr;
  std::map<uint32_t, size_t> channel_by_id;  // channel id -> index in *channels
  ParamTable* params = nullptr;
  bool allow_writes = false;
  std::function<Status(const std::string& name, const std::string& text)> set_parameter;
  std::function<Status(const std::string& path, double value)> set_value;
};

// The first two messages of a connection.
json server_info_message(const std::string& part_name, bool sim_clock, const LiveConfig& config,
                         const std::string& session_id);
json advertise_message(const std::vector<Channel>& channels);

// Helpers of the request handlers.
bool as_u32(const json& v, uint32_t& out);           // a whole number 0 .. 2^32-1
const char* json_type(const json& v);                // "a number", "a string", ...
inline std::string clip(const std::string& s, size_t n) { return s.substr(0, n); }

}  // namespace mca::live
