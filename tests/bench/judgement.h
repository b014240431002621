// How a benchmark line is judged against its target from its per-round (or per-repetition)
// ratios or differences. The median decides only when the measurement is precise enough:
// a distribution-free confidence interval of the median (order statistics, at least 90 %)
// that lies wholly within or wholly beyond the target decides on its own; one that holds the
// target and is wider than the target's margin (1.10x: 0.10; +5 us: 5 us) cannot tell a met
// target from a missed one, and the line says "spread too wide to judge" instead (lengthen
// its rounds). Fewer than kMinRounds rounds are never judged. No timing here: the benchmarks
// feed it, tests/bench/test_judgement.cpp feeds it synthetic samples.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace mca::bench {

inline constexpr size_t kMinRounds = 7;

enum class Verdict {
  kReportOnly,     // no target
  kMet,
  kMissed,
  kTooFewRounds,   // counts as missed: a shortened run cannot pass silently
  kSpreadTooWide,  // neither met nor missed; counts as not passed
};

struct Judgement {
  Verdict verdict = Verdict::kReportOnly;
  double median = 0;
  double low = 0, high = 0;  // the median's confidence interval
  double margin = 0;         // how far the target lies from "no effect" (1x, or a difference of 0)
  bool passed() const { return verdict == Verdict::kReportOnly || verdict == Verdict::kMet; }
};

inline const char* verdict_text(Verdict v) {
  switch (v) {
    case Verdict::kReportOnly: return "";
    case Verdict::kMet: return "ok";
    case Verdict::kMissed: return "MISSED";
    case Verdict::kTooFewRounds: return "MISSED (too few rounds)";
    case Verdict::kSpreadTooWide: return "spread too wide to judge";
  }
  return "";
}

// The verdict as the last column of a line; a line too wide to judge says why.
inline std::string verdict_column(const Judgement& j, bool ratio) {
  if (j.verdict != Verdict::kSpreadTooWide) return verdict_text(j.verdict);
  char why[160];
  std::snprintf(why, sizeof why, ratio ? " (the median's 90%% interval %.3f-%.3fx is wider than the target's margin %.3f)"
                                       : " (the median's 90%% interval %+.2f..%+.2f is wider than the target's margin %.2f)",
                j.low, j.high, j.margin);
  return verdict_text(j.verdict) + std::string(why);
}

inline double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The 1-based rank k of the interval [x(k), x(n+1-k)] around the median of n samples: the
// largest k whose coverage 1 - 2 P(Binomial(n, 1/2) < k) is at least 90 %.
inline size_t median_interval_rank(size_t n) {
  auto p_equal = [n](size_t i) {  // P(B = i), in logs: no underflow for any n that matters
    return std::exp(std::lgamma(double(n) + 1) - std::lgamma(double(i) + 1) - std::lgamma(double(n - i) + 1) -
                    double(n) * std::log(2.0));
  };
  size_t k = 1;
  double below = p_equal(0);  // P(B <= k - 1)
  while (k < (n + 1) / 2 && 1 - 2 * (below + p_equal(k)) >= 0.90) {
    below += p_equal(k);
    ++k;
  }
  return k;
}

// ratio: whether the values are ratios (no effect at 1) or differences (no effect at 0).
inline Judgement judge(const std::vector<double>& per_round, std::optional<double> target, bool ratio = true) {
  Judgement j;
  if (per_round.empty()) {
    j.verdict = target ? Verdict::kTooFewRounds : Verdict::kReportOnly;
    return j;
  }
  std::vector<double> v = per_round;
  std::sort(v.begin(), v.end());
  j.median = median_of(v);
  const size_t k = median_interval_rank(v.size());
  j.low = v[k - 1];
  j.high = v[v.size() - k];
  if (!target) return j;
  j.margin = std::fabs(*target - (ratio ? 1.0 : 0.0));
  if (v.size() < kMinRounds) {
    j.verdict = Verdict::kTooFewRounds;
  } else if (j.high <= *target) {
    j.verdict = Verdict::kMet;
  } else if (j.low > *target) {
    j.verdict = Verdict::kMissed;
  } else if (j.high - j.low > j.margin) {
    j.verdict = Verdict::kSpreadTooWide;
  } else {
    j.verdict = j.median <= *target ? Verdict::kMet : Verdict::kMissed;
  }
  return j;
}

}  // namespace mca::bench
