// Runs the registered Google Benchmarks, then prints each measurement as a ratio to the
// floor measured in the same run, with the target it is held to.
#pragma once
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace mca::bench {

struct Ratio {
  std::string label;
  std::string subject;  // benchmark name
  std::string floor;    // benchmark name of the floor
  double target;        // ratio subject/floor must stay at or below this; 0 = report only
  double divide_subject = 1.0;  // e.g. N modules: report per module
  double divide_floor = 1.0;
  double floor_constant_ns = 0;  // > 0: compare with this fixed time instead (e.g. a loop period)
};

class CollectingReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> ns;  // adjusted real time per iteration, in ns
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      // the median of the repetitions when there are several, else the single run
      bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      if (!median && r.run_type != Run::RT_Iteration) continue;
      if (!median && ns.count(r.benchmark_name())) continue;
      double t = r.GetAdjustedRealTime();
      double mult = r.time_unit == benchmark::kNanosecond    ? 1.0
                    : r.time_unit == benchmark::kMicrosecond ? 1e3
                    : r.time_unit == benchmark::kMillisecond ? 1e6
                                                             : 1e9;
      ns[median ? r.run_name.str() : r.benchmark_name()] = t * mult;
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

// Defaults to 5 repetitions in random interleaving (a measurement and its floor see the
// same noise of the machine), reporting medians; --benchmark_repetitions on the command line
// replaces these defaults.
inline int run_with_ratios(int argc, char** argv, const std::vector<Ratio>& ratios) {
  std::vector<char*> args(argv, argv + argc);
  static char reps[] = "--benchmark_repetitions=5";
  static char aggr[] = "--benchmark_report_aggregates_only=true";
  static char interleave[] = "--benchmark_enable_random_interleaving=true";  // floors share the noise
  bool user_reps = false;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]).rfind("--benchmark_repetitions", 0) == 0) user_reps = true;
  if (!user_reps) {
    args.insert(args.begin() + 1, interleave);
    args.insert(args.begin() + 1, aggr);
    args.insert(args.begin() + 1, reps);
  }
  argc = int(args.size());
  argv = args.data();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  CollectingReporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  std::printf("\n(medians of the repetitions)\n%-44s %14s %14s %8s %8s  %s\n", "measurement", "value (ns)", "floor (ns)", "ratio", "target", "");
  int missed = 0;
  for (const auto& r : ratios) {
    auto s = rep.ns.find(r.subject), f = rep.ns.find(r.floor);
    if (s == rep.ns.end() || (r.floor_constant_ns <= 0 && f == rep.ns.end())) continue;  // filtered out
    double sv = s->second / r.divide_subject;
    double fv = r.floor_constant_ns > 0 ? r.floor_constant_ns : f->second / r.divide_floor;
    double ratio = sv / fv;
    bool ok = r.target <= 0 || ratio <= r.target;
    if (!ok) ++missed;
    char target[32] = "-";
    if (r.target > 0) std::snprintf(target, sizeof target, "%.2fx", r.target);
    std::printf("%-44s %14.2f %14.2f %7.3fx %8s  %s\n", r.label.c_str(), sv, fv, ratio, target,
                r.target <= 0 ? "" : (ok ? "ok" : "MISSED"));
  }
  std::printf("%d of the targeted ratios missed\n", missed);
  benchmark::Shutdown();
  return 0;
}

}  // namespace mca::bench
