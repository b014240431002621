#include "support/alloc_counter.h"

#include <execinfo.h>
#include <unistd.h>

#include <cstdlib>
#include <new>

namespace {
thread_local bool t_counting = false;
thread_local uint64_t t_count = 0;
// MCA_ALLOC_TRACE=1: the stack of the first few counted allocations of each thread on stderr
// (backtrace_symbols_fd does not allocate; backtrace() is warmed up before counting starts).
const bool kTrace = std::getenv("MCA_ALLOC_TRACE") != nullptr;
constexpr uint64_t kTraced = 5;

void counted() {
  if (!t_counting) return;
  ++t_count;
  if (kTrace && t_count <= kTraced) {
    t_counting = false;  // whatever the trace does is not counted, nor traced again
    void* frames[48];
    const int n = backtrace(frames, 48);
    static const char kHead[] = "alloc_counter: a counted allocation on this thread:\n";
    (void)!write(2, kHead, sizeof kHead - 1);
    backtrace_symbols_fd(frames, n, 2);
    t_counting = true;
  }
}
}  // namespace

namespace mca::test {
void start_counting_allocations() {
  if (kTrace) {
    void* warm[2];
    backtrace(warm, 2);
  }
  t_count = 0;
  t_counting = true;
}
uint64_t stop_counting_allocations() {
  t_counting = false;
  return t_count;
}
}  // namespace mca::test

void* operator new(std::size_t n) {
  counted();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  counted();
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
