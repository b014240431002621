// The live server's per-channel rate limit and its wake-ups, in process on loopback: a
// subscribed channel arrives at most at rate_hz, a loop at or a little above the rate passes
// at its own rate, and a loop nobody watches never wakes the server.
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
  collect(c, sub, milliseconds(100));  // in flight
  EXPECT_TRUE(collect(c, sub, milliseconds(300)).empty()) << "messages after unsubscribe";
  EXPECT_GT(r.server->messages_sent(), 0u);
}

// The wake-up (mca/channels.h TapWake): a loop nobody watches neither copies nor wakes the
// server; a subscribed channel wakes it about once per due message, not once per cycle.
TEST(LiveWake, ALoopNobodyWatchesNeverWakesTheServer) {
  Running r;
  LiveClient c(r.url());  // connected, subscribed to nothing
  Loop& fast = *r.part->loop("fast");
  const auto end = Clock::now() + milliseconds(5000);
  while (fast.stats().cycles < 150 && Clock::now() < end) read_until(c, milliseconds(20), [](const LiveMessage&) { return false; });
  ASSERT_GE(fast.stats().cycles, 150u) << "the 2 ms loop did not run";
  EXPECT_EQ(r.server->wakeups(), 0u);
  EXPECT_EQ(r.server->tap_dropped(), 0u);
}

// The server's thread keeps off the CPU of a pinned loop (Part::keep_thread_off_loop_cpus):
// some thread of this process, started by the server, is no longer allowed on it.
TEST(LiveWake, TheServerKeepsOffAPinnedLoopsCpu) {
  cpu_set_t mine;
  ASSERT_EQ(sched_getaffinity(0, sizeof mine, &mine), 0);
  const int expected = CPU_COUNT(&mine) > 1 ? 1 : 0;  // with one CPU there is nowhere else to go
  int last = -1;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &mine)) last = c;
  auto part = std::make_unique<Part>("pinned");
  LoopConfig lc{milliseconds(2)};
  lc.cpu = last;
  part->add_loop("fast", lc);
  part->add_group("g", "fast").add<LiveProbe>("m");
  part->build();
  auto off_last = [&] {  // threads of this process not allowed on `last`
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator("/proc/self/task")) {
      cpu_set_t s;
      if (sched_getaffinity(pid_t(std::stoi(e.path().filename().string())), sizeof s, &s) == 0 && !CPU_ISSET(last, &s)) ++n;
    }
    return n;
  };
  ASSERT_EQ(off_last(), 0);
  LiveServer server(*part, loopback());
  part->start();
  server.start();
  const auto end = Clock::now() + milliseconds(5000);
  while (expected > 0 && off_last() == 0 && Clock::now() < end) std::this_thread::yield();
  EXPECT_EQ(off_last(), expected) << "the server's thread (only it) should have left CPU " << last;
  LiveClient c(server.url());  // and it serves
  EXPECT_FALSE(c.channels().empty());
  server.stop();
  part->stop();
}

TEST(LiveWake, ASubscribedVectorWakesTheServerPerMessageNotPerCycle) {
  LiveConfig cfg = loopback();
  cfg.rate_hz = 20;
  Running r(cfg);
  LiveClient c(r.url());
  const uint64_t cycles0 = r.part->loop("fast")->stats().cycles;
  uint32_t sub = c.subscribe(c.find("/g/m/so")->id);
  auto got = collect(c, sub, milliseconds(1000));
  const uint64_t cycles = r.part->loop("fast")->stats().cycles - cycles0;
  ASSERT_GE(got.size(), 8u);
  EXPECT_GE(r.server->wakeups(), 1u);
  // ~20 due messages in ~500 cycles; a few extra wake-ups when a push races the server's sleep
  EXPECT_LE(r.server->wakeups(), 2 * got.size() + 10) << cycles << " cycles";
  EXPECT_GT(cycles, 5 * r.server->wakeups());
  EXPECT_EQ(r.server->tap_dropped(), 0u);
}

TEST(LiveWake, EveryCycleRateDeliversEveryCycle) {
  LiveConfig cfg = loopback();
  cfg.rate_hz = 1000;  // above the 500 Hz loop: every cycle is due
  Running r(cfg);
  LiveClient c(r.url());
  uint32_t sub = c.subscribe(c.find("/g/m/so")->id);
  auto got = collect(c, sub, milliseconds(600));
  ASSERT_GE(got.size(), 20u);
  // consecutive cycles: also when the server was late and several cycles waited in one drain
  // (they lie a period apart in cycle time); a cycle is missing only where a ring or a send
  // queue was full, which is counted
  size_t gaps = 0;
  for (size_t i = 1; i < got.size(); ++i) gaps += got[i].second["cycle"].get<double>() != got[i - 1].second["cycle"].get<double>() + 1;
  EXPECT_LE(gaps, r.server->tap_dropped() + r.server->dropped()) << got.size() << " messages";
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

