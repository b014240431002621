// Wake-up latency of a 1 kHz framework loop against a bare clock_nanosleep loop, 10 s each
// in 1 s rounds of the same run (--seconds N to change the length), the order of the two
// alternating from round to round. The p99 ratio is the median of the per-round ratios
// (paired_ratio.h), with the totals over all rounds beside it.
#include <sys/prctl.h>
#include <time.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "mca/part.h"
#include "mca/stats.h"
#include "paired_ratio.h"

using namespace mca;

namespace {

class Tick : public Module {
 public:
  Tick() { declare(VectorKind::kSO, {{"n", "", 0, ""}}); }
  void sense() override { so().set(0, double(cycle())); }
};

void bare_loop(Duration period, Duration length, LatencyHistogram& h) {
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
  std::printf("1 kHz loops, %.0f s each, in 1 s rounds that alternate (both see the same machine);\n"
              "latency = wake-up time - scheduled time\n", seconds);
  LatencyHistogram bare, framework;
  uint64_t overruns = 0;
  const int rounds = std::max(1, int(seconds + 0.5));
  bench::PairedLine p50("wake-up p50, mcakit Loop / bare", "us", std::nullopt);
  bench::PairedLine p99("wake-up p99, mcakit Loop / bare", "us", 1.20);
  for (int r = 0; r < rounds; ++r) {
    std::fprintf(stderr, "round %d/%d\n", r + 1, rounds);
    LatencyHistogram bare_round;
    LatencyHistogram framework_round;
    auto run_framework = [&] {
      Part part("latency");
      part.add_loop("l", LoopConfig{period});
      part.add_group("g", "l").add<Tick>("tick");
      part.start();
      part.run_for(std::chrono::seconds(1));
      part.stop();
      framework_round.merge(part.loop("l")->stats().wakeup);
      overruns += part.loop("l")->stats().overruns;
    };
    if (r % 2 == 0) {
      bare_loop(period, std::chrono::seconds(1), bare_round);
      run_framework();
    } else {
      run_framework();
      bare_loop(period, std::chrono::seconds(1), bare_round);
    }
    bare.merge(bare_round);
    framework.merge(framework_round);
    p50.add(framework_round.quantile(0.5) / 1e3, bare_round.quantile(0.5) / 1e3);
    p99.add(framework_round.quantile(0.99) / 1e3, bare_round.quantile(0.99) / 1e3);
  }
  std::printf("%-26s %10s %10s %10s %10s %10s\n", "loop", "cycles", "p50 us", "p99 us", "p99.9 us", "max us");
  row("bare clock_nanosleep", bare);
  row("mcakit Loop", framework);
  std::printf("overruns of the mcakit loop: %llu\n", (unsigned long long)overruns);
  return bench::print_paired({p50, p99}) == 0 ? 0 : 1;
}
