// The live server's wake-up (mca/tap_rings.h TapWake) and its thread's place: a loop nobody
// watches neither copies nor wakes the server; a subscribed channel wakes it about once per
// due message; the server's thread keeps off a pinned loop's CPU.
#include <gtest/gtest.h>
#include <sched.h>

#include <filesystem>
#include <string>
#include <thread>

#include "live_support.h"

using namespace mca;
using namespace mca::test;
using Clock = std::chrono::steady_clock;

TEST(LiveWake, ALoopNobodyWatchesNeverWakesTheServer) {
  Running r;
  LiveClient c(r.url());  // connected, subscribed to nothing
  const auto& sensed = static_cast<LiveProbe&>(r.part->get("g.m")).sensed;
  const auto end = Clock::now() + scaled(milliseconds(5000));
  while (sensed.load() < 150 && Clock::now() < end) read_until(c, milliseconds(20), [](const LiveMessage&) { return false; });
  ASSERT_GE(sensed.load(), 150u) << "the 2 ms loop did not run";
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
  const auto end = Clock::now() + scaled(milliseconds(5000));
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
  const auto& sensed = static_cast<LiveProbe&>(r.part->get("g.m")).sensed;
  const uint64_t cycles0 = sensed.load();
  uint32_t sub = c.subscribe(c.find("/g/m/so")->id);
  auto got = collect(c, sub, milliseconds(1000));
  const uint64_t cycles = sensed.load() - cycles0;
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
