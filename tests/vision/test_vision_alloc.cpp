// After the first frames, the vision loop (synthetic head, features on both images, grasp
// planning, stereo matching) allocates nothing per cycle on its thread. (OpenCV may run
// cv::threshold on its own worker threads; those are not the loop's and are not counted.)
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "support/source_path.h"
#include "mca/config.h"
#include "support/alloc_counter.h"

using namespace mca;

TEST(VisionAllocation, SteadyStateCyclesAllocateNothing) {
  for (const char* mode : {"contour", "window"}) {
    LoadOptions o;
    o.sets = {"vision.matcher.mode=" + std::string(mode), "vision.overlay.every_n=0"};
    auto part = load_part(mca::test::source_path("config/stereo_grasp.yaml"), o);
    part->use_sim_clock(true);
    part->start();
    part->run_for(std::chrono::milliseconds(330));  // warm-up: buffers reach their sizes
    test::start_counting_allocations();
    part->run_for(std::chrono::seconds(2));  // 61 cycles, on this thread (simulated clock)
    uint64_t during = test::stop_counting_allocations();
    part->stop();
    EXPECT_EQ(during, 0u) << mode << " mode: heap allocations in 61 vision cycles";
    EXPECT_EQ(part->get("vision.matcher").so()[0], 2.0) << mode;
  }
}
