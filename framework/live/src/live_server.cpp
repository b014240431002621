// The Foxglove WebSocket server of a part (mca/live_server.h): its construction (the taps,
// the parameters, the listening socket), its thread and its life cycle. Everything runs on
// one thread, the io_context's, which accepts, reads and writes every client (session.cpp)
// and, when a loop's tap pushed a message some client wants (the taps' TapWake, an eventfd),
// drains the taps and fans the due messages out (fan_out.cpp). A timer (kPumpPeriod) sends
// the time and the statistics and is the safety net of the wake-up.
// No state is shared with the loops but the taps' lock-free rings and the parameter command
// queue (Part::set_parameter / set_value).
#include "mca/live_server.h"

#include "mca/thread.h"
#include "mca/time.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <iostream>

#include "live_limits.h"
#include "server_impl.h"
#include "session.h"
#include "mca/say.h"

namespace mca {

namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

// The taps, the statistics channel, the per-channel state and the protocol's view of them.
void attach_channels(LiveServer::Impl& s) {
  s.taps = std::make_unique<ChannelTaps>(s.part, part_channels(s.part), live::kTapRingBytes);
  s.taps->set_wake(&s.wake);
  for (size_t t = 0; t < s.taps->tap_count(); ++t) s.taps->set_interest(t, ChannelTaps::kNever);  // nobody subscribed yet
  s.wake_sd.assign(::dup(s.wake.fd()));
  s.channels = s.taps->channels();
  s.stats_channel = s.channels.size();
  s.channels.push_back(s.stats.attach(s.part, uint16_t(s.channels.size() + 1)));
  for (size_t i = 0; i < s.channels.size(); ++i) s.protocol.channel_by_id[s.channels[i].id] = i;
  s.last_sent.assign(s.channels.size(), std::chrono::steady_clock::time_point{});
  s.last_sent_cycle_ns.assign(s.channels.size(), 0);
  s.cycle_gate.assign(s.channels.size(), live::RateGate());
  s.server_gate.assign(s.channels.size(), live::RateGate());
  s.subscribers.assign(s.channels.size(), 0);
  s.params.add_part(s.part);
  s.protocol.channels = &s.channels;
  s.protocol.params = &s.params;
  s.protocol.allow_writes = s.config.allow_writes;
  Part& part = s.part;
  s.protocol.set_parameter = [&part](const std::string& name, const std::string& text) {
    return part.set_parameter(name, text);
  };
  s.protocol.set_value = [&part](const std::string& path, double v) { return part.set_value(path, v); };
}

void listen(LiveServer::Impl& s) {
  const LiveConfig& config = s.config;
  boost::system::error_code ec;
  auto addr = net::ip::make_address(config.bind, ec);
  if (ec) throw std::runtime_error("live: bind address '" + config.bind + "': " + ec.message());
  tcp::endpoint ep(addr, uint16_t(config.port));
  s.acceptor.open(ep.protocol(), ec);
  if (!ec) s.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(ep, ec);
  if (!ec) s.acceptor.listen(net::socket_base::max_listen_connections, ec);
  auto at = config.where_of.find(config.port ? "port" : "bind");
  const std::string where = at != config.where_of.end() && !at->second.file.empty() ? at->second.str() + ": " : "";
  if (ec)
    throw std::runtime_error(where + "live: cannot listen on " + (addr.is_v6() ? "[" + config.bind + "]" : config.bind) + ":" +
                             std::to_string(config.port) + ": " +
                             ec.message() + (config.port ? " (another part on that port? --live 0 picks a free one)" : ""));
  s.bound_port = s.acceptor.local_endpoint().port();
}

}  // namespace

void LiveServer::Impl::do_accept() {
  acceptor.async_accept([this](boost::system::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor.is_open()) return;
    if (!ec) {
      // Connections that say nothing are bounded: beyond kMaxHandshaking the oldest one goes,
      // so that a flood of silent connections cannot lock real clients out.
      size_t n = 0;
      for (auto it = handshaking.begin(); it != handshaking.end();) {
        auto p = it->lock();
        if (!p || !p->in_handshake) it = handshaking.erase(it);
        else ++n, ++it;
      }
      if (n >= live::kMaxHandshaking)
        if (auto oldest = handshaking.front().lock()) {
          handshaking.pop_front();
          oldest->refuse_busy("too many connections in their handshake");
        }
      auto session = std::make_shared<live::Session>(*this, std::move(socket));
      handshaking.push_back(session);
      session->run();
    }
    do_accept();
  });
}

void LiveServer::Impl::remove(live::Session* s) {
  auto it = std::find_if(sessions.begin(), sessions.end(), [&](const auto& p) { return p.get() == s; });
  if (it == sessions.end()) return;
  std::shared_ptr<live::Session> keep = *it;  // alive until the end of this call
  for (size_t ch : keep->protocol().unsubscribe_all()) --subscribers[ch];
  update_interest();
  sessions.erase(it);
  n_clients.store(sessions.size());
}

void LiveServer::Impl::arm_wake() {
  wake_sd.async_wait(net::posix::stream_descriptor::wait_read, [this](boost::system::error_code ec) {
    if (ec || stopped.load()) return;
    wake.consume();
    pump();
    arm_wake();
  });
}

void LiveServer::Impl::schedule_pump() {
  pump_timer.expires_after(live::kPumpPeriod);
  pump_timer.async_wait([this](boost::system::error_code ec) {
    if (ec || stopped.load()) return;
    pump();
    schedule_pump();
  });
}

LiveServer::LiveServer(Part& part, const LiveConfig& config) : impl_(std::make_unique<Impl>(part, config)) {
  if (!part.built()) throw std::logic_error("LiveServer: build the part first");
  Impl& s = *impl_;
  const double rate = config.rate_hz * (1 + live::kRateTolerance);  // a loop at the rate is not thinned
  s.period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / rate));
  s.period_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(s.period).count();
  s.queue_limit = std::max<size_t>(live::kMinSendQueueBytes, size_t(config.queue_mib * live::kBytesPerMib));
  // The rings only bridge the 2 ms between two drains (and a busy moment of the server's
  // thread): kTapRingBytes for all of them (an image board gets at least 2 slots).
  attach_channels(s);
  s.offset_ns = part.sim_clock() ? 0 : realtime_minus_monotonic_ns();
  s.taps->set_stamp_offset(s.offset_ns);  // boards' inner timestamps on the log time line
  s.session_id = std::to_string(getpid()) + "-" + std::to_string(monotonic_now().count());
  listen(s);
}

LiveServer::~LiveServer() { stop(); }

void LiveServer::start() {
  Impl& s = *impl_;
  if (s.started.exchange(true)) return;
  s.do_accept();
  s.schedule_pump();
  s.arm_wake();
  s.thread = start_named_thread("mca:live", [&s] {
    // Below the loops (Linux: nice is per thread): with every CPU busy, a loop wins.
    setpriority(PRIO_PROCESS, pid_t(syscall(SYS_gettid)), live::kServerNice);
    s.part.keep_thread_off_loop_cpus();  // and off the CPUs of pinned loops
    for (;;) {
      try {
        s.ioc.run();
        break;
      } catch (const std::exception& e) {
        say_line(std::string("mca: live: ") + e.what() + " (the server goes on)");
      }
    }
  });
}

void LiveServer::stop() {
  Impl& s = *impl_;
  if (!s.started.load() || s.stopped.exchange(true)) return;
  net::post(s.ioc, [&s] {
    boost::system::error_code ec;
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
