// One WebSocket connection of the live server (session.h).
#include "session.h"

namespace mca::live {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

Session::Session(LiveServer::Impl& server, tcp::socket socket)
    : srv_(server), ws_(std::move(socket)), protocol_(server.protocol) {}

void Session::run() {
  in_handshake = true;
  beast::get_lowest_layer(ws_).expires_after(kHttpReadTimeout);
  http::async_read(beast::get_lowest_layer(ws_), hbuf_, req_,
                   [self = shared_from_this()](beast::error_code ec, size_t) { self->on_request(ec); });
}

bool Session::send(Outgoing o, bool droppable) {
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

void Session::send_text(const json& j, bool droppable) {
  Outgoing o;
  o.body = std::make_shared<const std::string>(j.dump(-1, ' ', false, json::error_handler_t::replace));
  send(std::move(o), droppable);
}

void Session::status(StatusLevel level, const std::string& message, const json& id) {
  send_text(status_message(level, message, id));
}

void Session::close(const std::string& why) {
  if (closed_) return;
  closed_ = true;
  (void)why;
  beast::error_code ec;
  beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
  beast::get_lowest_layer(ws_).socket().close(ec);
  srv_.remove(this);
}

// The subprotocol to answer with: foxglove.sdk.v1 when offered, else foxglove.websocket.v1.
bool Session::choose_subprotocol(std::string& chosen) {
  const std::string offered(req_[http::field::sec_websocket_protocol]);
  bool sdk = false, ws1 = false;
  size_t pos = 0;
  while (pos <= offered.size()) {
    size_t comma = offered.find(',', pos);
    if (comma == std::string::npos) comma = offered.size();
    std::string tok = offered.substr(pos, comma - pos);
    tok.erase(0, tok.find_first_not_of(" \t"));
    tok.erase(tok.find_last_not_of(" \t") + 1);
    sdk = sdk || tok == kSdkSubprotocol;
    ws1 = ws1 || tok == kWebSocketSubprotocol;
    pos = comma + 1;
  }
  if (sdk) chosen = kSdkSubprotocol;
  else if (ws1) chosen = kWebSocketSubprotocol;
  return sdk || ws1;
}

void Session::on_request(beast::error_code ec) {
  in_handshake = false;
  if (ec || refused_) return;  // gone, timed out, not HTTP or already refused: nothing to answer
  if (!websocket::is_upgrade(req_))
    return reject(http::status::bad_request,
                  "this is a Foxglove WebSocket server (mcakit): connect with a WebSocket client\n");
  std::string chosen;
  if (!choose_subprotocol(chosen))
    return reject(http::status::bad_request, std::string("no supported subprotocol offered; this server speaks ") +
                                                 kSdkSubprotocol + " and " + kWebSocketSubprotocol + "\n");
  // The upgrades under way hold their places: a client is refused here, with 503, or served.
  if (srv_.sessions.size() + srv_.upgrading >= size_t(srv_.config.max_clients))
    return reject(http::status::service_unavailable,
                  "too many clients: at most " + std::to_string(srv_.config.max_clients) + " at a time\n");
  ++srv_.upgrading;
  holds_place_ = true;
  accept(chosen);
}

// A connection still before its upgrade request that makes way for newer ones is told so.
void Session::refuse_busy(const std::string& why) {
  if (refused_ || closed_) return;
  refused_ = true;
  in_handshake = false;
  reject(http::status::service_unavailable, why + "; try again\n");
}

void Session::accept(const std::string& chosen) {
  beast::get_lowest_layer(ws_).expires_never();
  websocket::stream_base::timeout t{};
  t.handshake_timeout = kHandshakeTimeout;
  t.idle_timeout = kIdleTimeout;  // pinged after half of it in silence: a vanished client goes
  t.keep_alive_pings = true;
  ws_.set_option(t);
  ws_.set_option(websocket::stream_base::decorator([chosen](websocket::response_type& res) {
    res.set(http::field::sec_websocket_protocol, chosen);
    res.set(http::field::server, "mcakit");
  }));
  ws_.read_message_max(kMaxFrameBytes);
  ws_.async_accept(req_, [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
}

void Session::reject(http::status st, const std::string& text) {
  auto res = std::make_shared<http::response<http::string_body>>(st, req_.version());
  res->set(http::field::server, "mcakit");
  res->set(http::field::content_type, "text/plain");
  res->keep_alive(false);
  res->body() = text;
  res->prepare_payload();
  beast::get_lowest_layer(ws_).expires_after(kRejectWriteTimeout);
  http::async_write(beast::get_lowest_layer(ws_), *res, [self = shared_from_this(), res](beast::error_code, size_t) {
    beast::error_code ec;
    beast::get_lowest_layer(self->ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(self->ws_).socket().close(ec);
  });
}

void Session::on_accept(beast::error_code ec) {
  if (holds_place_) --srv_.upgrading, holds_place_ = false;
  if (ec) return;
  srv_.sessions.push_back(shared_from_this());
  srv_.n_clients.store(srv_.sessions.size());
  srv_.served.fetch_add(1);
  send_text(server_info_message(srv_.part.name(), srv_.part.sim_clock(), srv_.config, srv_.session_id));
  send_text(advertise_message(srv_.channels));
  do_read();
}

void Session::do_read() {
  ws_.async_read(rbuf_, [self = shared_from_this()](beast::error_code ec, size_t) { self->on_read(ec); });
}

void Session::on_read(beast::error_code ec) {
  if (ec) {
    if (ec == websocket::error::message_too_big) {
      // Beast answers with close code 1009; say why first if the socket still takes it.
      status(StatusLevel::kError, "frame larger than " + std::to_string(kMaxFrameBytes >> 20) + " MiB: closing");
    }
    close(ec.message());
    return;
  }
  if (closed_) return;
  const auto data = rbuf_.cdata();
  std::string frame(static_cast<const char*>(data.data()), data.size());
  rbuf_.consume(rbuf_.size());
  const bool text = ws_.got_text();
  srv_.apply(*this, text ? protocol_.on_text(frame) : protocol_.on_binary(frame));
  if (!closed_) do_read();
}

void Session::write_next() {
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

}  // namespace mca::live
