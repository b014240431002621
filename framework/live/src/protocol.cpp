// The Foxglove protocol's plain functions (protocol.h).
#include "protocol.h"

#include "live_limits.h"
#include "mca/parameter.h"

namespace mca::live {

namespace {

const std::map<std::string, Op>& ops() {
  static const std::map<std::string, Op> m{
      {"subscribe", Op::kSubscribe},
      {"unsubscribe", Op::kUnsubscribe},
      {"getParameters", Op::kGetParameters},
      {"setParameters", Op::kSetParameters},
      {"subscribeParameterUpdates", Op::kSubscribeParameterUpdates},
      {"unsubscribeParameterUpdates", Op::kUnsubscribeParameterUpdates},
      {"advertise", Op::kAdvertise},
      {"unadvertise", Op::kUnadvertise},
  };
  return m;
}

}  // namespace

Request parse_request(const std::string& text) {
  Request r;
  if (json_too_deep(text)) {
    r.error = "invalid request: JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels";
    return r;
  }
  r.body = json::parse(text, nullptr, false);
  if (r.body.is_discarded()) {
    r.error = "invalid request: not JSON";
    try {  // valid syntax the parser cannot hold (1e999) is said as such
      (void)json::parse(text);
    } catch (const json::out_of_range&) {
      r.error = "invalid request: number out of range (beyond a 64-bit floating-point number)";
    } catch (const std::exception&) {
    }
  } else if (!r.body.is_object()) {
    r.error = "invalid request: expected a JSON object with an \"op\"";
  } else if (auto op = r.body.find("op"); op == r.body.end() || !op->is_string()) {
    r.error = "invalid request: no \"op\" string";
  } else if (auto known = ops().find(op->get<std::string>()); known == ops().end()) {
    r.error = "unknown op '" + clip(op->get<std::string>(), kEchoKey) +
              "'; this server knows subscribe, unsubscribe, getParameters, setParameters, "
              "subscribeParameterUpdates, unsubscribeParameterUpdates, advertise, unadvertise";
  } else {
    r.op = known->second;
  }
  return r;
}

void Outcome::error(const std::string& message, const json& id) {
  if (errors_ == 0) error_id_ = id;
  if (quoted_.size() < kQuotedErrors) quoted_.push_back(message);
  ++errors_;
}

void Outcome::finish() {
  if (errors_ == 0) return;
  std::string m = errors_ == 1 ? quoted_[0] : std::to_string(errors_) + " problems in this request: ";
  for (size_t i = 0; errors_ > 1 && i < quoted_.size(); ++i) m += (i ? "; " : "") + quoted_[i];
  if (errors_ > quoted_.size()) m += "; and " + std::to_string(errors_ - quoted_.size()) + " more";
  if (!conclusion_.empty()) m += " (" + conclusion_ + ")";
  replies.insert(replies.begin(), status_message(StatusLevel::kError, m, error_id_));
  errors_ = 0;
  quoted_.clear();
}

json status_message(StatusLevel level, const std::string& message, const json& id) {
  json j{{"op", "status"}, {"level", int(level)}, {"message", message}};
  if (!id.is_null()) j["id"] = id;
  return j;
}

json server_info_message(const std::string& part_name, bool sim_clock, const LiveConfig& config,
                         const std::string& session_id) {
  json caps = json::array({"parameters", "parametersSubscribe", "time"});
  if (config.allow_writes) caps.push_back("clientPublish");
  return json{{"op", "serverInfo"},
              {"name", part_name},
              {"capabilities", caps},
              {"supportedEncodings", json::array({"json"})},
              {"metadata",
               {{"framework", "mcakit"},
                {"clock", sim_clock ? "simulated" : "real"},
                {"allow_writes", config.allow_writes ? "true" : "false"},
                {"rate_hz", format_param(config.rate_hz)}}},
              {"sessionId", session_id}};
}

json advertise_message(const std::vector<Channel>& channels) {
  json chans = json::array();
  for (const Channel& c : channels)
    chans.push_back({{"id", c.id},
                     {"topic", c.topic},
                     {"encoding", c.message_encoding},
                     {"schemaName", c.schema_name},
                     {"schema", c.schema},
                     {"schemaEncoding", c.schema_encoding}});
  return json{{"op", "advertise"}, {"channels", chans}};
}

bool as_u32(const json& v, uint32_t& out) {
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<long long>() >= 0)) return false;
  unsigned long long u = v.get<unsigned long long>();
  if (u > 0xffffffffULL) return false;
  out = uint32_t(u);
  return true;
}

const char* json_type(const json& v) {
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  return "null";
}

}  // namespace mca::live
