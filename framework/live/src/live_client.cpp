// The Foxglove WebSocket client of `mca live` and the tests (mca/live_client.h): Beast's
// asynchronous operations driven on the calling thread with deadlines, one read always in
// flight so that pings are answered while the caller waits.
#include "mca/live_client.h"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>
#include <ostream>

#include "live_limits.h"
#include "mca/live_protocol.h"

namespace mca {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

json to_json(const LiveValue& v) {
  switch (v.kind()) {
    case LiveValue::Kind::kNull: return nullptr;
    case LiveValue::Kind::kBool: return v.as_bool();
    case LiveValue::Kind::kInt: return v.as_int();
    case LiveValue::Kind::kDouble: return v.as_double();
    case LiveValue::Kind::kString: return v.as_string();
    case LiveValue::Kind::kOther: return json::parse(v.as_string(), nullptr, false);
  }
  return nullptr;
}

LiveValue from_json_value(const json& j) {
  if (j.is_boolean()) return LiveValue(j.get<bool>());
  if (j.is_number_unsigned()) return LiveValue(j.get<uint64_t>());
  if (j.is_number_integer()) return LiveValue(j.get<int64_t>());
  if (j.is_number_float()) return LiveValue(j.get<double>());
  if (j.is_string()) return LiveValue(j.get<std::string>());
  if (j.is_null()) return LiveValue();
  return LiveValue::from_json(j.dump());  // an array or an object: kOther
}

std::string text_of(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end()) return "";
  return it->is_string() ? it->get<std::string>() : it->dump();
}

std::vector<std::string> strings_of(const json& j, const char* key) {
  std::vector<std::string> out;
  auto it = j.find(key);
  if (it != j.end() && it->is_array())
    for (const json& x : *it) out.push_back(x.is_string() ? x.get<std::string>() : x.dump());
  return out;
}

LiveServerInfo server_info_of(const json& j) {
  LiveServerInfo info;
  info.message = j.dump();
  info.name = text_of(j, "name");
  info.session_id = text_of(j, "sessionId");
  info.capabilities = strings_of(j, "capabilities");
  info.supported_encodings = strings_of(j, "supportedEncodings");
  auto md = j.find("metadata");
  if (md != j.end() && md->is_object())
    for (auto it = md->begin(); it != md->end(); ++it)
      info.metadata.emplace_back(it.key(), it.value().is_string() ? it.value().get<std::string>() : it.value().dump());
  return info;
}

bool is_op(const json& j, const std::string& op) { return j.is_object() && j.value("op", "") == op; }

}  // namespace

LiveValue LiveValue::from_json(const std::string& text) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) throw std::invalid_argument("not JSON: " + text.substr(0, live::kClientEcho));
  if (!j.is_array() && !j.is_object()) return from_json_value(j);
  LiveValue v;
  v.kind_ = Kind::kOther;
  v.s_ = j.dump();
  return v;
}

std::string LiveValue::json_text() const { return to_json(*this).dump(); }

bool LiveValue::operator==(const LiveValue& o) const {
  if (kind_ != o.kind_) return false;
  switch (kind_) {
    case Kind::kNull: return true;
    case Kind::kBool: return b_ == o.b_;
    case Kind::kInt: return i_ == o.i_;
    case Kind::kDouble: return d_ == o.d_;
    case Kind::kString: return s_ == o.s_;
    case Kind::kOther: return json::parse(s_, nullptr, false) == json::parse(o.s_, nullptr, false);
  }
  return false;
}

std::ostream& operator<<(std::ostream& out, const LiveValue& v) { return out << v.json_text(); }

bool LiveServerInfo::has(const std::string& capability) const {
  for (const auto& c : capabilities)
    if (c == capability) return true;
  return false;
}

bool parse_data(const LiveMessage& m, LiveData& out) {
  if (!m.binary || m.data.size() < live::kMessageDataHeaderBytes || uint8_t(m.data[0]) != live::kMessageData)
    return false;
  const auto* p = reinterpret_cast<const unsigned char*>(m.data.data());
  out.subscription = live::get_u32(p + 1);
  out.timestamp_ns = live::get_u64(p + 5);
  out.payload = std::string_view(m.data).substr(live::kMessageDataHeaderBytes);
  return true;
}

bool parse_time(const LiveMessage& m, uint64_t& ns) {
  if (!m.binary || m.data.size() != live::kTimeBytes || uint8_t(m.data[0]) != live::kTime) return false;
  ns = live::get_u64(reinterpret_cast<const unsigned char*>(m.data.data()) + 1);
  return true;
}

bool parse_ws_url(const std::string& url, std::string& host, std::string& port, std::string& target) {
  const std::string scheme = "ws://";
  if (url.compare(0, scheme.size(), scheme) != 0) return false;
  std::string rest = url.substr(scheme.size());
  size_t slash = rest.find('/');
  target = slash == std::string::npos ? "/" : rest.substr(slash);
  std::string hp = rest.substr(0, slash);
  if (hp.empty()) return false;
  if (hp[0] == '[') {  // [::1]:8765
    size_t close = hp.find(']');
    if (close == std::string::npos) return false;
    host = hp.substr(1, close - 1);
    std::string after = hp.substr(close + 1);
    port = after.empty() ? "80" : (after[0] == ':' ? after.substr(1) : "");
  } else {
    size_t colon = hp.rfind(':');
    host = hp.substr(0, colon);
    port = colon == std::string::npos ? "80" : hp.substr(colon + 1);
  }
  return !host.empty() && !port.empty() && port.find_first_not_of("0123456789") == std::string::npos && port.size() <= 5;
}

struct LiveClient::Impl {
  net::io_context ioc{1};
  websocket::stream<beast::tcp_stream> ws{ioc};
  beast::flat_buffer rbuf;
  std::deque<LiveMessage> arrived;
  bool reading = false, closed = false;
  std::string close_why;
  std::string url;

  // Runs handlers until `done` or the deadline; false on timeout.
  bool run_until(const bool& done, Clock::time_point deadline) {
    while (!done) {
      auto now = Clock::now();
      if (now >= deadline) return false;
      if (ioc.stopped()) ioc.restart();
      if (ioc.run_one_for(deadline - now) == 0 && ioc.stopped() && !done) {
        if (closed) return false;  // nothing left to run
      }
    }
    return true;
  }
  void arm_read() {
    if (reading || closed) return;
    reading = true;
    ws.async_read(rbuf, [this](beast::error_code ec, size_t) {
      reading = false;
      if (ec) {
        closed = true;
        close_why = ec == websocket::error::closed
                        ? std::string("the server closed the connection") +
                              (ws.reason().reason.empty() ? "" : ": " + std::string(ws.reason().reason.c_str()))
                        : ec.message();
        return;
      }
      LiveMessage m;
      m.binary = ws.got_binary();
      auto d = rbuf.cdata();
      m.data.assign(static_cast<const char*>(d.data()), d.size());
      rbuf.consume(rbuf.size());
      arrived.push_back(std::move(m));
      arm_read();
    });
  }
  void write(const std::string& data, bool binary) {
    if (closed) throw LiveError(url + ": " + close_why);
    bool done = false;
    beast::error_code err;
    ws.binary(binary);
    ws.async_write(net::buffer(data), [&](beast::error_code ec, size_t) {
      err = ec;
      done = true;
    });
    if (!run_until(done, Clock::now() + live::kClientSendTimeout)) throw LiveError(url + ": sending timed out");
    if (err) throw LiveError(url + ": cannot send: " + err.message());
  }
};

LiveClient::LiveClient(const std::string& url, ms timeout, std::vector<std::string> subprotocols, bool wait_for_advertise)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.url = url;
  std::string host, port, target;
  if (!parse_ws_url(url, host, port, target))
    throw LiveError("'" + url + "' is not a WebSocket URL like ws://127.0.0.1:8765");
  const auto deadline = Clock::now() + timeout;
  tcp::resolver resolver(s.ioc);
  bool done = false;
  beast::error_code err;
  tcp::resolver::results_type results;
  resolver.async_resolve(host, port, [&](beast::error_code ec, tcp::resolver::results_type r) {
    err = ec;
    results = r;
    done = true;
  });
  if (!s.run_until(done, deadline)) throw LiveError("cannot connect to " + url + ": resolving '" + host + "' timed out");
  if (err) throw LiveError("cannot connect to " + url + ": " + err.message());
  done = false;
  beast::get_lowest_layer(s.ws).expires_after(timeout);
  beast::get_lowest_layer(s.ws).async_connect(results, [&](beast::error_code ec, const tcp::endpoint&) {
    err = ec;
    done = true;
  });
  if (!s.run_until(done, deadline + live::kClientDeadlineSlack)) throw LiveError("cannot connect to " + url + ": timed out");
  if (err) throw LiveError("cannot connect to " + url + ": " + err.message() + " (is a part running with --live?)");
  std::string offer;
  for (const auto& p : subprotocols) offer += (offer.empty() ? "" : ", ") + p;
  s.ws.set_option(websocket::stream_base::decorator([offer](websocket::request_type& req) {
    if (!offer.empty()) req.set(http::field::sec_websocket_protocol, offer);
    req.set(http::field::user_agent, "mcakit live client");
  }));
  websocket::response_type res;
  done = false;
  s.ws.async_handshake(res, host + ":" + port, target, [&](beast::error_code ec) {
    err = ec;
    done = true;
  });
  if (!s.run_until(done, deadline + live::kClientDeadlineSlack)) throw LiveError("cannot connect to " + url + ": the handshake timed out");
  if (err) {
    std::string body = res.body();
    while (!body.empty() && (body.back() == '\n' || body.back() == '\r')) body.pop_back();
    throw LiveError("cannot connect to " + url + ": " + err.message() +
                    (res.result_int() ? " (HTTP " + std::to_string(res.result_int()) + (body.empty() ? "" : ": " + body) + ")" : ""));
  }
  beast::get_lowest_layer(s.ws).expires_never();
  websocket::stream_base::timeout t{};
  t.handshake_timeout = live::kClientHandshakeTimeout;
  t.idle_timeout = websocket::stream_base::none();
  t.keep_alive_pings = false;
  s.ws.set_option(t);
  s.ws.read_message_max(live::kClientMaxMessageBytes);
  subprotocol_ = std::string(res[http::field::sec_websocket_protocol]);
  s.arm_read();
  auto info = wait_op("serverInfo", std::chrono::duration_cast<ms>(deadline - Clock::now()) + live::kClientDeadlineSlack);
  if (!info) throw LiveError(url + ": no serverInfo from the server");
  server_info_ = server_info_of(json::parse(*info));
  if (!wait_for_advertise) return;
  auto adv = wait_op("advertise", std::chrono::duration_cast<ms>(deadline - Clock::now()) + live::kClientDeadlineSlack);
  if (!adv) throw LiveError(url + ": no advertise from the server");
  const json a = json::parse(*adv);
  for (const json& c : a.value("channels", json::array())) {
    LiveChannel ch;
    ch.id = c.value("id", 0u);
    ch.topic = c.value("topic", "");
    ch.encoding = c.value("encoding", "");
    ch.schema_name = c.value("schemaName", "");
    ch.schema = c.value("schema", "");
    ch.schema_encoding = c.value("schemaEncoding", "");
    channels_.push_back(std::move(ch));
  }
}

LiveClient::~LiveClient() {
  Impl& s = *impl_;
  if (s.closed) return;
  beast::error_code ec;
  beast::get_lowest_layer(s.ws).socket().shutdown(tcp::socket::shutdown_both, ec);
  beast::get_lowest_layer(s.ws).socket().close(ec);
}

const LiveChannel* LiveClient::find(const std::string& topic) const {
  for (const auto& c : channels_)
    if (c.topic == topic) return &c;
  return nullptr;
}

bool LiveClient::open() const { return !impl_->closed; }

void LiveClient::send_text(const std::string& text) { impl_->write(text, false); }
void LiveClient::send_binary(const std::string& bytes) { impl_->write(bytes, true); }

bool LiveClient::next(LiveMessage& m, ms timeout) {
  Impl& s = *impl_;
  if (!kept_.empty()) {
    m = std::move(kept_.front());
    kept_.pop_front();
    return true;
  }
  const auto deadline = Clock::now() + timeout;
  while (s.arrived.empty()) {
    if (s.closed) throw LiveError(s.url + ": " + s.close_why);
    s.arm_read();
    auto now = Clock::now();
    if (now >= deadline) return false;
    if (s.ioc.stopped()) s.ioc.restart();
    s.ioc.run_one_for(deadline - now);
  }
  m = std::move(s.arrived.front());
  s.arrived.pop_front();
  return true;
}

std::optional<std::string> LiveClient::wait_op(const std::string& op, ms timeout) {
  Impl& s = *impl_;
  const auto deadline = Clock::now() + timeout;
  // the kept ones first, in order
  for (auto it = kept_.begin(); it != kept_.end(); ++it)
    if (!it->binary) {
      if (is_op(json::parse(it->data, nullptr, false), op)) {
        std::string text = std::move(it->data);
        kept_.erase(it);
        return text;
      }
    }
  for (;;) {
    while (s.arrived.empty()) {
      if (s.closed) throw LiveError(s.url + ": " + s.close_why);
      s.arm_read();
      auto now = Clock::now();
      if (now >= deadline) return std::nullopt;
      if (s.ioc.stopped()) s.ioc.restart();
      s.ioc.run_one_for(deadline - now);
    }
    LiveMessage m = std::move(s.arrived.front());
    s.arrived.pop_front();
    if (!m.binary && is_op(json::parse(m.data, nullptr, false), op)) return std::move(m.data);
    kept_.push_back(std::move(m));
    if (kept_.size() > live::kClientMaxKept) kept_.pop_front();  // a flood of data while waiting: oldest go
  }
}

uint32_t LiveClient::subscribe(uint32_t channel_id) {
  uint32_t id = next_sub_++;
  send_text(json{{"op", "subscribe"}, {"subscriptions", json::array({{{"id", id}, {"channelId", channel_id}}})}}.dump());
  return id;
}

void LiveClient::unsubscribe(uint32_t subscription) {
  send_text(json{{"op", "unsubscribe"}, {"subscriptionIds", json::array({subscription})}}.dump());
}

std::vector<LiveParameter> LiveClient::get_parameters(const std::vector<std::string>& names, ms timeout) {
  const std::string id = "get-" + std::to_string(next_request_++);
  send_text(json{{"op", "getParameters"}, {"parameterNames", names}, {"id", id}}.dump());
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    auto left = std::chrono::duration_cast<ms>(deadline - Clock::now());
    if (left <= ms(0)) throw LiveError(impl_->url + ": no parameterValues within " + std::to_string(timeout.count()) + " ms");
    auto text = wait_op("parameterValues", left);
    if (!text) continue;
    const json j = json::parse(*text);
    if (j.value("id", "") != id) continue;
    std::vector<LiveParameter> out;
    for (const json& p : j.value("parameters", json::array())) {
      if (!p.is_object()) continue;
      out.push_back({p.value("name", ""), from_json_value(p.value("value", json())), p.value("type", "")});
    }
    return out;
  }
}

Status LiveClient::set_parameter(const std::string& name, const LiveValue& value, ms timeout) {
  const std::string id = "set-" + std::to_string(next_request_++);
  send_text(json{{"op", "setParameters"}, {"parameters", json::array({{{"name", name}, {"value", to_json(value)}}})}, {"id", id}}
                .dump());
  const auto deadline = Clock::now() + timeout;
  std::optional<std::string> error;  // the first error status of this request
  for (;;) {
    LiveMessage m;
    auto left = std::chrono::duration_cast<ms>(deadline - Clock::now());
    if (left <= ms(0) || !next(m, left)) throw LiveError(impl_->url + ": no answer to setParameters within " + std::to_string(timeout.count()) + " ms");
    if (m.binary) continue;
    json j = json::parse(m.data, nullptr, false);
    if (!j.is_object()) continue;
    const std::string op = j.value("op", "");
    if (op == "status" && j.value("id", "") == id && j.value("level", 0) == int(live::StatusLevel::kError)) {
      if (!error) error = j.value("message", "refused");
    } else if (op == "parameterValues" && j.value("id", "") == id) {
      // the answer comes after the statuses of the same request
      return error ? Status::error(*error) : Status();
    }
  }
}

uint32_t LiveClient::advertise(const std::string& topic) {
  uint32_t id = next_channel_++;
  send_text(json{{"op", "advertise"},
                 {"channels", json::array({{{"id", id}, {"topic", topic}, {"encoding", "json"}, {"schemaName", ""}}})}}
                .dump());
  return id;
}

void LiveClient::publish(uint32_t channel, const std::string& payload) {
  std::string b(live::kClientMessageDataHeaderBytes, '\0');
  b[0] = char(live::kClientMessageData);
  live::put_u32(reinterpret_cast<unsigned char*>(&b[1]), channel);
  send_binary(b + payload);
}

}  // namespace mca
