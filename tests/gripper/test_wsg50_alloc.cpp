// gripper.Wsg50's sense() and control() allocate nothing once running, also while the loop
// streams a new target every cycle and the link answers; and the codec allocates nothing.
#include <gtest/gtest.h>

#include <chrono>
#include <vector>

#include "gripper/wsg50_protocol.h"
#include "gripper/wsg50_sim.h"
#include "rig.h"
#include "support/alloc_counter.h"

using namespace mca;
using namespace mca::gripper;

TEST(Wsg50Allocation, LoopCyclesAllocateNothing) {
  Wsg50Simulator sim(Wsg50SimConfig{});
  sim.start();
  test::GripperRig rig(sim.address());
  ASSERT_TRUE(rig.run_until([&] { return rig.ready(); }));
  rig.ci("speed", 400);
  Loop& hand = *rig.part.loop("hand");
  TimePoint t = rig.part.sim_now();
  const size_t opening = *rig.drv->ci().find("opening"), updates = *rig.drv->so().find("updates");
  const double u0 = rig.drv->so()[updates];
  // cycles as fast as they go, a new target every 100, until the driver has delivered 50
  // new states (the I/O thread's updates arrive meanwhile, at the simulator's real-time
  // rate: the bound is time, not a number of cycles)
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  test::start_counting_allocations();
  int k = 1;
  for (; rig.drv->so()[updates] < u0 + 50 && (k % 1024 || std::chrono::steady_clock::now() < deadline); ++k) {
    rig.drv->ci().set(opening, 60 + 30 * ((k / 100) % 2));
    hand.run_cycle(t + std::chrono::milliseconds(5 * k));
  }
  const uint64_t n = test::stop_counting_allocations();
  EXPECT_EQ(n, 0u) << "allocations in " << k << " cycles";
  EXPECT_GE(rig.drv->so()[updates], u0 + 50) << "the cycles saw new state";
  rig.part.stop();
  sim.stop();
}

TEST(Wsg50Allocation, DecoderAllocatesNothing) {
  uint8_t pkt[wsg::kMaxPacket];
  const uint8_t pl[6] = {0, 0, 1, 2, 3, 4};
  const size_t n = wsg::encode(wsg::kForce, pl, 6, pkt, sizeof pkt);
  wsg::Decoder d;
  int got = 0;
  test::start_counting_allocations();
  for (int i = 0; i < 1000; ++i) {
    d.push(pkt, n);
    wsg::Packet p;
    while (d.next(p)) ++got;
  }
  EXPECT_EQ(test::stop_counting_allocations(), 0u);
  EXPECT_EQ(got, 1000);
  // the counter counts: a control
  test::start_counting_allocations();
  auto* v = new std::vector<int>(10);
  const uint64_t control = test::stop_counting_allocations();
  delete v;
  EXPECT_GE(control, 1u);
}
