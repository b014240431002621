// One WebSocket connection of the live server: the HTTP upgrade (subprotocol, client limit),
// reading frames into its ClientProtocol, and its bounded send queue. Data messages beyond
// the queue's limit are dropped and counted; answers and statuses never are, but a client
// whose answers alone fill the limit (it asks and never reads) is closed.
#pragma once
#include <array>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <memory>
#include <string>

#include "client_protocol.h"
#include "server_impl.h"

namespace mca::live {

// A queued frame: a small binary header (copied) and a shared body (one copy for every
// subscriber of a message).
struct Outgoing {
  bool binary = false;
  bool control = false;  // an answer or status (never dropped), not data
  std::array<unsigned char, 16> head{};
  size_t head_len = 0;
  std::shared_ptr<const std::string> body;
  size_t bytes() const { return head_len + (body ? body->size() : 0); }
};

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(LiveServer::Impl& server, boost::asio::ip::tcp::socket socket);

  // Reads the upgrade request (bounded in time), then serves the connection.
  void run();
  // Queues a message; returns whether it was queued. Data (`droppable`) beyond the limit is
  // dropped (one message always fits, however large).
  bool send(Outgoing o, bool droppable);
  void send_text(const json& j, bool droppable = false);
  void status(StatusLevel level, const std::string& message, const json& id = nullptr);
  void close(const std::string& why);
  // Answers 503 with `why` before the upgrade request was read, and closes.
  void refuse_busy(const std::string& why);

  ClientProtocol& protocol() { return protocol_; }
  uint64_t dropped_ = 0, dropped_said_ = 0;  // data messages dropped; of them, reported
  bool in_handshake = false;

 private:
  using Stream = boost::beast::websocket::stream<boost::beast::tcp_stream>;
  void on_request(boost::beast::error_code ec);
  bool choose_subprotocol(std::string& chosen);
  void accept(const std::string& subprotocol);
  void reject(boost::beast::http::status st, const std::string& text);
  void on_accept(boost::beast::error_code ec);
  void do_read();
  void on_read(boost::beast::error_code ec);
  void write_next();

  LiveServer::Impl& srv_;
  Stream ws_;
  boost::beast::flat_buffer hbuf_, rbuf_;
  boost::beast::http::request<boost::beast::http::string_body> req_;
  std::deque<Outgoing> queue_;
  size_t queued_ = 0, control_queued_ = 0;  // bytes waiting; of them answers and statuses
  bool writing_ = false, closed_ = false;
  bool refused_ = false;      // answered before its request was read
  bool holds_place_ = false;  // counted in the server's upgrades under way
  ClientProtocol protocol_;
};

}  // namespace mca::live
