// Ratio lines for the benchmarks that are not Google Benchmarks (latency histograms, two
// processes, a server and its clients). Such a benchmark measures in rounds: each round
// measures the subject and then its floor (or the other way round) close together, so both
// see the same noise of the machine. A line is the median of the per-round ratios (or
// differences) with their min-max spread, in the same table form as ratio_report.h, and a
// target is judged as judgement.h says: on the median when its confidence interval is narrow
// enough, else "spread too wide to judge". At least 7 rounds make a line; fewer are printed
// as "too few rounds" and count as a missed target, so a shortened run cannot pass silently.
#pragma once

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "judgement.h"

namespace mca::bench {

class PairedLine {
 public:
  enum class Compare {
    kRatio,       // subject / floor <= target
    kDifference,  // subject - floor <= target (same unit as the values)
  };

  // target: the bound on the median ratio (or difference); std::nullopt = report only.
  PairedLine(std::string label, std::string unit, std::optional<double> target, Compare compare = Compare::kRatio)
      : label_(std::move(label)), unit_(std::move(unit)), target_(target), compare_(compare) {}

  // One round: the subject's and the floor's figure (e.g. a p99 in us).
  void add(double subject, double floor) { pairs_.emplace_back(subject, floor); }
  size_t rounds() const { return pairs_.size(); }

  // The per-round ratios (or differences), in round order.
  std::vector<double> per_round() const {
    std::vector<double> out;
    for (const auto& [s, f] : pairs_)
      out.push_back(compare_ == Compare::kRatio ? (f > 0 ? s / f : (s > 0 ? 1e9 : 1.0)) : s - f);
    return out;
  }
  double median_value() const { return median(column(true)); }
  double median_floor() const { return median(column(false)); }
  double median_compared() const { return median(per_round()); }
  bool judged() const { return target_.has_value(); }
  Judgement judgement() const { return judge(per_round(), target_, compare_ == Compare::kRatio); }
  // A line with a target holds when it has enough rounds and its target is met (judgement.h).
  bool holds() const { return judgement().passed(); }

  void print() const {
    const std::vector<double> v = per_round();
    const bool diff = compare_ == Compare::kDifference;
    char spread[64] = "-", target[32] = "-", compared[32] = "-";
    if (!v.empty()) {
      auto [lo, hi] = std::minmax_element(v.begin(), v.end());
      std::snprintf(spread, sizeof spread, diff ? "%+.1f..%+.1f (%zu)" : "%.3f-%.3fx (%zu)", *lo, *hi, v.size());
      std::snprintf(compared, sizeof compared, diff ? "%+.2f" : "%.3fx", median_compared());
    }
    if (judged()) std::snprintf(target, sizeof target, diff ? "%+.2f" : "%.2fx", *target_);
    const std::string verdict = verdict_column(judgement(), !diff);
    std::printf("%-46s %10.2f %10.2f %-4s %9s %22s %8s  %s\n", label_.c_str(), median_value(), median_floor(),
                unit_.c_str(), compared, spread, target, verdict.c_str());
  }

  static void print_header(const char* compared_title = "ratio") {
    std::printf("\n(per line: the median of the per-round pairs, with their min-max; values: medians)\n");
    std::printf("%-46s %10s %10s %-4s %9s %22s %8s\n", "measurement", "value", "floor", "unit", compared_title,
                "min-max (rounds)", "target");
  }

 private:
  std::vector<double> column(bool subject) const {
    std::vector<double> c;
    for (const auto& p : pairs_) c.push_back(subject ? p.first : p.second);
    return c;
  }
  static double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }

  std::string label_, unit_;
  std::optional<double> target_;
  Compare compare_;
  std::vector<std::pair<double, double>> pairs_;
};

// Prints every line under one header, then the count of missed targets and of lines too
// wide to judge; returns how many targeted lines did not pass (either).
inline int print_paired(const std::vector<PairedLine>& lines, const char* compared_title = "ratio") {
  PairedLine::print_header(compared_title);
  int missed = 0, too_wide = 0;
  for (const auto& l : lines) {
    l.print();
    const Verdict v = l.judgement().verdict;
    if (v == Verdict::kSpreadTooWide) ++too_wide;
    else if (!l.holds()) ++missed;
  }
  std::printf("%d of the targeted lines missed, %d too wide to judge\n", missed, too_wide);
  return missed + too_wide;
}

}  // namespace mca::bench
