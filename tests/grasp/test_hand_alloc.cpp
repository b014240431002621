// The hand loop (simulated gripper, tactile features, tactile-visual matching, controller)
// allocates nothing per cycle after warm-up, also while it corrects and measures.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "support/source_path.h"
#include "mca/config.h"
#include "support/alloc_counter.h"

using namespace mca;

TEST(HandAllocation, HandLoopCyclesAllocateNothing) {
  LoadOptions o;
  o.sets = {"hand.heatmap.every_n=0", "vision.overlay.every_n=0"};
  auto part = load_part(mca::test::source_path("config/grasp_part.yaml"), o);
  part->use_sim_clock(true);
  part->start();
  part->run_for(std::chrono::milliseconds(200));  // vision warm-up, first plan
  Loop& hand = *part->loop("hand");
  // run the hand loop alone through approach, measurement, corrections and hold
  test::start_counting_allocations();
  TimePoint t = part->sim_now();
  for (int k = 0; k < 600; ++k) hand.run_cycle(t + std::chrono::milliseconds(5 * k));
  EXPECT_EQ(test::stop_counting_allocations(), 0u) << "allocations in 600 hand cycles";
  const Module& c = part->get("hand.controller");
  EXPECT_EQ(c.so()[0], 5.0) << "the cycles did the whole grasp (hold)";
  EXPECT_GE(c.so()[2], 1.0) << "including corrections";
  part->stop();
}
