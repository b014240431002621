// LiveClient: a small client of the Foxglove WebSocket protocol, the one `mca live` and the
// tests use. Blocking calls with timeouts, on the calling thread (no thread of its own).
//
//   mca::LiveClient c("ws://127.0.0.1:8765");          // connects, reads serverInfo + advertise
//   uint32_t sub = c.subscribe(c.find("/hand/controller/so")->id);
//   mca::LiveMessage m;
//   while (c.next(m, std::chrono::seconds(1))) { mca::LiveData d; if (parse_data(m, d)) ... }
//   mca::Status s = c.set_parameter("hand.gripper.error_u_mm", 4.0);  // !s: s.message() is the server's reason
//
// The header names only the standard library (the client reads JSON with nlohmann-json and
// speaks WebSocket with Boost.Beast, both private to mcakit::live): messages come as their
// text, parameter values as a LiveValue.
#pragma once
#include <chrono>
#include <cstdint>
#include <deque>
#include <iosfwd>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "mca/status.h"

namespace mca {

// Connection failures, handshake refusals, a closed connection, timeouts of request/answer calls.
class LiveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A parameter's value as the protocol carries it: null, a boolean, a whole number, a number
// or a string; any other JSON (an array, an object) is kept as its text (kind kOther).
class LiveValue {
 public:
  enum class Kind { kNull, kBool, kInt, kDouble, kString, kOther };
  LiveValue() = default;
  LiveValue(bool b) : kind_(Kind::kBool), b_(b) {}
  template <class T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>, int> = 0>
  LiveValue(T v) : kind_(Kind::kInt), i_(int64_t(v)) {
    if constexpr (std::is_unsigned_v<T>)
      if (uint64_t(v) > uint64_t(INT64_MAX)) kind_ = Kind::kDouble, d_ = double(v);
  }
  template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
  LiveValue(T v) : kind_(Kind::kDouble), d_(double(v)) {}
  LiveValue(const char* s) : kind_(Kind::kString), s_(s) {}
  LiveValue(std::string s) : kind_(Kind::kString), s_(std::move(s)) {}
  // From JSON text; throws std::invalid_argument when it is not JSON.
  static LiveValue from_json(const std::string& text);

  Kind kind() const { return kind_; }
  bool is_number() const { return kind_ == Kind::kInt || kind_ == Kind::kDouble; }
  bool as_bool() const { return b_; }          // kBool
  int64_t as_int() const { return i_; }        // kInt
  double as_double() const { return kind_ == Kind::kInt ? double(i_) : d_; }  // kInt, kDouble
  const std::string& as_string() const { return s_; }  // kString (kOther: its JSON text)
  std::string json_text() const;  // 3.5, 7, true, "hello", null
  // Same kind and value (7 and 7.0 differ, as the protocol's types do).
  bool operator==(const LiveValue& o) const;
  bool operator!=(const LiveValue& o) const { return !(*this == o); }

 private:
  Kind kind_ = Kind::kNull;
  bool b_ = false;
  int64_t i_ = 0;
  double d_ = 0;
  std::string s_;
};
std::ostream& operator<<(std::ostream& out, const LiveValue& v);  // its JSON text

// One entry of a parameterValues answer.
struct LiveParameter {
  std::string name;
  LiveValue value;
  std::string type;  // "float64" for a double parameter, else empty
};

// The server's serverInfo message.
struct LiveServerInfo {
  std::string name, session_id;
  std::vector<std::string> capabilities, supported_encodings;
  std::vector<std::pair<std::string, std::string>> metadata;  // in the server's order
  std::string message;  // the whole message, JSON text
  bool has(const std::string& capability) const;
};

struct LiveChannel {
  uint32_t id = 0;
  std::string topic, encoding, schema_name, schema, schema_encoding;
};

struct LiveMessage {
  bool binary = false;
  std::string data;
};

// A decoded binary messageData (0x01) frame; `payload` points into the message.
struct LiveData {
  uint32_t subscription = 0;
  uint64_t timestamp_ns = 0;
  std::string_view payload;
};
bool parse_data(const LiveMessage& m, LiveData& out);
// A binary time (0x02) frame.
bool parse_time(const LiveMessage& m, uint64_t& ns);

// "ws://host:port/path" parts; false when it is not such a URL.
bool parse_ws_url(const std::string& url, std::string& host, std::string& port, std::string& target);

class LiveClient {
 public:
  using ms = std::chrono::milliseconds;
  // Connects and waits for serverInfo and advertise (when `wait_for_advertise`); throws LiveError.
  explicit LiveClient(const std::string& url, ms timeout = ms(5000),
                      std::vector<std::string> subprotocols = {"foxglove.sdk.v1", "foxglove.websocket.v1"},
                      bool wait_for_advertise = true);
  ~LiveClient();
  LiveClient(const LiveClient&) = delete;
  LiveClient& operator=(const LiveClient&) = delete;

  const std::string& subprotocol() const { return subprotocol_; }
  const LiveServerInfo& server_info() const { return server_info_; }
  const std::vector<LiveChannel>& channels() const { return channels_; }
  const LiveChannel* find(const std::string& topic) const;
  bool open() const;

  // Raw frames.
  void send_text(const std::string& text);
  void send_binary(const std::string& bytes);
  // The next message from the server; false when none came within `timeout`. Throws LiveError
  // once the connection is closed (and nothing is left to read).
  bool next(LiveMessage& m, ms timeout);
  // The next text message with this op, as its text (others kept for next()); nullopt on timeout.
  std::optional<std::string> wait_op(const std::string& op, ms timeout);

  // Protocol requests.
  uint32_t subscribe(uint32_t channel_id);  // the subscription id
  void unsubscribe(uint32_t subscription);
  // parameterValues' "parameters" for these names (all when empty); throws LiveError on timeout.
  std::vector<LiveParameter> get_parameters(const std::vector<std::string>& names, ms timeout = ms(5000));
  // Sets one parameter and waits for the answer: ok, or the server's status message.
  Status set_parameter(const std::string& name, const LiveValue& value, ms timeout = ms(5000));
  // Client publishing: advertises a channel for `topic` (json); returns its id.
  uint32_t advertise(const std::string& topic);
  void publish(uint32_t channel, const std::string& json_payload);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  std::string subprotocol_;
  LiveServerInfo server_info_;
  std::vector<LiveChannel> channels_;
  std::deque<LiveMessage> kept_;
  uint32_t next_sub_ = 1, next_request_ = 1, next_channel_ = 1;
};

}  // namespace mca
