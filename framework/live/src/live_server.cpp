// The Foxglove WebSocket server of a part (mca/live_server.h). Everything runs on one thread:
// the io_context's, which accepts, reads and writes every client and, when a loop's tap
// pushed a message that some client wants (the taps' TapWake, an eventfd), drains the
// channel taps and fans the due messages out to the subscribers. It tells every tap from
// when on it wants pushes (the next due time of its subscribed channels; never when nobody
// subscribed), so a loop nobody watches costs neither copies nor wake-ups. A 50 ms timer
// sends the time and the statistics and is the safety net of the wake-up.
// No state is shared with the loops but the taps' lock-free rings and the parameter command
// queue (Part::set_parameter / set_value).
#include "mca/live_server.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <limits>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "mca/channels.h"
#include "mca/live_protocol.h"
#include "mca/parameter.h"

namespace mca {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using json = nlohmann::json;

namespace {

int64_t realtime_minus_monotonic() {
  timespec rt, mono;
  clock_gettime(CLOCK_REALTIME, &rt);
  clock_gettime(CLOCK_MONOTONIC, &mono);
  return (int64_t(rt.tv_sec) - int64_t(mono.tv_sec)) * 1000000000LL + (rt.tv_nsec - mono.tv_nsec);
}

// Deeper JSON than this is refused before parsing (the parser and the value's destructor
// need not be trusted with 10^6 nested brackets).
bool too_deep(const std::string& text, int limit) {
  int depth = 0;
  bool in_string = false, escape = false;
  for (char c : text) {
    if (in_string) {
      if (escape) escape = false;
      else if (c == '\\') escape = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > limit) return true;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return false;
}

const char* json_type(const json& v) {
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  return "null";
}

struct ParamEntry {
  std::string name;  // "vision.matcher.threshold"
  ParameterBase* p = nullptr;
  json value;        // the last value set (the server's own copy: never read from the loops)
};

json param_json_value(ParameterBase& p) {
  if (auto* d = dynamic_cast<Parameter<double>*>(&p)) return d->get();
  if (auto* i = dynamic_cast<Parameter<int>*>(&p)) return i->get();
  if (auto* b = dynamic_cast<Parameter<bool>*>(&p)) return b->get();
  return p.value_text();  // string, enum
}

// The text Part::set_parameter takes for a JSON value, or "" with `why` set.
std::string param_text(const ParamEntry& e, const json& v, std::string& why) {
  const ParamKind k = e.p->kind();
  auto wrong = [&](const char* want) {
    why = "parameter '" + e.name + "' is " + (k == ParamKind::kInt ? "an " : "a ") + to_string(k) + ": give " + want +
          ", not " + json_type(v);
    return std::string();
  };
  switch (k) {
    case ParamKind::kDouble:
      if (!v.is_number()) return wrong("a number");
      return format_param(v.get<double>());
    case ParamKind::kInt:
      if (v.is_number_integer()) return std::to_string(v.get<long long>());
      if (v.is_number_float()) {
        double d = v.get<double>();
        if (d == std::floor(d) && std::abs(d) < 9e15) return std::to_string((long long)d);
      }
      return wrong("a whole number");
    case ParamKind::kBool:
      if (!v.is_boolean()) return wrong("true or false");
      return v.get<bool>() ? "true" : "false";
    case ParamKind::kString:
    case ParamKind::kEnum:
      if (!v.is_string()) return wrong("a string");
      return v.get<std::string>();
  }
  return wrong("a value");
}

json param_message(const ParamEntry& e) {
  json j{{"name", e.name}, {"value", e.value}};
  if (e.p->kind() == ParamKind::kDouble) j["type"] = "float64";
  return j;
}

// Once a second of its loop's time: the statistics of a loop and of its modules, copied on
// the loop's thread (where they are written) into a small single-producer/single-consumer
// ring. No allocation, lock or wait; a full ring skips that second.
struct StatsTap : Tap {
  static constexpr size_t kSlots = 4;
  static constexpr size_t kLoopValues = 7, kModuleValues = 5;
  const Loop* loop = nullptr;
  std::vector<const Module*> modules;
  size_t stride = 0;
  std::vector<double> values;
  TimePoint next{std::numeric_limits<int64_t>::min()};
  std::atomic<int64_t> now_ns{std::numeric_limits<int64_t>::min()};  // the newest cycle's time
  alignas(64) std::atomic<size_t> head{0};
  alignas(64) std::atomic<size_t> tail{0};

  void capture(const CycleContext& ctx) override {
    now_ns.store(ctx.now.count(), std::memory_order_relaxed);
    if (ctx.now < next) return;
    next = ctx.now + std::chrono::seconds(1);
    const size_t h = head.load(std::memory_order_relaxed);
    if (h - tail.load(std::memory_order_acquire) >= kSlots) return;
    double* o = values.data() + (h % kSlots) * stride;
    const LoopStats& s = loop->stats();
    o[0] = double(s.cycles);
    o[1] = double(s.overruns);
    o[2] = double(s.missed_periods);
    o[3] = double(s.max_lateness_ns) * 1e-3;
    o[4] = double(s.wakeup.quantile(0.5)) * 1e-3;
    o[5] = double(s.wakeup.quantile(0.99)) * 1e-3;
    o[6] = double(s.wakeup.max()) * 1e-3;
    double* m = o + kLoopValues;
    for (const Module* mod : modules) {
      const ModuleStats& ms = mod->stats();
      // in hook clock ticks: the consumer turns them into microseconds (hook_ticks_to_ns may
      // wait to calibrate, which the loop must not)
      m[0] = ms.sense.timed ? double(ms.sense.total_ticks) / double(ms.sense.timed) : 0.0;
      m[1] = double(ms.sense.max_ticks);
      m[2] = ms.control.timed ? double(ms.control.total_ticks) / double(ms.control.timed) : 0.0;
      m[3] = double(ms.control.max_ticks);
      m[4] = double(ms.faults);
      m += kModuleValues;
    }
    head.store(h + 1, std::memory_order_release);
  }
};

const char* const kLoopFields[StatsTap::kLoopValues] = {"cycles", "overruns", "missed_periods", "max_lateness_us",
                                                         "wake_p50_us", "wake_p99_us", "wake_max_us"};
const char* const kModuleFields[StatsTap::kModuleValues] = {"sense_mean_us", "sense_max_us", "control_mean_us",
                                                             "control_max_us", "faults"};

}  // namespace

// ---- sessions -----------------------------------------------------------------------------

struct Outgoing {
  bool binary = false;
  bool control = false;  // an answer or status (never dropped), not data
  std::array<unsigned char, 16> head{};
  size_t head_len = 0;
  std::shared_ptr<const std::string> body;
  size_t bytes() const { return head_len + (body ? body->size() : 0); }
};

class Session;

struct LiveServer::Impl {
  Part& part;
  LiveConfig config;
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  net::steady_timer pump_timer{ioc};
  TapWake wake;
  net::posix::stream_descriptor wake_sd{ioc};
  bool pump_posted = false;
  std::thread thread;
  std::unique_ptr<ChannelTaps> taps;
  std::vector<Channel> channels;  // == taps->channels(), by index
  std::map<uint32_t, size_t> channel_by_id;
  // The per-channel rate limit: when the last message of a channel was sent (the server's
  // clock) and the cycle time it carried (the part's clock).
  std::vector<std::chrono::steady_clock::time_point> last_sent;
  std::vector<int64_t> last_sent_cycle_ns;
  // When channel ch's next message is due, in steady-clock ns (the taps' interest): a period
  // after the last one's cycle on the real clock (the part's monotonic clock is the steady
  // clock), a period after its send under the simulated one.
  int64_t due_from(size_t ch) const {
    return part.sim_clock() ? (last_sent[ch] + period).time_since_epoch().count() : last_sent_cycle_ns[ch] + period_ns;
  }
  std::vector<int> subscribers;  // per channel, over every session
  std::vector<ParamEntry> params;
  std::map<std::string, size_t> param_by_name;
  std::vector<std::shared_ptr<Session>> sessions;  // connected (after the handshake)
  std::deque<std::weak_ptr<Session>> handshaking;  // connections before their handshake, oldest first
  std::string session_id;
  int64_t offset_ns = 0;
  int64_t latest_ns = 0;  // newest cycle time seen, on the part's clock
  std::chrono::steady_clock::time_point last_time_sent{}, last_drop_report{};
  std::chrono::steady_clock::duration period;
  int64_t period_ns = 0;
  size_t queue_limit = 0;
  int bound_port = 0;
  std::atomic<bool> started{false}, stopped{false};
  std::atomic<size_t> n_clients{0};
  std::atomic<uint64_t> served{0}, sent{0}, dropped{0};
  std::string encode_error;
  // The statistics channel (/mcakit/stats, the last of `channels`): one tap per loop.
  std::vector<StatsTap*> stats_taps;  // owned by the part
  std::vector<std::vector<double>> stats_latest;  // per tap, the newest snapshot
  size_t stats_channel = 0;
  std::chrono::steady_clock::time_point last_stats{};
  void add_stats_channel();
  void pump_stats(std::chrono::steady_clock::time_point now);

  Impl(Part& p, const LiveConfig& c) : part(p), config(c) {}
  void do_accept();
  void pump();
  void schedule_pump();
  void arm_wake();
  void update_interest();
  void sleep_or_pump();
  void fan_out(const TapMessage& m);
  void broadcast_parameters(const std::vector<size_t>& which);
  void remove(Session* s);
  json advertise_json() const;
};

class Session : public std::enable_shared_from_this<Session> {
 public:
  static constexpr size_t kMaxSubscriptions = 1024;  // and as many client channels
  Session(LiveServer::Impl& server, tcp::socket socket) : srv_(server), ws_(std::move(socket)) {}

  void run() {
    in_handshake = true;
    beast::get_lowest_layer(ws_).expires_after(std::chrono::seconds(10));
    http::async_read(beast::get_lowest_layer(ws_), hbuf_, req_,
                     [self = shared_from_this()](beast::error_code ec, size_t) { self->on_request(ec); });
  }

  // Queues a message; data messages (`droppable`) beyond the queue limit are dropped and
  // counted, anything else beyond twice the limit closes the connection (a client that asks
  // and never reads).
  // Returns whether it was queued. Data beyond the limit is dropped (one message always fits,
  // however large); answers and statuses are never dropped, but when they alone fill the
  // limit (a client that asks and never reads), the connection is closed.
  bool send(Outgoing o, bool droppable) {
    if (closed_) return false;
    const size_t n = o.bytes();
    if (droppable && queued_ + n > srv_.queue_limit && !queue_.empty()) {
      ++dropped_;
      srv_.dropped.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    if (!droppable && control_queued_ + n > srv_.queue_limit && control_queued_ > 0) {
      close("the client reads too slowly: its answers fill the send queue");
      return false;
    }
    o.control = !droppable;
    queued_ += n;
    if (o.control) control_queued_ += n;
    queue_.push_back(std::move(o));
    if (!writing_) write_next();
    return true;
  }
  void send_text(const json& j, bool droppable = false) {
    Outgoing o;
    o.body = std::make_shared<const std::string>(j.dump(-1, ' ', false, json::error_handler_t::replace));
    send(std::move(o), droppable);
  }
  void status(int level, const std::string& message, const json& id = nullptr) {
    json j{{"op", "status"}, {"level", level}, {"message", message}};
    if (!id.is_null()) j["id"] = id;
    send_text(j);
  }
  void close(const std::string& why) {
    if (closed_) return;
    closed_ = true;
    (void)why;
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).socket().close(ec);
    srv_.remove(this);
  }

  // Per channel: this client's subscription ids.
  std::map<size_t, std::vector<uint32_t>> subs_by_channel;
  std::map<uint32_t, size_t> channel_of_sub;
  std::set<std::string> param_subs;
  bool all_param_subs = false;
  uint64_t dropped_ = 0, dropped_said_ = 0;
  bool accepted = false;
  bool in_handshake = false;

 private:
  void on_request(beast::error_code ec) {
    in_handshake = false;
    if (ec) return;  // gone, timed out or not HTTP: nothing to answer
    if (!websocket::is_upgrade(req_)) return reject(http::status::bad_request, "this is a Foxglove WebSocket server (mcakit): connect with a WebSocket client\n");
    std::string chosen;
    std::string offered(req_[http::field::sec_websocket_protocol]);
    bool sdk = false, ws1 = false;
    size_t pos = 0;
    while (pos <= offered.size()) {
      size_t comma = offered.find(',', pos);
      if (comma == std::string::npos) comma = offered.size();
      std::string tok = offered.substr(pos, comma - pos);
      tok.erase(0, tok.find_first_not_of(" \t"));
      tok.erase(tok.find_last_not_of(" \t") + 1);
      sdk = sdk || tok == live::kSdkSubprotocol;
      ws1 = ws1 || tok == live::kWebSocketSubprotocol;
      pos = comma + 1;
    }
    if (sdk) chosen = live::kSdkSubprotocol;
    else if (ws1) chosen = live::kWebSocketSubprotocol;
    else
      return reject(http::status::bad_request, std::string("no supported subprotocol offered; this server speaks ") +
                                                   live::kSdkSubprotocol + " and " + live::kWebSocketSubprotocol + "\n");
    if (srv_.sessions.size() >= size_t(srv_.config.max_clients))
      return reject(http::status::service_unavailable,
                    "too many clients: at most " + std::to_string(srv_.config.max_clients) + " at a time\n");
    beast::get_lowest_layer(ws_).expires_never();
    websocket::stream_base::timeout t{};
    t.handshake_timeout = std::chrono::seconds(10);
    t.idle_timeout = std::chrono::seconds(30);  // pinged after 15 s of silence: a vanished client goes
    t.keep_alive_pings = true;
    ws_.set_option(t);
    ws_.set_option(websocket::stream_base::decorator([chosen](websocket::response_type& res) {
      res.set(http::field::sec_websocket_protocol, chosen);
      res.set(http::field::server, "mcakit");
    }));
    ws_.read_message_max(live::kMaxFrameBytes);
    ws_.async_accept(req_, [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
  }

  void reject(http::status st, const std::string& text) {
    auto res = std::make_shared<http::response<http::string_body>>(st, req_.version());
    res->set(http::field::server, "mcakit");
    res->set(http::field::content_type, "text/plain");
    res->keep_alive(false);
    res->body() = text;
    res->prepare_payload();
    beast::get_lowest_layer(ws_).expires_after(std::chrono::seconds(5));
    http::async_write(beast::get_lowest_layer(ws_), *res, [self = shared_from_this(), res](beast::error_code, size_t) {
      beast::error_code ec;
      beast::get_lowest_layer(self->ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
      beast::get_lowest_layer(self->ws_).socket().close(ec);
    });
  }

  void on_accept(beast::error_code ec) {
    if (ec) return;
    if (srv_.sessions.size() >= size_t(srv_.config.max_clients)) {  // others won the race
      ws_.async_close(websocket::close_reason(websocket::close_code::try_again_later, "too many clients"),
                      [self = shared_from_this()](beast::error_code) {});
      return;
    }
    accepted = true;
    srv_.sessions.push_back(shared_from_this());
    srv_.n_clients.store(srv_.sessions.size());
    srv_.served.fetch_add(1);
    json caps = json::array({"parameters", "parametersSubscribe", "time"});
    if (srv_.config.allow_writes) caps.push_back("clientPublish");
    json info{{"op", "serverInfo"},
              {"name", srv_.part.name()},
              {"capabilities", caps},
              {"supportedEncodings", json::array({"json"})},
              {"metadata",
               {{"framework", "mcakit"},
                {"clock", srv_.part.sim_clock() ? "simulated" : "real"},
                {"allow_writes", srv_.config.allow_writes ? "true" : "false"},
                {"rate_hz", format_param(srv_.config.rate_hz)}}},
              {"sessionId", srv_.session_id}};
    send_text(info);
    send_text(srv_.advertise_json());
    do_read();
  }

  void do_read() {
    ws_.async_read(rbuf_, [self = shared_from_this()](beast::error_code ec, size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec) {
      if (ec == websocket::error::message_too_big) {
        // Beast answers with close code 1009; say why first if the socket still takes it.
        status(2, "frame larger than 1 MiB: closing");
      }
      close(ec.message());
      return;
    }
    if (closed_) return;
    const auto data = rbuf_.cdata();
    std::string text(static_cast<const char*>(data.data()), data.size());
    rbuf_.consume(rbuf_.size());
    try {
      if (ws_.got_text()) on_text(text);
      else on_binary(text);
    } catch (const std::exception& e) {  // a bug of ours, not the client's: said, not fatal
      status(2, std::string("internal error handling the request: ") + e.what());
    }
    if (!closed_) do_read();
  }

  void on_text(const std::string& text) {
    if (too_deep(text, 32)) return status(2, "invalid request: JSON nested deeper than 32 levels");
    json j = json::parse(text, nullptr, false);
    if (j.is_discarded()) return status(2, "invalid request: not JSON");
    if (!j.is_object()) return status(2, "invalid request: expected a JSON object with an \"op\"");
    auto op_it = j.find("op");
    if (op_it == j.end() || !op_it->is_string()) return status(2, "invalid request: no \"op\" string");
    const std::string op = *op_it;
    if (op == "subscribe") return on_subscribe(j);
    if (op == "unsubscribe") return on_unsubscribe(j);
    if (op == "getParameters") return on_get_parameters(j);
    if (op == "setParameters") return on_set_parameters(j);
    if (op == "subscribeParameterUpdates") return on_param_subs(j, true);
    if (op == "unsubscribeParameterUpdates") return on_param_subs(j, false);
    if (op == "advertise") return on_client_advertise(j);
    if (op == "unadvertise") return on_client_unadvertise(j);
    status(2, "unknown op '" + op.substr(0, 64) +
                  "'; this server knows subscribe, unsubscribe, getParameters, setParameters, "
                  "subscribeParameterUpdates, unsubscribeParameterUpdates, advertise, unadvertise");
  }

  static bool as_u32(const json& v, uint32_t& out) {
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<long long>() >= 0)) return false;
    unsigned long long u = v.get<unsigned long long>();
    if (u > 0xffffffffULL) return false;
    out = uint32_t(u);
    return true;
  }

  void on_subscribe(const json& j) {
    auto s = j.find("subscriptions");
    if (s == j.end() || !s->is_array()) return status(2, "subscribe: needs \"subscriptions\": [{id, channelId}, ...]");
    for (const json& sub : *s) {
      uint32_t id = 0, ch = 0;
      if (!sub.is_object() || !sub.contains("id") || !sub.contains("channelId") || !as_u32(sub["id"], id) ||
          !as_u32(sub["channelId"], ch)) {
        status(2, "subscribe: each subscription needs a numeric \"id\" and \"channelId\" (0 .. 2^32-1)");
        continue;
      }
      auto c = srv_.channel_by_id.find(ch);
      if (c == srv_.channel_by_id.end()) {
        status(2, "subscribe: unknown channel id " + std::to_string(ch));
        continue;
      }
      if (channel_of_sub.count(id)) {
        status(2, "subscribe: subscription id " + std::to_string(id) + " is already in use");
        continue;
      }
      if (channel_of_sub.size() >= kMaxSubscriptions) {
        status(2, "subscribe: at most " + std::to_string(kMaxSubscriptions) + " subscriptions per client");
        return;
      }
      channel_of_sub[id] = c->second;
      subs_by_channel[c->second].push_back(id);
      ++srv_.subscribers[c->second];
    }
    srv_.update_interest();
  }

  void on_unsubscribe(const json& j) {
    auto s = j.find("subscriptionIds");
    if (s == j.end() || !s->is_array()) return status(2, "unsubscribe: needs \"subscriptionIds\": [...]");
    for (const json& v : *s) {
      uint32_t id = 0;
      if (!as_u32(v, id) || !channel_of_sub.count(id)) {
        status(2, "unsubscribe: unknown subscription id " + v.dump().substr(0, 32));
        continue;
      }
      unsubscribe(id);
    }
  }

 public:
  void unsubscribe(uint32_t id) {
    size_t ch = channel_of_sub[id];
    channel_of_sub.erase(id);
    auto& v = subs_by_channel[ch];
    v.erase(std::remove(v.begin(), v.end(), id), v.end());
    if (v.empty()) subs_by_channel.erase(ch);
    --srv_.subscribers[ch];
    srv_.update_interest();
  }

 private:
  // The names asked for (all when absent or empty), or false after a status error.
  bool names_of(const json& j, const char* op, std::vector<size_t>& out) {
    auto n = j.find("parameterNames");
    if (n == j.end() || (n->is_array() && n->empty())) {
      for (size_t i = 0; i < srv_.params.size(); ++i) out.push_back(i);
      return true;
    }
    if (!n->is_array()) {
      status(2, std::string(op) + ": \"parameterNames\" must be an array of strings");
      return false;
    }
    for (const json& v : *n) {
      if (!v.is_string()) {
        status(2, std::string(op) + ": \"parameterNames\" must be an array of strings");
        return false;
      }
      auto it = srv_.param_by_name.find(v.get<std::string>());
      if (it == srv_.param_by_name.end()) {
        status(2, std::string(op) + ": unknown parameter '" + v.get<std::string>().substr(0, 128) + "'");
        continue;
      }
      out.push_back(it->second);
    }
    return true;
  }

  void on_get_parameters(const json& j) {
    std::vector<size_t> which;
    if (!names_of(j, "getParameters", which)) return;
    json out{{"op", "parameterValues"}, {"parameters", json::array()}};
    for (size_t i : which) out["parameters"].push_back(param_message(srv_.params[i]));
    if (j.contains("id")) out["id"] = j["id"];
    send_text(out);
  }

  // Every refusal is a status error (with the request's id); with an id, the answer is a
  // parameterValues of what changed (possibly nothing), after those statuses.
  void on_set_parameters(const json& j) {
    json id = j.contains("id") ? j["id"] : json();
    std::vector<size_t> changed;
    set_parameters(j, id, changed);
    if (!id.is_null()) {
      json out{{"op", "parameterValues"}, {"parameters", json::array()}, {"id", id}};
      for (size_t i : changed) out["parameters"].push_back(param_message(srv_.params[i]));
      send_text(out);
    }
    if (!changed.empty()) srv_.broadcast_parameters(changed);
  }

  void set_parameters(const json& j, const json& id, std::vector<size_t>& changed) {
    if (!srv_.config.allow_writes)
      return status(2, "setParameters: writes are off on this server (live.allow_writes: true turns them on)", id);
    auto ps = j.find("parameters");
    if (ps == j.end() || !ps->is_array()) return status(2, "setParameters: needs \"parameters\": [{name, value}, ...]", id);
    for (const json& p : *ps) {
      if (!p.is_object() || !p.contains("name") || !p["name"].is_string()) {
        status(2, "setParameters: each parameter needs a \"name\" string", id);
        continue;
      }
      const std::string name = p["name"];
      auto it = srv_.param_by_name.find(name);
      if (it == srv_.param_by_name.end()) {
        status(2, "setParameters: unknown parameter '" + name.substr(0, 128) + "'", id);
        continue;
      }
      ParamEntry& e = srv_.params[it->second];
      if (!p.contains("value") || p["value"].is_null()) {
        status(2, "setParameters: parameter '" + name + "' cannot be unset; give a value", id);
        continue;
      }
      if (!e.p->is_runtime()) {
        status(2, "setParameters: parameter '" + name + "' is static: set it in the config or with --set before the part starts", id);
        continue;
      }
      std::string why;
      std::string text = param_text(e, p["value"], why);
      if (!why.empty()) {
        status(2, "setParameters: " + why, id);
        continue;
      }
      std::string err = srv_.part.set_parameter(name, text);
      if (!err.empty()) {
        status(2, "setParameters: " + err, id);
        continue;
      }
      ParamValue pv;
      e.p->parse(text, pv);
      switch (e.p->kind()) {
        case ParamKind::kDouble: e.value = pv.d; break;
        case ParamKind::kInt: e.value = pv.i; break;
        case ParamKind::kBool: e.value = pv.b; break;
        default: e.value = text;
      }
      changed.push_back(it->second);
    }
  }

  void on_param_subs(const json& j, bool on) {
    const char* op = on ? "subscribeParameterUpdates" : "unsubscribeParameterUpdates";
    auto n = j.find("parameterNames");
    if (n == j.end() || (n->is_array() && n->empty())) {
      all_param_subs = on;
      if (!on) param_subs.clear();
      return;
    }
    std::vector<size_t> which;
    if (!names_of(j, op, which)) return;
    for (size_t i : which) {
      if (on) param_subs.insert(srv_.params[i].name);
      else param_subs.erase(srv_.params[i].name);
    }
  }

  void on_client_advertise(const json& j) {
    if (!srv_.config.allow_writes)
      return status(2, "advertise: client publishing is off on this server (live.allow_writes: true turns it on)");
    auto cs = j.find("channels");
    if (cs == j.end() || !cs->is_array()) return status(2, "advertise: needs \"channels\": [{id, topic, encoding, schemaName}, ...]");
    for (const json& c : *cs) {
      uint32_t id = 0;
      if (!c.is_object() || !c.contains("id") || !as_u32(c["id"], id) || !c.contains("topic") || !c["topic"].is_string()) {
        status(2, "advertise: each channel needs a numeric \"id\" and a \"topic\"");
        continue;
      }
      const std::string topic = c["topic"];
      if (c.contains("encoding") && (!c["encoding"].is_string() || c["encoding"] != "json")) {
        status(2, "advertise: channel '" + topic.substr(0, 128) + "': only the \"json\" encoding is taken");
        continue;
      }
      size_t found = srv_.channels.size();
      for (size_t i = 0; i < srv_.channels.size(); ++i)
        if (srv_.channels[i].topic == topic) found = i;
      if (found == srv_.channels.size() || srv_.channels[found].kind != ChannelKind::kVector ||
          (srv_.channels[found].vector != VectorKind::kSI && srv_.channels[found].vector != VectorKind::kCI)) {
        status(2, "advertise: clients may publish to the inputs of a module only (/<module path>/si or /ci), not '" +
                      topic.substr(0, 128) + "'");
        continue;
      }
      if (client_channels_.size() >= kMaxSubscriptions && !client_channels_.count(id)) {
        status(2, "advertise: at most " + std::to_string(kMaxSubscriptions) + " client channels per client");
        return;
      }
      client_channels_[id] = found;
    }
  }

  void on_client_unadvertise(const json& j) {
    auto cs = j.find("channelIds");
    if (cs == j.end() || !cs->is_array()) return status(2, "unadvertise: needs \"channelIds\": [...]");
    for (const json& v : *cs) {
      uint32_t id = 0;
      if (!as_u32(v, id) || !client_channels_.erase(id)) status(2, "unadvertise: unknown client channel " + v.dump().substr(0, 32));
    }
  }

  void on_binary(const std::string& b) {
    const auto* p = reinterpret_cast<const unsigned char*>(b.data());
    if (b.empty()) return status(2, "empty binary frame");
    if (p[0] != live::kClientMessageData)
      return status(2, "unknown binary opcode " + std::to_string(p[0]) + " (clients send 1: message data)");
    if (!srv_.config.allow_writes) return status(2, "message data: client publishing is off on this server");
    if (b.size() < 5) return status(2, "message data: shorter than its 5-byte header");
    uint32_t id = live::get_u32(p + 1);
    auto it = client_channels_.find(id);
    if (it == client_channels_.end()) return status(2, "message data: unknown client channel " + std::to_string(id) + " (advertise it first)");
    const Channel& c = srv_.channels[it->second];
    std::string text = b.substr(5);
    if (too_deep(text, 32)) return status(2, "message data on '" + c.topic + "': JSON nested too deeply");
    json j = json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object())
      return status(2, "message data on '" + c.topic + "': expected a JSON object {\"element\": number, ...}");
    const std::string base = c.module->path() + "." + to_string(c.vector) + ".";
    for (auto kv = j.begin(); kv != j.end(); ++kv) {
      if (std::find(c.elements.begin(), c.elements.end(), kv.key()) == c.elements.end()) {
        std::string names;
        for (const auto& e : c.elements) names += (names.empty() ? "" : ", ") + e;
        status(2, "message data on '" + c.topic + "': no element '" + kv.key().substr(0, 64) + "'; elements: " + names);
        continue;
      }
      if (!kv.value().is_number()) {
        status(2, "message data on '" + c.topic + "': element '" + kv.key() + "' needs a number, not " + json_type(kv.value()));
        continue;
      }
      std::string err = srv_.part.set_value(base + kv.key(), kv.value().get<double>());
      if (!err.empty()) status(2, "message data on '" + c.topic + "': " + err);
    }
  }

  void write_next() {
    if (queue_.empty() || closed_) {
      writing_ = false;
      return;
    }
    writing_ = true;
    Outgoing& o = queue_.front();
    ws_.binary(o.binary);
    std::array<net::const_buffer, 2> bufs{net::buffer(o.head.data(), o.head_len),
                                          o.body ? net::buffer(*o.body) : net::const_buffer()};
    ws_.async_write(bufs, [self = shared_from_this()](beast::error_code ec, size_t) {
      if (ec) {
        self->writing_ = false;
        self->close(ec.message());
        return;
      }
      const Outgoing& done = self->queue_.front();
      self->queued_ -= done.bytes();
      if (done.control) self->control_queued_ -= done.bytes();
      self->queue_.pop_front();
      self->write_next();
    });
  }

  LiveServer::Impl& srv_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer hbuf_, rbuf_;
  http::request<http::string_body> req_;
  std::deque<Outgoing> queue_;
  size_t queued_ = 0, control_queued_ = 0;  // bytes waiting; of them answers and statuses
  bool writing_ = false, closed_ = false;
  std::map<uint32_t, size_t> client_channels_;  // client channel id -> channel index (si/ci)
};

// ---- server -------------------------------------------------------------------------------

json LiveServer::Impl::advertise_json() const {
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

void LiveServer::Impl::remove(Session* s) {
  auto it = std::find_if(sessions.begin(), sessions.end(), [&](const auto& p) { return p.get() == s; });
  if (it == sessions.end()) return;
  std::shared_ptr<Session> keep = *it;  // alive until the end of this call
  while (!keep->channel_of_sub.empty()) keep->unsubscribe(keep->channel_of_sub.begin()->first);
  sessions.erase(it);
  n_clients.store(sessions.size());
}

void LiveServer::Impl::add_stats_channel() {
  std::string loops_schema, modules_schema;
  for (const auto& l : part.loops()) {
    auto tap = std::make_unique<StatsTap>();
    tap->loop = l.get();
    std::function<void(const Module&)> visit = [&](const Module& m) {
      if (m.is_group()) {
        for (const auto& c : static_cast<const Group&>(m).children()) visit(*c);
      } else if (part.loop_of(m) == l.get()) {
        tap->modules.push_back(&m);
      }
    };
    visit(part.root());
    tap->stride = StatsTap::kLoopValues + StatsTap::kModuleValues * tap->modules.size();
    tap->values.assign(StatsTap::kSlots * tap->stride, 0.0);
    std::string props;
    for (const char* f : kLoopFields) props += std::string(props.empty() ? "" : ",") + "\"" + f + "\":{\"type\":\"number\"}";
    if (!loops_schema.empty()) loops_schema += ',';
    append_json_string(loops_schema, l->name());
    loops_schema += ":{\"type\":\"object\",\"properties\":{" + props + "}}";
    for (const Module* m : tap->modules) {
      std::string mp;
      for (const char* f : kModuleFields) mp += std::string(mp.empty() ? "" : ",") + "\"" + f + "\":{\"type\":\"number\"}";
      if (!modules_schema.empty()) modules_schema += ',';
      append_json_string(modules_schema, m->path());
      modules_schema += ":{\"type\":\"object\",\"properties\":{" + mp + "}}";
    }
    stats_taps.push_back(tap.get());
    stats_latest.emplace_back();
    part.add_tap(l->name(), std::move(tap));
  }
  Channel c;
  c.id = uint16_t(channels.size() + 1);
  c.topic = "/mcakit/stats";
  c.kind = ChannelKind::kBlackboard;  // not a vector: nobody publishes to it
  c.message_encoding = "json";
  c.schema_name = "mcakit.Stats";
  c.schema_encoding = "jsonschema";
  c.schema =
      "{\"$schema\":\"http://json-schema.org/draft-07/schema#\",\"title\":\"mcakit.Stats\",\"description\":\"the part's "
      "summary statistics, once a second: per loop cycles, overruns, wake-up latency (us); per module hook times (us) and "
      "faults; the live server's clients and drops\",\"type\":\"object\",\"properties\":{\"loops\":{\"type\":\"object\","
      "\"properties\":{" + loops_schema + "}},\"modules\":{\"type\":\"object\",\"properties\":{" + modules_schema +
      "}},\"live\":{\"type\":\"object\",\"properties\":{\"clients\":{\"type\":\"number\"},\"messages_sent\":{\"type\":"
      "\"number\"},\"dropped\":{\"type\":\"number\"},\"tap_dropped\":{\"type\":\"number\"}}}}}";
  stats_channel = channels.size();
  channels.push_back(std::move(c));
}

void LiveServer::Impl::pump_stats(std::chrono::steady_clock::time_point now) {
  for (size_t i = 0; i < stats_taps.size(); ++i) {
    StatsTap& t = *stats_taps[i];
    for (;;) {
      const size_t tail = t.tail.load(std::memory_order_relaxed);
      if (tail == t.head.load(std::memory_order_acquire)) break;
      const double* v = t.values.data() + (tail % StatsTap::kSlots) * t.stride;
      stats_latest[i].assign(v, v + t.stride);
      t.tail.store(tail + 1, std::memory_order_release);
    }
  }
  if (subscribers[stats_channel] <= 0 || now - last_stats < std::chrono::seconds(1)) return;
  last_stats = now;
  std::string o = "{\"loops\":{";
  std::string mods;
  for (size_t i = 0; i < stats_taps.size(); ++i) {
    const auto& v = stats_latest[i];
    if (v.empty()) continue;
    if (o.back() != '{') o += ',';
    append_json_string(o, stats_taps[i]->loop->name());
    o += ":{";
    for (size_t k = 0; k < StatsTap::kLoopValues; ++k) {
      if (k) o += ',';
      o += std::string("\"") + kLoopFields[k] + "\":";
      append_json_number(o, v[k]);
    }
    o += '}';
    const double* m = v.data() + StatsTap::kLoopValues;
    const double us_per_tick = double(hook_ticks_to_ns(1000000000)) * 1e-12;  // ticks -> us
    for (const Module* mod : stats_taps[i]->modules) {
      if (!mods.empty()) mods += ',';
      append_json_string(mods, mod->path());
      mods += ":{";
      for (size_t k = 0; k < StatsTap::kModuleValues; ++k) {
        if (k) mods += ',';
        mods += std::string("\"") + kModuleFields[k] + "\":";
        append_json_number(mods, k < 4 ? m[k] * us_per_tick : m[k]);
      }
      mods += '}';
      m += StatsTap::kModuleValues;
    }
  }
  o += "},\"modules\":{" + mods + "},\"live\":{\"clients\":" + std::to_string(sessions.size()) +
       ",\"messages_sent\":" + std::to_string(sent.load()) + ",\"dropped\":" + std::to_string(dropped.load()) +
       ",\"tap_dropped\":" + std::to_string(taps->total_dropped()) + "}}";
  TapMessage m;
  m.channel = stats_channel;
  m.time = TimePoint(part.sim_clock() ? latest_ns : monotonic_now().count());
  m.data = &o;
  fan_out(m);
}

void LiveServer::Impl::do_accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor.is_open()) return;
    if (!ec) {
      // Connections that say nothing are bounded: beyond 32 the oldest one goes, so that a
      // flood of silent connections cannot lock real clients out.
      size_t n = 0;
      for (auto it = handshaking.begin(); it != handshaking.end();) {
        auto p = it->lock();
        if (!p || !p->in_handshake) it = handshaking.erase(it);
        else ++n, ++it;
      }
      if (n >= 32)
        if (auto oldest = handshaking.front().lock()) {
          handshaking.pop_front();
          oldest->close("too many connections in their handshake");
        }
      auto session = std::make_shared<Session>(*this, std::move(socket));
      handshaking.push_back(session);
      session->run();
    }
    do_accept();
  });
}

void LiveServer::Impl::fan_out(const TapMessage& m) {
  std::shared_ptr<const std::string> body;
  const uint64_t ts = uint64_t(m.time.count() + offset_ns);
  for (const auto& s : sessions) {
    auto it = s->subs_by_channel.find(m.channel);
    if (it == s->subs_by_channel.end()) continue;
    if (!body) body = std::make_shared<const std::string>(*m.data);
    for (uint32_t sub : it->second) {
      Outgoing o;
      o.binary = true;
      o.head[0] = live::kMessageData;
      live::put_u32(o.head.data() + 1, sub);
      live::put_u64(o.head.data() + 5, ts);
      o.head_len = 13;
      o.body = body;
      if (s->send(std::move(o), true)) sent.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

void LiveServer::Impl::broadcast_parameters(const std::vector<size_t>& which) {
  for (const auto& s : sessions) {
    json out{{"op", "parameterValues"}, {"parameters", json::array()}};
    for (size_t i : which)
      if (s->all_param_subs || s->param_subs.count(params[i].name)) out["parameters"].push_back(param_message(params[i]));
    if (!out["parameters"].empty()) s->send_text(out);
  }
}

void LiveServer::Impl::pump() {
  wake.awake();  // pushes from now on find the flag down: no eventfd writes while awake
  const auto now = std::chrono::steady_clock::now();
  for (const StatsTap* t : stats_taps) latest_ns = std::max(latest_ns, t->now_ns.load(std::memory_order_relaxed));
  taps->drain([this](const TapMessage& m) { fan_out(m); }, &encode_error,
              [this, now](size_t ch, TimePoint t) {
                latest_ns = std::max<int64_t>(latest_ns, t.count());
                if (subscribers[ch] <= 0) return false;
                if (!part.sim_clock()) {
                  // the real clock: a period apart in cycle time, however late the server drains
                  if (t.count() - last_sent_cycle_ns[ch] < period_ns) return false;
                } else if (now - last_sent[ch] < period &&
                           (last_sent[ch] != now || t.count() - last_sent_cycle_ns[ch] < period_ns)) {
                  // the simulated clock: a period apart on the server's clock (a simulation may
                  // run faster than real time), and in the drain that sent one, the cycles that
                  // waited with it as far as they lie a period apart in cycle time
                  return false;
                }
                last_sent[ch] = now;
                last_sent_cycle_ns[ch] = t.count();
                return true;
              });
  pump_stats(now);
  if (!encode_error.empty() && encode_error != "-") {
    std::cerr << "mca: live: cannot encode " << encode_error << " (counted as dropped)\n";
    encode_error = "-";
  }
  sleep_or_pump();
  if (sessions.empty()) return;
  if (now - last_time_sent >= std::chrono::milliseconds(50)) {
    last_time_sent = now;
    const int64_t t = part.sim_clock() ? latest_ns : monotonic_now().count() + offset_ns;
    for (const auto& s : sessions) {
      Outgoing o;
      o.binary = true;
      o.head[0] = live::kTime;
      live::put_u64(o.head.data() + 1, uint64_t(t + (part.sim_clock() ? offset_ns : 0)));
      o.head_len = 9;
      s->send(std::move(o), true);
    }
  }
  if (now - last_drop_report >= std::chrono::seconds(1)) {
    last_drop_report = now;
    for (const auto& s : sessions)
      if (s->dropped_ != s->dropped_said_) {
        s->status(1, std::to_string(s->dropped_ - s->dropped_said_) + " messages dropped: the send queue (" +
                         format_param(config.queue_mib) + " MiB) is full; " + std::to_string(s->dropped_) +
                         " in all (the client reads too slowly, or subscribes to too much)");
        s->dropped_said_ = s->dropped_;
      }
  }
}

// From when on each tap's pushes are wanted: the earliest due time of its subscribed
// channels (steady clock); never, when nobody subscribed to any of them.
void LiveServer::Impl::update_interest() {
  for (size_t t = 0; t < taps->tap_count(); ++t) {
    int64_t from = ChannelTaps::kNever;
    for (size_t ch : taps->tap_channels(t))
      if (subscribers[ch] > 0) from = std::min<int64_t>(from, due_from(ch));
    taps->set_interest(t, std::max<int64_t>(from, 1));  // 1, not 0 (0 = every cycle, regardless)
  }
}

// Lowers the wake-up flag, then looks at the rings once more: a push that came between the
// drain and the flag did not write the eventfd, so it is pumped now.
void LiveServer::Impl::sleep_or_pump() {
  update_interest();
  wake.sleep();
  const int64_t t = std::chrono::steady_clock::now().time_since_epoch().count();
  for (size_t i = 0; i < taps->tap_count(); ++i) {
    if (!taps->pending(i)) continue;
    bool due = false;
    for (size_t ch : taps->tap_channels(i))
      due = due || (subscribers[ch] > 0 && due_from(ch) <= t);
    if (due && !pump_posted) {
      wake.awake();
      pump_posted = true;
      net::post(ioc, [this] {
        pump_posted = false;
        if (!stopped.load()) pump();
      });
      return;
    }
  }
}

void LiveServer::Impl::arm_wake() {
  wake_sd.async_wait(net::posix::stream_descriptor::wait_read, [this](beast::error_code ec) {
    if (ec || stopped.load()) return;
    wake.consume();
    pump();
    arm_wake();
  });
}

void LiveServer::Impl::schedule_pump() {
  pump_timer.expires_after(std::chrono::milliseconds(50));
  pump_timer.async_wait([this](beast::error_code ec) {
    if (ec || stopped.load()) return;
    pump();
    schedule_pump();
  });
}

LiveServer::LiveServer(Part& part, const LiveConfig& config) : impl_(std::make_unique<Impl>(part, config)) {
  if (!part.built()) throw std::logic_error("LiveServer: build the part first");
  Impl& s = *impl_;
  s.period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / config.rate_hz));
  s.period_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(s.period).count();
  s.queue_limit = std::max<size_t>(size_t(64) << 10, size_t(config.queue_mib * 1048576.0));
  // The rings only bridge the 2 ms between two drains (and a busy moment of the server's
  // thread): 8 MiB for all of them (an image board gets at least 2 slots).
  s.taps = std::make_unique<ChannelTaps>(part, part_channels(part), size_t(8) << 20);
  s.taps->set_wake(&s.wake);
  for (size_t t = 0; t < s.taps->tap_count(); ++t) s.taps->set_interest(t, ChannelTaps::kNever);  // nobody subscribed yet
  s.wake_sd.assign(::dup(s.wake.fd()));
  s.channels = s.taps->channels();
  s.add_stats_channel();
  for (size_t i = 0; i < s.channels.size(); ++i) s.channel_by_id[s.channels[i].id] = i;
  s.last_sent.assign(s.channels.size(), std::chrono::steady_clock::time_point{});
  s.last_sent_cycle_ns.assign(s.channels.size(), 0);
  s.subscribers.assign(s.channels.size(), 0);
  std::function<void(const Module&)> visit = [&](const Module& m) {
    if (&m != &part.root())
      for (ParameterBase* p : m.parameters()) {
        ParamEntry e;
        e.name = m.path() + "." + p->name();
        e.p = p;
        e.value = param_json_value(*p);
        s.param_by_name[e.name] = s.params.size();
        s.params.push_back(std::move(e));
      }
    if (m.is_group())
      for (const auto& c : static_cast<const Group&>(m).children()) visit(*c);
  };
  visit(part.root());
  s.offset_ns = part.sim_clock() ? 0 : realtime_minus_monotonic();
  s.taps->set_stamp_offset(s.offset_ns);  // boards' inner timestamps on the log time line
  s.session_id = std::to_string(getpid()) + "-" + std::to_string(monotonic_now().count());
  beast::error_code ec;
  auto addr = net::ip::make_address(config.bind, ec);
  if (ec) throw std::runtime_error("live: bind address '" + config.bind + "': " + ec.message());
  tcp::endpoint ep(addr, uint16_t(config.port));
  s.acceptor.open(ep.protocol(), ec);
  if (!ec) s.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(ep, ec);
  if (!ec) s.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec)
    throw std::runtime_error("live: cannot listen on " + config.bind + ":" + std::to_string(config.port) + ": " +
                             ec.message() + (config.port ? " (another part on that port? --live 0 picks a free one)" : ""));
  s.bound_port = s.acceptor.local_endpoint().port();
}

LiveServer::~LiveServer() { stop(); }

void LiveServer::start() {
  Impl& s = *impl_;
  if (s.started.exchange(true)) return;
  s.do_accept();
  s.schedule_pump();
  s.arm_wake();
  s.thread = std::thread([&s] {
    // Below the loops (Linux: nice is per thread): with every CPU busy, a loop wins.
    setpriority(PRIO_PROCESS, pid_t(syscall(SYS_gettid)), 10);
    s.part.keep_thread_off_loop_cpus();  // and off the CPUs of pinned loops
    for (;;) {
      try {
        s.ioc.run();
        break;
      } catch (const std::exception& e) {
        std::cerr << "mca: live: " << e.what() << " (the server goes on)\n";
      }
    }
  });
}

void LiveServer::stop() {
  Impl& s = *impl_;
  if (!s.started.load() || s.stopped.exchange(true)) return;
  net::post(s.ioc, [&s] {
    beast::error_code ec;
    s.acceptor.close(ec);
    s.pump_timer.cancel();
    s.wake_sd.close(ec);
    auto all = s.sessions;
    for (const auto& x : all) x->close("server stopping");
    s.ioc.stop();
  });
  if (s.thread.joinable()) s.thread.join();
  s.sessions.clear();
}

int LiveServer::port() const { return impl_->bound_port; }
std::string LiveServer::url() const {
  std::string host = impl_->config.bind == "0.0.0.0" ? "127.0.0.1" : impl_->config.bind;
  if (host.find(':') != std::string::npos) host = "[" + host + "]";
  return "ws://" + host + ":" + std::to_string(impl_->bound_port);
}
size_t LiveServer::clients() const { return impl_->n_clients.load(); }
uint64_t LiveServer::clients_served() const { return impl_->served.load(); }
uint64_t LiveServer::messages_sent() const { return impl_->sent.load(); }
uint64_t LiveServer::dropped() const { return impl_->dropped.load(); }
uint64_t LiveServer::tap_dropped() const { return impl_->taps->total_dropped(); }
uint64_t LiveServer::wakeups() const { return impl_->wake.notifications(); }

void LiveServer::print_summary(std::ostream& out) const {
  out << "live: " << url() << ": " << clients_served() << " client" << (clients_served() == 1 ? "" : "s") << " served, "
      << messages_sent() << " messages sent, " << dropped() << " dropped (send queues), " << tap_dropped()
      << " dropped (taps)\n";
}

}  // namespace mca
