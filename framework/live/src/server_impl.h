// The live server's state (LiveServer::Impl), shared by its parts: the sessions (session.cpp),
// the fan-out of the channel taps under the rate limits (fan_out.cpp), and the server's
// life cycle (live_server.cpp). Everything here is used on the server's one thread, the
// io_context's, except the counters the accessors read.
#pragma once
#include <atomic>
#include <boost/asio.hpp>
#include <chrono>
#include <deque>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "client_protocol.h"
#include "mca/channels.h"
#include "mca/live_server.h"
#include "parameters.h"
#include "rate_gate.h"
#include "stats_channel.h"

namespace mca {

namespace live {
class Session;
}

struct LiveServer::Impl {
  using SteadyTime = std::chrono::steady_clock::time_point;
  Part& part;
  LiveConfig config;
  boost::asio::io_context ioc{1};
  boost::asio::ip::tcp::acceptor acceptor{ioc};
  boost::asio::steady_timer pump_timer{ioc};
  TapWake wake;
  boost::asio::posix::stream_descriptor wake_sd{ioc};
  bool pump_posted = false;
  std::thread thread;
  std::unique_ptr<ChannelTaps> taps;
  std::vector<Channel> channels;  // == taps->channels(), by index, then the statistics
  live::ParamTable params;
  live::ProtocolContext protocol;  // what the sessions' protocol sees of all this
  // The per-channel rate limit (rate_gate.h), on the cycle times (the real clock) or on the
  // server's clock (a simulated one); when the last message of a channel was sent (the
  // server's clock) and the cycle time it carried (the part's clock).
  std::vector<live::RateGate> cycle_gate, server_gate;
  std::vector<SteadyTime> last_sent;
  std::vector<int64_t> last_sent_cycle_ns;
  std::vector<int> subscribers;  // per channel, over every session
  std::vector<std::shared_ptr<live::Session>> sessions;  // connected (after the handshake)
  std::deque<std::weak_ptr<live::Session>> handshaking;
  size_t upgrading = 0;  // clients admitted under max_clients whose WebSocket upgrade is under way  // connections before their handshake, oldest first
  std::string session_id;
  int64_t offset_ns = 0;
  int64_t latest_ns = 0;  // newest cycle time seen, on the part's clock
  SteadyTime last_time_sent{}, last_drop_report{}, last_stats{};
  std::chrono::steady_clock::duration period;
  int64_t period_ns = 0;
  size_t queue_limit = 0;
  int bound_port = 0;
  std::atomic<bool> started{false}, stopped{false};
  std::atomic<size_t> n_clients{0};
  std::atomic<uint64_t> served{0}, sent{0}, dropped{0};
  bool encode_error_said = false;  // an encoder error is said once
  live::StatsChannel stats;  // /mcakit/stats, the last of `channels`
  size_t stats_channel = 0;

  Impl(Part& p, const LiveConfig& c) : part(p), config(c) {}

  // live_server.cpp: accepting, the wake-up and the timer.
  void do_accept();
  void arm_wake();
  void schedule_pump();
  void remove(live::Session* s);
  // fan_out.cpp: draining the taps to the subscribers under the rate limits.
  void pump();
  void update_interest();
  void sleep_or_pump();
  bool due(size_t ch, int64_t cycle_ns, SteadyTime now);
  int64_t due_from(size_t ch) const;
  void fan_out(const TapMessage& m);
  void pump_stats(SteadyTime now);
  void send_time(SteadyTime now);
  void report_drops(SteadyTime now);
  void broadcast_parameters(const std::vector<size_t>& which);
  // A session's request done: counts its subscriptions, sends its replies, broadcasts what changed.
  void apply(live::Session& s, live::Outcome&& out);
};

}  // namespace mca
