// With the live server on and two clients subscribed to every channel, the loops still
// allocate nothing per cycle: the server's taps copy into preallocated rings, and everything
// else (encoding, queues, sockets) happens on the server's thread.
#include <gtest/gtest.h>

#include "live_support.h"
#include "mca/config.h"
#include "support/alloc_counter.h"
#include "support/source_path.h"

using namespace mca;
using namespace mca::test;

namespace {
// Subscribes to every channel; true once a data message arrived.
bool subscribe_all(LiveClient& c, Part& part) {
  for (const auto& ch : c.channels()) c.subscribe(ch.id);
  for (int k = 0; k < 200; ++k) {
    part.run_for(milliseconds(10));
    LiveMessage m;
    LiveData d;
    while (c.next(m, milliseconds(5)))
      if (parse_data(m, d)) return true;
  }
  return false;
}

// Whether a data message reaches `c` within `wait` (it returns at the first).
bool got_data(LiveClient& c, milliseconds wait) {
  return read_until(c, wait, [&](const LiveMessage& m) {
    LiveData d;
    return parse_data(m, d);
  });
}
}  // namespace

TEST(LiveAllocation, GraspLoopsWithTwoClientsSubscribedToEverythingAllocateNothing) {
  LoadOptions o;
  o.sets = {"hand.heatmap.every_n=0", "vision.overlay.every_n=0"};
  auto part = load_part(source_path("config/grasp_part.yaml"), o);
  part->use_sim_clock(true);
  LiveConfig cfg = loopback();
  cfg.rate_hz = 1000;  // every cycle is due: the most work for the server
  LiveServer server(*part, cfg);
  part->start();
  server.start();
  LiveClient a(server.url()), b(server.url());
  ASSERT_TRUE(subscribe_all(a, *part));
  ASSERT_TRUE(subscribe_all(b, *part));
  part->run_for(milliseconds(200));  // vision warm-up, first plan
  Loop& hand = *part->loop("hand");
  TimePoint t = part->sim_now();
  start_counting_allocations();
  for (int k = 0; k < 600; ++k) hand.run_cycle(t + milliseconds(5 * k));
  EXPECT_EQ(stop_counting_allocations(), 0u) << "allocations in 600 hand cycles with two live clients";
  EXPECT_TRUE(got_data(a, scaled(milliseconds(20000))));
  EXPECT_TRUE(got_data(b, scaled(milliseconds(20000))));
  server.stop();
  part->stop();
}
