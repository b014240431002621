// After the first frames, the vision loop (synthetic head, features on both images, grasp
// planning, stereo matching) allocates nothing per cycle on its thread. (OpenCV may run
// cv::threshold on its own worker threads; those are not the loop's and are not counted.)
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "mca/config.h"

namespace {
std::atomic<uint64_t> g_allocs{0};
thread_local bool t_count = false;
}  // namespace
void* operator new(std::size_t n) {
  if (t_count) g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace mca;

TEST(VisionAllocation, SteadyStateCyclesAllocateNothing) {
  for (const char* mode : {"contour", "window"}) {
    LoadOptions o;
    o.sets = {"vision.matcher.mode=" + std::string(mode), "vision.overlay.every_n=0"};
    auto part = load_part(resolve_data_path("config/stereo_grasp.yaml"), o);
    part->use_sim_clock(true);
    part->start();
    part->run_for(std::chrono::milliseconds(330));  // warm-up: buffers reach their sizes
    uint64_t before = g_allocs.load();
    t_count = true;
    part->run_for(std::chrono::seconds(2));  // 61 cycles, on this thread (simulated clock)
    t_count = false;
    uint64_t during = g_allocs.load() - before;
    part->stop();
    EXPECT_EQ(during, 0u) << mode << " mode: heap allocations in 61 vision cycles";
    EXPECT_EQ(part->get("vision.matcher").so()[0], 2.0) << mode;
  }
}
