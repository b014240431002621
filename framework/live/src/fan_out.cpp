// The live server's fan-out: a pump drains the channel taps, keeps to each channel's rate
// (live.rate_hz) and hands each due message to every subscription of it; it sends the time,
// the statistics and the drop reports, and tells every tap from when on it wants pushes
// (the next due time of its subscribed channels; never when nobody subscribed), so that a
// loop nobody watches costs neither copies nor wake-ups.
#include <algorithm>

#include "live_limits.h"
#include "session.h"
#include "mca/say.h"

namespace mca {

using SteadyClock = std::chrono::steady_clock;

// When channel ch's next message is due, in steady-clock ns (the taps' interest): its gate's
// opening on the cycle times under the real clock (the part's monotonic clock is the steady
// clock), on the server's clock under the simulated one.
int64_t LiveServer::Impl::due_from(size_t ch) const {
  return part.sim_clock() ? server_gate[ch].open_from(period_ns) : cycle_gate[ch].open_from(period_ns);
}

// Whether a message of channel ch from the cycle at cycle_ns goes out now (and if so, noted).
bool LiveServer::Impl::due(size_t ch, int64_t cycle_ns, SteadyTime now) {
  if (subscribers[ch] <= 0) return false;
  if (!part.sim_clock()) {
    // the real clock: the rate in cycle time, however late the server drains
    if (!cycle_gate[ch].pass(cycle_ns, period_ns)) return false;
  } else {
    // the simulated clock: the rate on the server's clock (a simulation may run faster than
    // real time), and in the drain that sent one, the cycles that waited with it as far as
    // they lie a period apart in cycle time
    const bool same_drain = last_sent[ch] == now && cycle_ns - last_sent_cycle_ns[ch] >= period_ns;
    if (!same_drain && !server_gate[ch].pass(now.time_since_epoch().count(), period_ns)) return false;
  }
  last_sent[ch] = now;
  last_sent_cycle_ns[ch] = cycle_ns;
  return true;
}

void LiveServer::Impl::fan_out(const TapMessage& m) {
  std::shared_ptr<const std::string> body;
  const uint64_t ts = uint64_t(m.time.count() + offset_ns);
  for (const auto& s : sessions) {
    auto it = s->protocol().subscriptions().find(m.channel);
    if (it == s->protocol().subscriptions().end()) continue;
    if (!body) body = std::make_shared<const std::string>(*m.data);
    for (uint32_t sub : it->second) {
      live::Outgoing o;
      o.binary = true;
      o.head[0] = live::kMessageData;
      live::put_u32(o.head.data() + 1, sub);
      live::put_u64(o.head.data() + 5, ts);
      o.head_len = live::kMessageDataHeaderBytes;
      o.body = body;
      if (s->send(std::move(o), true)) sent.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

void LiveServer::Impl::pump() {
  wake.awake();  // pushes from now on find the flag down: no eventfd writes while awake
  const auto now = SteadyClock::now();
  latest_ns = std::max(latest_ns, stats.latest_cycle_ns());
  auto want = [this, now](size_t ch, TimePoint t) {
    latest_ns = std::max<int64_t>(latest_ns, t.count());
    if (subscribers[ch] > 0 && SteadyClock::now() - now > live::kDrainBudget) return false;  // over budget
    return due(ch, t.count(), now);
  };
  const TapDrain drained = taps->drain([this](const TapMessage& m) { fan_out(m); }, want);
  pump_stats(now);
  if (!drained.status && !encode_error_said) {
    say_line("mca: live: cannot encode " + drained.status.message() + " (counted as dropped)");
    encode_error_said = true;
  }
  sleep_or_pump();
  if (sessions.empty()) return;
  send_time(now);
  report_drops(now);
}

void LiveServer::Impl::pump_stats(SteadyTime now) {
  stats.collect();
  if (subscribers[stats_channel] <= 0 || now - last_stats < live::kStatsPeriod) return;
  last_stats = now;
  const std::string o = stats.message(sessions.size(), sent.load(), dropped.load(), taps->total_dropped());
  TapMessage m;
  m.channel = stats_channel;
  m.time = TimePoint(part.sim_clock() ? latest_ns : monotonic_now().count());
  m.data = &o;
  fan_out(m);
}

void LiveServer::Impl::send_time(SteadyTime now) {
  if (now - last_time_sent < live::kTimePeriod) return;
  last_time_sent = now;
  const int64_t t = part.sim_clock() ? latest_ns : monotonic_now().count() + offset_ns;
  for (const auto& s : sessions) {
    live::Outgoing o;
    o.binary = true;
    o.head[0] = live::kTime;
    live::put_u64(o.head.data() + 1, uint64_t(t + (part.sim_clock() ? offset_ns : 0)));
    o.head_len = live::kTimeBytes;
    s->send(std::move(o), true);
  }
}

void LiveServer::Impl::report_drops(SteadyTime now) {
  if (now - last_drop_report < live::kDropReportPeriod) return;
  last_drop_report = now;
  const auto all = sessions;  // a status may close a session (its answers fill its queue)
  for (const auto& s : all)
    if (s->dropped_ != s->dropped_said_) {
      s->status(live::StatusLevel::kWarning,
                std::to_string(s->dropped_ - s->dropped_said_) + " messages dropped: the send queue (" +
                    format_param(config.queue_mib) + " MiB) is full; " + std::to_string(s->dropped_) +
                    " in all (the client reads too slowly, or subscribes to too much)");
      s->dropped_said_ = s->dropped_;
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
  const int64_t t = SteadyClock::now().time_since_epoch().count();
  for (size_t i = 0; i < taps->tap_count(); ++i) {
    if (!taps->pending(i)) continue;
    bool is_due = false;
    for (size_t ch : taps->tap_channels(i)) is_due = is_due || (subscribers[ch] > 0 && due_from(ch) <= t);
    if (is_due && !pump_posted) {
      wake.awake();
      pump_posted = true;
      boost::asio::post(ioc, [this] {
        pump_posted = false;
        if (!stopped.load()) pump();
      });
      return;
    }
  }
}

void LiveServer::Impl::broadcast_parameters(const std::vector<size_t>& which) {
  const auto all = sessions;  // sending may close a session (its answers fill its queue)
  for (const auto& s : all) {
    std::vector<size_t> wanted;
    for (size_t i : which)
      if (s->protocol().wants_parameter(params.params[i].name)) wanted.push_back(i);
    if (!wanted.empty()) s->send_text(live::parameter_values(params, wanted));
  }
}

void LiveServer::Impl::apply(live::Session& s, live::Outcome&& out) {
  for (size_t ch : out.subscribed) ++subscribers[ch];
  for (size_t ch : out.unsubscribed) --subscribers[ch];
  if (!out.subscribed.empty() || !out.unsubscribed.empty()) update_interest();
  auto keep = s.shared_from_this();  // a reply may close it
  for (const auto& j : out.replies) s.send_text(j);
  if (!out.changed.empty()) broadcast_parameters(out.changed);
}

}  // namespace mca
