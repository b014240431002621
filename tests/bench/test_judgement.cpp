// The benchmarks' judgement (judgement.h, paired_ratio.h) on synthetic samples: a line is met
// or missed only when its median's interval allows it, else it is too wide to judge. No timing.
#include <gtest/gtest.h>

#include "bench/judgement.h"
#include "bench/paired_ratio.h"

namespace {

using mca::bench::judge;
using mca::bench::median_interval_rank;
using mca::bench::Verdict;

TEST(BenchJudgement, MedianIntervalRanksHaveNinetyPercentCoverage) {
  // 7 samples: [x(2), x(6)] covers 1 - 2 * 8/128 = 87.5 % < 90 %, so min-max (98.4 %)
  EXPECT_EQ(median_interval_rank(7), 1u);
  // 8 samples: [x(2), x(7)] covers 1 - 2 * 9/256 = 93.0 %; [x(3), x(6)] 1 - 2 * 37/256 = 71 %
  EXPECT_EQ(median_interval_rank(8), 2u);
  // 20 samples: P(B <= 5) = 0.0207 (95.9 %), P(B <= 6) = 0.0577 (88.5 %)
  EXPECT_EQ(median_interval_rank(20), 6u);
  EXPECT_EQ(median_interval_rank(1), 1u);
  // many samples: the interval narrows around the median, never to a point (normal: n/2 - 0.82 sqrt(n))
  const size_t k = median_interval_rank(2000);
  EXPECT_GT(k, 950u);
  EXPECT_LT(k, 1000u);
}

TEST(BenchJudgement, ANarrowSpreadIsJudgedOnTheMedian) {
  // all within 1.02-1.08 for a 1.10x target: met
  auto met = judge({1.02, 1.05, 1.04, 1.08, 1.03, 1.06, 1.05}, 1.10);
  EXPECT_EQ(met.verdict, Verdict::kMet);
  EXPECT_DOUBLE_EQ(met.median, 1.05);
  EXPECT_DOUBLE_EQ(met.low, 1.02);
  EXPECT_DOUBLE_EQ(met.high, 1.08);
  EXPECT_TRUE(met.passed());
  // all above the target: missed
  auto missed = judge({1.12, 1.15, 1.14, 1.18, 1.13, 1.16, 1.15}, 1.10);
  EXPECT_EQ(missed.verdict, Verdict::kMissed);
  EXPECT_FALSE(missed.passed());
  // the interval holds the target but is narrower than the margin (0.06 < 0.10): the median decides
  EXPECT_EQ(judge({1.07, 1.09, 1.08, 1.13, 1.08, 1.09, 1.10}, 1.10).verdict, Verdict::kMet);
  EXPECT_EQ(judge({1.08, 1.11, 1.12, 1.13, 1.11, 1.12, 1.10}, 1.10).verdict, Verdict::kMissed);
}

TEST(BenchJudgement, AWideSpreadAroundTheTargetIsNotJudged) {
  // the recorder's wake-up line of a noisy run: median 1.224x, min-max 0.854-39.891x
  auto j = judge({0.854, 1.224, 1.05, 39.891, 1.3, 0.97, 2.4}, 1.10);
  EXPECT_EQ(j.verdict, Verdict::kSpreadTooWide);
  EXPECT_FALSE(j.passed());
  EXPECT_NEAR(j.margin, 0.10, 1e-12);
  EXPECT_NE(mca::bench::verdict_column(j, true).find("spread too wide to judge"), std::string::npos);
  // wide, but wholly beyond the target: a miss all the same; wholly within: met
  EXPECT_EQ(judge({1.5, 3.0, 9.0, 2.0, 1.2, 4.0, 2.5}, 1.10).verdict, Verdict::kMissed);
  EXPECT_EQ(judge({0.2, 0.9, 0.5, 1.0, 0.3, 0.95, 0.6}, 1.10).verdict, Verdict::kMet);
  // a median well within the target does not rescue an interval 0.15 wide across it
  EXPECT_EQ(judge({0.99, 1.00, 1.00, 1.14, 1.01, 1.00, 1.02}, 1.10).verdict, Verdict::kSpreadTooWide);
}

TEST(BenchJudgement, DifferencesUseTheTargetAsTheirMargin) {
  // target: subject - floor <= +5 us
  EXPECT_EQ(judge({1, 2, 3, 2, 1, 4, 2}, 5.0, false).verdict, Verdict::kMet);
  EXPECT_EQ(judge({6, 7, 8, 9, 6, 7, 7}, 5.0, false).verdict, Verdict::kMissed);
  auto wide = judge({-20, 1, 2, 30, 3, 2, 1}, 5.0, false);
  EXPECT_EQ(wide.verdict, Verdict::kSpreadTooWide);
  EXPECT_DOUBLE_EQ(wide.margin, 5.0);
}

TEST(BenchJudgement, TooFewRoundsAndNoTarget) {
  EXPECT_EQ(judge({1.0, 1.0, 1.0}, 1.10).verdict, Verdict::kTooFewRounds);
  EXPECT_FALSE(judge({1.0, 1.0, 1.0}, 1.10).passed());
  EXPECT_EQ(judge({}, 1.10).verdict, Verdict::kTooFewRounds);
  auto report = judge({5.0, 0.1, 40.0}, std::nullopt);
  EXPECT_EQ(report.verdict, Verdict::kReportOnly);
  EXPECT_TRUE(report.passed());
}

TEST(BenchJudgement, PairedLinesCountTooWideAsNotPassed) {
  mca::bench::PairedLine met("met", "us", 1.10), wide("wide", "us", 1.10), missed("missed", "us", 1.10);
  const double noisy[] = {0.854, 1.224, 1.05, 39.891, 1.3, 0.97, 2.4};
  for (int k = 0; k < 7; ++k) {
    met.add(105.0 + k % 3, 100.0);
    wide.add(100.0 * noisy[k], 100.0);
    missed.add(150.0 + k, 100.0);
  }
  EXPECT_EQ(met.judgement().verdict, Verdict::kMet);
  EXPECT_EQ(wide.judgement().verdict, Verdict::kSpreadTooWide);
  EXPECT_EQ(missed.judgement().verdict, Verdict::kMissed);
  testing::internal::CaptureStdout();
  const int not_passed = mca::bench::print_paired({met, wide, missed});
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_EQ(not_passed, 2);
  EXPECT_NE(out.find("1 of the targeted lines missed, 1 too wide to judge"), std::string::npos) << out;
  EXPECT_NE(out.find("spread too wide to judge"), std::string::npos) << out;
}

}  // namespace
