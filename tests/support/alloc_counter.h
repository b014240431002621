// Counting heap allocations in a test binary that links support/alloc_counter.cpp (it replaces
// the global operator new): only allocations made on the calling thread between start and stop
// are counted, so helper threads of libraries (OpenCV's workers, say) do not disturb the count.
#pragma once
#include <cstdint>

namespace mca::test {

void start_counting_allocations();
uint64_t stop_counting_allocations();  // allocations since start, on this thread

}  // namespace mca::test
