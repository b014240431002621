// The live server's per-channel rate limit, in process on loopback: a subscribed channel
// arrives at most at rate_hz, and a loop at or a little above the rate passes at its own rate.
#include <gtest/gtest.h>

#include <sched.h>

#include <filesystem>
#include <thread>

#include "live_support.h"

using namespace mca;
using namespace mca::test;
using Clock = std::chrono::steady_clock;

TEST(Live, SubscribedVectorArrivesRateLimitedWithIncreasingTimestamps) {
  LiveConfig cfg = loopback();
  cfg.rate_hz = 20;
  Running r(cfg);
  LiveClient c(r.url());
  uint32_t sub = c.subscribe(c.find("/g/m/so")->id);
  auto got = collect(c, sub, milliseconds(1000));
  // 500 cycles in that second; at most 20 per second (+1 for the window's edges) reach the client
  EXPECT_GE(got.size(), 8u);
  EXPECT_LE(got.size(), 22u);
  for (size_t i = 1; i < got.size(); ++i) {
    EXPECT_GT(got[i].first, got[i - 1].first);
    EXPECT_GT(got[i].second["cycle"].get<double>(), got[i - 1].second["cycle"].get<double>());
  }
  ASSERT_FALSE(got.empty());
  // wall-clock nanoseconds
  const double now_s = double(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                  std::chrono::system_clock::now().time_since_epoch()).count()) * 1e-9;
  EXPECT_NEAR(double(got.back().first) * 1e-9, now_s, 5.0);
  EXPECT_TRUE(got.back().second.contains("value"));
  c.unsubscribe(sub);
  // A round trip after it: the server answers in order, so once the answer is here every message
  // it sent before the unsubscribe is here too (kept by the client; read them first).
  c.get_parameters({}, scaled(milliseconds(20000)));
  for (LiveMessage m; c.next(m, milliseconds(0));) {
  }
  EXPECT_TRUE(collect(c, sub, milliseconds(300)).empty()) << "messages after unsubscribe";
  EXPECT_GT(r.server->messages_sent(), 0u);
}

// A loop a little faster than rate_hz (33 ms, 30.3 Hz, under the default 30) passes at its own
// rate, not every other cycle. Counted in cycles: of the cycles the delivered window spans,
// (nearly) every one arrives, however slow the machine is.
TEST(Live, ALoopJustAboveTheRatePassesAtItsOwnRate) {
  LiveConfig cfg = loopback();
  cfg.rate_hz = 30;
  auto p = std::make_unique<Part>("rate");
  p->add_loop("vision", LoopConfig{std::chrono::microseconds(33000)});
  p->add_group("g", "vision").add<LiveProbe>("m");
  p->build();
  Running r(cfg, std::move(p));
  LiveClient c(r.url());
  uint32_t sub = c.subscribe(c.find("/g/m/so")->id);
  auto got = collect(c, sub, milliseconds(2000));
  ASSERT_GE(got.size(), 10u);
  const double first = got.front().second["cycle"].get<double>(), last = got.back().second["cycle"].get<double>();
  const double spanned = last - first + 1;
  const double lost = double(r.server->tap_dropped() + r.server->dropped());
  EXPECT_GE(double(got.size()) + lost, 0.95 * spanned) << got.size() << " of " << spanned << " cycles";
}

