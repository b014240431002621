// Wake-up latency of a 1 kHz framework loop over 10 s against a bare clock_nanosleep
// loop over 10 s, in the same run (--seconds N to change the length).
#include <sys/prctl.h>
#include <time.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "mca/part.h"
#include "mca/stats.h"

using namespace mca;

namespace {

class Tick : public Module {
 public:
  Tick() { declare(VectorKind::kSO, {{"n", "", 0, ""}}); }
  void sense() override { so().set(0, double(cycle())); }
};

LatencyHistogram bare_loop(Duration period, Duration length) {
  LatencyHistogram h;
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);  // as the framework's loop threads do
  TimePoint next = monotonic_now() + period;
  const TimePoint end = next + length;
  while (next < end) {
    timespec ts{time_t(next.count() / 1000000000LL), long(next.count() % 1000000000LL)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    h.record((monotonic_now() - next).count());
    next += period;
  }
  return h;
}

void row(const char* name, const LatencyHistogram& h) {
  std::printf("%-26s %10llu %10.1f %10.1f %10.1f %10.1f\n", name, (unsigned long long)h.count(), h.quantile(0.5) / 1e3,
              h.quantile(0.99) / 1e3, h.quantile(0.999) / 1e3, double(h.max()) / 1e3);
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 10;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) seconds = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--help") == 0) {
      std::printf("Usage: bench_loop_latency [--seconds N]\nWake-up latency of a 1 kHz loop: framework vs bare clock_nanosleep.\n");
      return 0;
    }
  }
  const Duration period = std::chrono::milliseconds(1);
  const Duration length = Duration(int64_t(seconds * 1e9));
  std::printf("1 kHz loops, %.0f s each; latency = wake-up time - scheduled time\n", seconds);
  std::fprintf(stderr, "running the bare clock_nanosleep loop ...\n");
  LatencyHistogram bare = bare_loop(period, length);
  std::fprintf(stderr, "running the framework loop ...\n");
  Part part("latency");
  part.add_loop("l", LoopConfig{period});
  part.add_group("g", "l").add<Tick>("tick");
  part.start();
  part.run_for(length);
  part.stop();
  const LoopStats& s = part.loop("l")->stats();
  std::printf("%-26s %10s %10s %10s %10s %10s\n", "loop", "cycles", "p50 us", "p99 us", "p99.9 us", "max us");
  row("bare clock_nanosleep", bare);
  row("mcakit Loop", s.wakeup);
  double ratio = double(s.wakeup.quantile(0.99)) / double(bare.quantile(0.99));
  std::printf("p99 ratio (mcakit / bare): %.3fx (target <= 1.20x: %s); overruns %llu\n", ratio,
              ratio <= 1.2 ? "ok" : "MISSED", (unsigned long long)s.overruns);
  return 0;
}
