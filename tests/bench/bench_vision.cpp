// The whole visual pipeline per 640x480 stereo pair - features on both images, grasp
// planning, stereo matching of the grasp points, triangulation - single thread, against a
// floor from the same run: thresholding and findContours on both images. And window
// matching of 500 corners: the constrained search (cheirality, depth range, uniqueness,
// texture, left-right check over the same interval) against the search as it was before the constraints
// (legacy_window_matcher.h), in the same run.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "support/source_path.h"
#include "mca/config.h"
#include "legacy_window_matcher.h"
#include "ratio_report.h"
#include "sim/stereo_scene.h"
#include "vision/features.h"
#include "vision/grasp_planner.h"
#include "vision/stereo_matcher.h"

using namespace mca;
using namespace mca::vision;

namespace {

struct Pair {
  cv::Mat left, right;
  StereoRig rig;
  Pair() {
    sim::SceneSpec spec = sim::SceneSpec::load(mca::test::source_path("config/scenes/two_objects.yaml"));
    spec.supersampling = 2;
    sim::StereoScene scene(spec);
    scene.frame(left, right, 7);  // with the scene's noise
    rig = scene.rig();
  }
};
const Pair& pair() {
  static Pair p;
  return p;
}

void pipeline(benchmark::State& state, MatchMode mode) {
  const Pair& p = pair();
  FeatureExtractor fl, fr;
  ObjectFeatures lf, rf;
  std::vector<GraspCandidate> grasps;
  grasps.reserve(64);
  StereoMatcher m;
  m.set_rig(p.rig);
  PlannerParams pp;
  MatchParams mp;
  mp.mode = mode;
  FeatureParams fp;
  double sum = 0;
  for (auto _ : state) {
    fl.extract(p.left, fp, lf);
    fr.extract(p.right, fp, rf);
    plan_grasps(lf, pp, grasps);
    if (!grasps.empty())
      for (int i = 0; i < grasps[0].k; ++i) {
        PointMatch pm = mode == MatchMode::kContour ? m.match_contour(lf, rf, grasps[0].points[i], grasps[0].regions[i], mp)
                                                    : m.match_window(p.left, p.right, grasps[0].points[i], mp);
        sum += pm.X.z;
      }
  }
  benchmark::DoNotOptimize(sum);
  if (grasps.empty()) state.SkipWithError("no grasp planned");
}

void BM_PipelineContour(benchmark::State& s) { pipeline(s, MatchMode::kContour); }
void BM_PipelineWindow(benchmark::State& s) { pipeline(s, MatchMode::kWindow); }

// The 500 strongest corners of the left image (textured table and objects).
const std::vector<cv::Point2d>& corners() {
  static std::vector<cv::Point2d> pts = [] {
    std::vector<cv::Point2f> c;
    cv::goodFeaturesToTrack(pair().left, c, 500, 0.001, 5);
    std::vector<cv::Point2d> out;
    for (auto& q : c) out.emplace_back(q.x, q.y);
    return out;
  }();
  return pts;
}

void BM_Match500Constrained(benchmark::State& state) {
  StereoMatcher m;
  m.set_rig(pair().rig);
  MatchParams mp;  // the defaults: 0.2 m .. 10 m, uniqueness, texture floor, left-right check
  int accepted = 0;
  for (auto _ : state)
    for (const auto& q : corners()) accepted += m.match_window(pair().left, pair().right, q, mp).accepted;
  benchmark::DoNotOptimize(accepted);
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(corners().size()));
  if (corners().size() != 500) state.SkipWithError("fewer than 500 corners");
}

void BM_Match500Legacy(benchmark::State& state) {
  mca::bench::LegacyWindowMatcher m;
  m.set_rig(pair().rig);
  MatchParams mp;
  mp.zmin = mp.zmax = 0;  // the old default: the whole line
  int accepted = 0;
  for (auto _ : state)
    for (const auto& q : corners()) accepted += m.match(pair().left, pair().right, q, mp).ok;
  benchmark::DoNotOptimize(accepted);
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(corners().size()));
}

void BM_FeaturesOneImage(benchmark::State& state) {
  FeatureExtractor fx;
  ObjectFeatures f;
  for (auto _ : state) fx.extract(pair().left, FeatureParams(), f);
}

void BM_ThresholdFindContoursFloor(benchmark::State& state) {
  const Pair& p = pair();
  cv::Mat bl, br;
  std::vector<std::vector<cv::Point>> cl, cr;
  for (auto _ : state) {
    cv::threshold(p.left, bl, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    cv::threshold(p.right, br, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    cv::findContours(bl, cl, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::findContours(br, cr, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    benchmark::DoNotOptimize(cl.size() + cr.size());
  }
}

}  // namespace

BENCHMARK(BM_PipelineContour)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PipelineWindow)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FeaturesOneImage)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Match500Constrained)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Match500Legacy)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ThresholdFindContoursFloor)->Unit(benchmark::kMicrosecond);

int main(int argc, char** argv) {
  cv::setNumThreads(0);  // single thread, for the pipeline and the floor alike
  using mca::bench::Ratio;
  std::vector<Ratio> r = {
      {"visual pipeline per pair, contour matching", "BM_PipelineContour", "BM_ThresholdFindContoursFloor", 3.0},
      {"visual pipeline per pair, window matching", "BM_PipelineWindow", "BM_ThresholdFindContoursFloor", 3.0},
      {"features of one image", "BM_FeaturesOneImage", "BM_ThresholdFindContoursFloor", 0.0, 1.0, 0.5},
      {"500 window matches, constrained vs legacy", "BM_Match500Constrained", "BM_Match500Legacy", 1.5},
  };
  int rc = mca::bench::run_with_ratios(argc, argv, r);
  return rc;
}
