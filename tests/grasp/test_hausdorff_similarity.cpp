// Hausdorff distances (eq. 14) against brute force on random sets, the offset search, and
// the similarity TtoH (eqs. 9-10) from frames and from point pairs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <random>

#include "support/source_path.h"
#include "grasp/frames.h"
#include "grasp/hausdorff.h"
#include "grasp/similarity.h"
#include "mca/config.h"
#include "mca/error.h"

using namespace mca::grasp;
namespace fs = std::filesystem;

namespace {
std::vector<cv::Point2d> random_set(std::mt19937& rng, size_t n, double spread) {
  std::uniform_real_distribution<double> u(-spread, spread);
  std::vector<cv::Point2d> p;
  for (size_t i = 0; i < n; ++i) p.emplace_back(u(rng), u(rng));
  return p;
}
double brute_directed(const std::vector<cv::Point2d>& S, const std::vector<cv::Point2d>& V) {
  double worst = 0;
  for (auto& s : S) {
    double best = 1e300;
    for (auto& v : V) best = std::min(best, std::hypot(s.x - v.x, s.y - v.y));
    worst = std::max(worst, best);
  }
  return worst;
}
double brute_partial(const std::vector<cv::Point2d>& S, const std::vector<cv::Point2d>& V, double f) {
  std::vector<double> d;
  for (auto& s : S) {
    double best = 1e300;
    for (auto& v : V) best = std::min(best, std::hypot(s.x - v.x, s.y - v.y));
    d.push_back(best);
  }
  std::sort(d.begin(), d.end());
  size_t k = std::max<size_t>(1, size_t(std::ceil(f * double(S.size()))));
  return d[k - 1];
}
}  // namespace

TEST(Hausdorff, ExactAgainstBruteForceOnRandomSets) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 200; ++trial) {
    auto S = random_set(rng, 1 + rng() % 60, 10), V = random_set(rng, 1 + rng() % 60, 12);
    double h = directed_hausdorff(S.data(), S.size(), V.data(), V.size());
    EXPECT_NEAR(h, brute_directed(S, V), 1e-12);
    double H = hausdorff(S.data(), S.size(), V.data(), V.size());
    EXPECT_NEAR(H, std::max(brute_directed(S, V), brute_directed(V, S)), 1e-12);
    std::vector<double> scratch(S.size());
    for (double f : {0.5, 0.8, 1.0}) {
      double p = partial_directed_hausdorff(S.data(), S.size(), V.data(), V.size(), f, scratch.data());
      EXPECT_NEAR(p, brute_partial(S, V, f), 1e-12);
      EXPECT_LE(p, h + 1e-12) << "partial never exceeds the full distance";
    }
  }
}

TEST(Hausdorff, TheSearchInPiecesGivesTheWholeSearchsResult) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    auto S = random_set(rng, 1 + rng() % 80, 6), V = random_set(rng, 1 + rng() % 40, 8);
    const HausdorffMetric metric = trial % 2 ? HausdorffMetric::kMean : HausdorffMetric::kMax;
    const OffsetMatch whole = search_offset(S.data(), S.size(), V.data(), V.size(), 3, 1.0, metric);
    OffsetSearch search;
    search.begin(S.data(), S.size(), V.data(), V.size(), 3, 1.0, metric);
    const double per_offset = search.pairs_per_offset();
    EXPECT_EQ(per_offset, 2.0 * double(S.size() * V.size()));
    const double budget = trial % 3 == 0 ? 1.0 : per_offset * double(1 + rng() % 10);  // 1: one offset a piece
    int pieces = 0;
    while (!search.done()) {
      const double spent = search.advance(budget);
      EXPECT_GE(spent, per_offset) << "at least one offset a piece";
      EXPECT_LE(spent, std::max(budget, per_offset)) << "within the budget";
      ASSERT_LT(++pieces, 200);
    }
    EXPECT_GE(pieces, int(97 * per_offset / std::max(budget, per_offset)) - 1);  // 49 + 24 + 24 offsets
    EXPECT_EQ(search.result().offset, whole.offset) << "trial " << trial;
    EXPECT_EQ(search.result().distance, whole.distance) << "trial " << trial;
    EXPECT_EQ(search.result().at_border, whole.at_border) << "trial " << trial;
  }
}

TEST(Hausdorff, PropertiesAndOffsets) {
  std::vector<cv::Point2d> S = {{0, 0}, {1, 0}, {2, 0}}, V = {{0, 0}, {1, 0}, {2, 0}, {10, 0}};
  EXPECT_EQ(directed_hausdorff(S.data(), 3, V.data(), 4), 0.0) << "S inside V";
  EXPECT_EQ(directed_hausdorff(V.data(), 4, S.data(), 3), 8.0);
  EXPECT_EQ(hausdorff(S.data(), 3, V.data(), 4), 8.0);
  // an offset of S is found by the window search, also in sub-pixel steps
  std::vector<cv::Point2d> A, B;
  for (int i = 0; i < 20; ++i) {
    A.emplace_back(i * 0.7, std::sin(i * 0.5) * 3);
    B.emplace_back(i * 0.7 + 1.75, std::sin(i * 0.5) * 3 - 2.25);
  }
  OffsetMatch m = search_offset(A.data(), A.size(), B.data(), B.size(), 3, 1.0);
  EXPECT_NEAR(m.offset.x, 1.75, 1e-9);
  EXPECT_NEAR(m.offset.y, -2.25, 1e-9);
  EXPECT_NEAR(m.distance, 0.0, 1e-9);
  EXPECT_FALSE(m.at_border);
  // beyond the 7 x 7 window: the best offset lies on the border, and says so
  for (auto& b : B) b.x += 5;
  OffsetMatch far = search_offset(A.data(), A.size(), B.data(), B.size(), 3, 1.0);
  EXPECT_TRUE(far.at_border);
  EXPECT_GT(far.distance, 0.5);
  EXPECT_EQ(hausdorff(S.data(), 0, V.data(), 4), directed_hausdorff(V.data(), 4, S.data(), 0));
}

TEST(Similarity, EstimatedFromPointPairs) {
  Similarity2 truth;
  truth.s = 1.37;
  truth.alpha = 0.6;
  truth.tx = 212.5;
  truth.ty = -31.0;
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<cv::Point2d> from, to;
  for (int i = 0; i < 30; ++i) {
    cv::Point2d p(double(i % 6) * 3.8, double(i / 6) * 3.8);
    from.push_back(p);
    cv::Point2d q = truth.apply(p);
    to.emplace_back(q.x + noise(rng), q.y + noise(rng));
  }
  Similarity2 e = estimate_similarity(from, to);
  EXPECT_NEAR(e.s, truth.s, 1e-3);
  EXPECT_NEAR(e.alpha, truth.alpha, 1e-3);
  EXPECT_NEAR(e.tx, truth.tx, 0.05);
  EXPECT_NEAR(e.ty, truth.ty, 0.05);
  cv::Point2d p(3, 4);
  cv::Point2d back = e.inverse().apply(e.apply(p));
  EXPECT_NEAR(back.x, 3, 1e-9);
  EXPECT_NEAR(back.y, 4, 1e-9);
  cv::Matx33d M = e.matrix();
  EXPECT_NEAR(M(0, 0), e.s * std::cos(e.alpha), 1e-12);
  EXPECT_NEAR(M(1, 0), e.s * std::sin(e.alpha), 1e-12);
  EXPECT_THROW(estimate_similarity({{1, 1}, {1, 1}}, {{0, 0}, {2, 2}}), std::invalid_argument);
}

TEST(Similarity, CalibratedCaseFromTheFrames) {
  // a pad facing the camera squarely at 0.5 m: 1 mm is f * 1e-3 / 0.5 px, no rotation
  cv::Matx33d K(800, 0, 320, 0, 800, 240, 0, 0, 1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.01, -0.02, 0.5);
  Similarity2 s = tactile_to_image(T, K);
  EXPECT_NEAR(s.s, 800 * 1e-3 / 0.5, 1e-3);
  EXPECT_NEAR(s.alpha, 0.0, 1e-6);
  EXPECT_NEAR(s.tx, 320 + 800 * 0.01 / 0.5, 1e-6);
  EXPECT_NEAR(s.ty, 240 - 800 * 0.02 / 0.5, 1e-6);
  // rotated by 30 degrees about the viewing axis
  T.linear() = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(tactile_to_image(T, K).alpha, M_PI / 6, 1e-6);
  // the project's frames file gives the pads only: the head pose comes from the scene (world)
  Frames f = Frames::load(mca::test::source_path("config/frames/grasp_frames.yaml"));
  EXPECT_FALSE(f.has_head);
  // a head 55 degrees above the table: the table normal seen from the head points up and back
  const fs::path head = fs::temp_directory_path() / ("mca_frames_" + std::to_string(getpid()) + ".yaml");
  std::ofstream(head) << "wcs_hcs:\n  translation: [0.0, -0.401503, 0.573413]\n"
                         "  rotation: [1.0, 0.0, 0.0, 0.0, -0.819152, 0.573576, 0.0, -0.573576, -0.819152]\n";
  Frames fh = Frames::load(head.string());
  fs::remove(head);
  EXPECT_TRUE(fh.has_head);
  EXPECT_EQ(fh.head_where.line, 1);
  Eigen::Vector3d n = fh.table_normal_in_head();
  EXPECT_NEAR(n.norm(), 1.0, 1e-5);
  EXPECT_NEAR(n.y(), -std::cos(55 * M_PI / 180), 1e-5);
  EXPECT_NEAR(n.z(), -std::sin(55 * M_PI / 180), 1e-5);
  EXPECT_NEAR(f.gcs_tcs[0].linear().determinant(), 1.0, 1e-9);
  EXPECT_THROW(Frames::load("/nonexistent/frames.yaml"), mca::ConfigError);
}
