// Hand-loop benchmarks, each against a floor from the same run: tactile features per
// 112-cell frame (floor: a plain loop over the 112 cells), DSACON32 RLE frame decode (floor:
// memcpy of the frame), one tactile-visual matcher step at 3 N and 30 N (target: at most a
// fifth of the 5 ms period), and one whole hand-loop cycle of the grasp part (target: well
// under 1 % of its period).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include "support/source_path.h"
#include "mca/config.h"
#include "ratio_report.h"
#include "tactile/dsacon_protocol.h"
#include "tactile/moments.h"
#include "tactile/patch.h"

using namespace mca;
using namespace mca::tactile;

namespace {

struct Frame {
  double cells[112];
  uint16_t raw[112];
  std::vector<uint8_t> rle;
  Frame() {
    render_patch(cells, 7, 8, -2.0, 1.0, 3.0, PatchModel());
    render_patch(cells + 56, 7, 8, 1.0, 0.5, 3.0, PatchModel());
    for (int i = 0; i < 112; ++i) raw[i] = uint16_t(std::clamp(std::round(cells[i]), 0.0, 4095.0)), cells[i] = raw[i];
    dsa::encode_frame(1234, raw, 112, true, rle);
  }
};
const Frame& frame() {
  static Frame f;
  return f;
}

void BM_TactileFeatures112(benchmark::State& s) {
  const Frame& f = frame();
  TactileParams p;
  double acc = 0;
  for (auto _ : s) {
    TactileFeatures a = compute_features(f.cells, 7, 8, p), b = compute_features(f.cells + 56, 7, 8, p);
    acc += a.cog_x + b.eccentricity;
    benchmark::ClobberMemory();
  }
  benchmark::DoNotOptimize(acc);
}

void BM_PlainLoop112(benchmark::State& s) {
  const Frame& f = frame();
  double acc = 0;
  for (auto _ : s) {
    double sum = 0;
    for (int i = 0; i < 112; ++i) sum += f.cells[i];
    acc += sum;
    benchmark::ClobberMemory();
  }
  benchmark::DoNotOptimize(acc);
}

void BM_RleDecode(benchmark::State& s) {
  const Frame& f = frame();
  uint16_t out[112];
  uint32_t ts;
  bool rle;
  for (auto _ : s) {
    dsa::decode_frame(f.rle.data(), f.rle.size(), out, 112, ts, rle);
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
  }
}

void BM_FrameMemcpy(benchmark::State& s) {
  const Frame& f = frame();
  uint16_t out[112];
  for (auto _ : s) {
    std::memcpy(out, f.raw, sizeof out);
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
  }
}

struct GraspRig {
  std::unique_ptr<Part> part;
  Loop* hand;
  Module* matcher;
  explicit GraspRig(double force = 3.0) {
    LoadOptions o;
    o.sets = {"vision.overlay.every_n=0", "hand.heatmap.every_n=0", "hand.controller.target_force=" + std::to_string(force)};
    part = load_part(mca::test::source_path("config/grasp_part.yaml"), o);
    part->use_sim_clock(true);
    part->start();
    part->run_for(std::chrono::seconds(2));  // planned, grasped, holding
    hand = part->loop("hand");
    matcher = &part->get("hand.matcher");
  }
};
// 0: the grasp part at its 3 N target, 1: at 30 N. Stopped in main, before the exit handlers
// (the part writes its heat maps when it stops, with OpenCV's own statics still alive).
std::unique_ptr<GraspRig> rigs[2];
GraspRig& rig(int which = 0) {
  if (!rigs[which]) rigs[which] = std::make_unique<GraspRig>(which ? 30.0 : 3.0);
  return *rigs[which];
}

void BM_HandLoopCycle(benchmark::State& s) {
  GraspRig& r = rig();
  int64_t t = r.part->sim_now().count();
  for (auto _ : s) r.hand->run_cycle(TimePoint(t += 5000000));
}

// One hand cycle of the matcher with a new measurement request: at 3 N (the grasp part's
// target) the whole measurement; at 30 N, where the contact area covers most of the pad, the
// first cycle's share of it (the matcher's budget_pairs bounds each cycle's work).
void matcher_step(benchmark::State& s, GraspRig& r) {
  double req = 1e6;
  const size_t measure = *r.matcher->si().find("measure");
  for (auto _ : s) {
    r.matcher->si().set(measure, req += 1);  // a new request: one full measurement
    r.matcher->sense();
  }
}
void BM_MatcherStep(benchmark::State& s) { matcher_step(s, rig()); }
void BM_MatcherStepAt30N(benchmark::State& s) { matcher_step(s, rig(1)); }

}  // namespace

BENCHMARK(BM_TactileFeatures112)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_PlainLoop112)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_RleDecode)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_FrameMemcpy)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_MatcherStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MatcherStepAt30N)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HandLoopCycle)->Unit(benchmark::kMicrosecond);

int main(int argc, char** argv) {
  using mca::bench::Ratio;
  std::vector<Ratio> r = {
      {"tactile features, 112-cell frame", "BM_TactileFeatures112", "BM_PlainLoop112", 0.0},
      {"DSACON32 RLE frame decode", "BM_RleDecode", "BM_FrameMemcpy", 0.0},
      // a measurement samples the contact area at a quarter of the cell pitch, and a cycle's
      // share of it is bounded by the matcher's budget (1e6 point pairs): at most a fifth of the period
      {"tactile-visual matcher step, 3 N / 5 ms period", "BM_MatcherStep", "", 0.2, 1.0, 1.0, 5e6},
      {"tactile-visual matcher step, 30 N / 5 ms period", "BM_MatcherStepAt30N", "", 0.2, 1.0, 1.0, 5e6},
      {"hand-loop cycle / 5 ms period", "BM_HandLoopCycle", "", 0.01, 1.0, 1.0, 5e6},
      {"hand-loop cycle vs plain 112-cell loop", "BM_HandLoopCycle", "BM_PlainLoop112", 0.0},
  };
  const int rc = mca::bench::run_with_ratios(argc, argv, r);
  for (auto& g : rigs) g.reset();
  return rc;
}
