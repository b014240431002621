// Runs the registered Google Benchmarks, then prints each measurement as a ratio to the
// floor measured in the same run (the median of per-repetition pairs and its spread), with
// the target it is held to, judged as judgement.h says; the run exits 1 when a target is
// missed or a targeted line's spread is too wide to judge.
#pragma once
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "judgement.h"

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
  std::map<std::string, double> ns;                // median (or the single run), adjusted real time per iteration, ns
  std::map<std::string, std::vector<double>> reps;  // every repetition in the order it ran, ns
  void ReportRuns(const std::vector<Run>& runs) override {
    std::vector<Run> shown;  // the console shows the aggregates (every run when there are none)
    for (const auto& r : runs) {
      double mult = r.time_unit == benchmark::kNanosecond    ? 1.0
                    : r.time_unit == benchmark::kMicrosecond ? 1e3
                    : r.time_unit == benchmark::kMillisecond ? 1e6
                                                             : 1e9;
      const double t = r.GetAdjustedRealTime() * mult;
      if (r.run_type == Run::RT_Aggregate) {
        shown.push_back(r);
        if (r.aggregate_name == "median") ns[r.run_name.str()] = t;
        continue;
      }
      reps[r.benchmark_name()].push_back(t);
      if (!ns.count(r.benchmark_name())) ns[r.benchmark_name()] = t;
    }
    bool aggregates = !shown.empty();
    ConsoleReporter::ReportRuns(aggregates ? shown : runs);
  }
};

// Defaults to 7 repetitions in random interleaving, so that the k-th repetition of a
// measurement and the k-th of its floor ran close together and saw the same noise of the
// machine; each ratio line is the median of the 7 per-pair ratios, with their min-max spread.
// --benchmark_repetitions on the command line replaces the default.
inline int run_with_ratios(int argc, char** argv, const std::vector<Ratio>& ratios) {
  std::vector<char*> args(argv, argv + argc);
  static char reps[] = "--benchmark_repetitions=7";
  static char interleave[] = "--benchmark_enable_random_interleaving=true";  // floors share the noise
  bool user_reps = false;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]).rfind("--benchmark_repetitions", 0) == 0) user_reps = true;
  if (!user_reps) {
    args.insert(args.begin() + 1, interleave);
    args.insert(args.begin() + 1, reps);
  }
  argc = int(args.size());
  argv = args.data();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  CollectingReporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  std::printf("\n(ratio: median of the per-repetition pairs, with their min-max; values: medians)\n%-44s %12s %12s %8s %17s %8s  %s\n",
              "measurement", "value (ns)", "floor (ns)", "ratio", "min-max", "target", "");
  int missed = 0, too_wide = 0;
  for (const auto& r : ratios) {
    auto s = rep.ns.find(r.subject), f = rep.ns.find(r.floor);
    if (s == rep.ns.end() || (r.floor_constant_ns <= 0 && f == rep.ns.end())) continue;  // filtered out
    double sv = s->second / r.divide_subject;
    double fv = r.floor_constant_ns > 0 ? r.floor_constant_ns : f->second / r.divide_floor;
    // pairs: the k-th repetition of the subject with the k-th of its floor
    std::vector<double> pair_ratios;
    const std::vector<double>& sr = rep.reps[r.subject];
    const std::vector<double>* fr = r.floor_constant_ns > 0 ? nullptr : &rep.reps[r.floor];
    for (size_t k = 0; k < sr.size() && (!fr || k < fr->size()); ++k)
      pair_ratios.push_back((sr[k] / r.divide_subject) / (fr ? (*fr)[k] / r.divide_floor : r.floor_constant_ns));
    double ratio = pair_ratios.size() >= 2 ? median_of(pair_ratios) : sv / fv;
    char spread[48] = "-";
    if (pair_ratios.size() >= 2)
      std::snprintf(spread, sizeof spread, "%.3f-%.3fx (%zu)", *std::min_element(pair_ratios.begin(), pair_ratios.end()),
                    *std::max_element(pair_ratios.begin(), pair_ratios.end()), pair_ratios.size());
    // a single repetition (--benchmark_repetitions=1) is judged as too few rounds
    const Judgement j = judge(pair_ratios.size() >= 2 ? pair_ratios : std::vector<double>{ratio},
                              r.target > 0 ? std::optional<double>(r.target) : std::nullopt);
    if (j.verdict == Verdict::kSpreadTooWide) ++too_wide;
    else if (!j.passed()) ++missed;
    char target[32] = "-";
    if (r.target > 0) std::snprintf(target, sizeof target, "%.2fx", r.target);
    std::printf("%-44s %12.2f %12.2f %7.3fx %17s %8s  %s\n", r.label.c_str(), sv, fv, ratio, spread, target,
                verdict_column(j, true).c_str());
  }
  std::printf("%d of the targeted ratios missed, %d too wide to judge\n", missed, too_wide);
  benchmark::Shutdown();
  return missed + too_wide == 0 ? 0 : 1;
}

}  // namespace mca::bench
