// Ratio lines for the benchmarks that are not Google Benchmarks (latency histograms, two
// processes, a server and its clients). Such a benchmark measures in rounds: each round
// measures the subject and then its floor (or the other way round) close together, so both
// see the same noise of the machine. A line is the median of the per-round ratios (or
// differences) with their min-max spread, in the same table form as ratio_report.h, and a
// target is judged on that median. At least 7 rounds make a line; fewer are printed as
// "too few rounds" and count as a missed target, so a shortened run cannot pass silently.
#pragma once

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace mca::bench {

inline constexpr size_t kMinRounds = 7;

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
  // A line with a target holds when it has enough rounds and its median is within the target.
  bool holds() const { return !judged() || (rounds() >= kMinRounds && median_compared() <= *target_); }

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
    const char* verdict = !judged() ? "" : rounds() < kMinRounds ? "MISSED (too few rounds)" : holds() ? "ok" : "MISSED";
    std::printf("%-46s %10.2f %10.2f %-4s %9s %22s %8s  %s\n", label_.c_str(), median_value(), median_floor(),
                unit_.c_str(), compared, spread, target, verdict);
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

// Prints every line under one header and the count of missed targets; returns that count.
inline int print_paired(const std::vector<PairedLine>& lines, const char* compared_title = "ratio") {
  PairedLine::print_header(compared_title);
  int missed = 0;
  for (const auto& l : lines) {
    l.print();
    if (!l.holds()) ++missed;
  }
  std::printf("%d of the targeted lines missed\n", missed);
  return missed;
}

}  // namespace mca::bench
