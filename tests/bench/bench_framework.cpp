// Framework benchmarks, each against a floor measured in the same run:
//  - a chain of N pass-through modules with 8-element edges, per module step, against a
//    hand-written loop doing the same virtual calls and copies;
//  - edge copies of 8, 64, 512 doubles against memcpy;
//  - blackboard publish + newest-read of a 640x480 8-bit image against copying it.
#include <benchmark/benchmark.h>

#include <cstring>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "mca/part.h"
#include "chain_modules.h"
#include "ratio_report.h"

using namespace mca;

namespace {

using chain::Chain;
using chain::Pass8Set;

void BM_ModuleChain(benchmark::State& state) {
  Chain<> chain(int(state.range(0)), HookTiming::kOff);
  int64_t t = 0;
  for (auto _ : state) chain.loop->run_cycle(TimePoint(t += 1000000));
  state.counters["modules"] = double(state.range(0));
}

void BM_ModuleChainSampledTiming(benchmark::State& state) {
  Chain<> chain(int(state.range(0)), HookTiming::kSampled);
  int64_t t = 0;
  for (auto _ : state) chain.loop->run_cycle(TimePoint(t += 1000000));
}

void BM_ModuleChainSetCalls(benchmark::State& state) {
  Chain<Pass8Set> chain(int(state.range(0)), HookTiming::kSampled);
  int64_t t = 0;
  for (auto _ : state) chain.loop->run_cycle(TimePoint(t += 1000000));
}

// The floor (chain_modules.h). Instructions per module step, counted once with callgrind
// (tools/count-step-instructions.sh: tests/bench/chain_driver.cpp runs 1000 and 3000 cycles of
// a chain of N = 100; the difference of the totals over 2000 x 101 module steps), 2026-12-14:
//   floor                                                    88
//   mcakit before the compiled schedule (ff48264), timing off 145, sampled 149 (write()); 139 / 143 (set())
//   mcakit now, timing off                                   99, sampled 101 (write()); 130 (set(), sampled)
// D1 cache lines missed per module step at N = 1000 (cachegrind, same driver): floor 2.63,
// before 12.80, now 4.02 (4.08 sampled).
void BM_HandWrittenChain(benchmark::State& state) {
  chain::HandChain hand(int(state.range(0)));
  for (auto _ : state) {
    hand.cycle();
    benchmark::ClobberMemory();
  }
}

void BM_EdgeCopy(benchmark::State& state) {
  const size_t n = size_t(state.range(0));
  DataVector a, b;
  for (size_t i = 0; i < n; ++i) {
    a.add({"e" + std::to_string(i), "", double(i), ""});
    b.add({"e" + std::to_string(i), "", 0, ""});
  }
  std::vector<uint32_t> idx(n);
  for (size_t i = 0; i < n; ++i) idx[i] = uint32_t(i);
  EdgeCopy e(&a, &b, idx, idx);
  for (auto _ : state) {
    a.mark_changed();
    e.run();
    benchmark::DoNotOptimize(b.mutable_data());
    benchmark::ClobberMemory();
  }
}

void BM_EdgeCopyPermuted(benchmark::State& state) {
  const size_t n = size_t(state.range(0));
  DataVector a, b;
  for (size_t i = 0; i < n; ++i) {
    a.add({"e" + std::to_string(i), "", double(i), ""});
    b.add({"e" + std::to_string(i), "", 0, ""});
  }
  std::vector<uint32_t> si(n), di(n);
  for (size_t i = 0; i < n; ++i) {
    si[i] = uint32_t(i);
    di[i] = uint32_t(n - 1 - i);
  }
  EdgeCopy e(&a, &b, si, di);
  for (auto _ : state) {
    a.mark_changed();
    e.run();
    benchmark::DoNotOptimize(b.mutable_data());
    benchmark::ClobberMemory();
  }
}

void BM_Memcpy(benchmark::State& state) {
  const size_t n = size_t(state.range(0));
  std::vector<double> a(n, 1.0), b(n);
  for (auto _ : state) {
    std::memcpy(b.data(), a.data(), n * sizeof(double));
    benchmark::DoNotOptimize(b.data());
    benchmark::ClobberMemory();
  }
}

void BM_BlackboardPublishAndRead(benchmark::State& state) {
  Blackboard<cv::Mat> bb("img", [](cv::Mat& m) { m.create(480, 640, CV_8UC1); });
  bb.allocate(2);
  uint64_t sum = 0;
  for (auto _ : state) {
    cv::Mat& w = bb.begin_write();
    w.data[0] = uint8_t(sum);
    bb.commit(TimePoint(0));
    auto r = bb.read();
    sum += r->data[0] + r.sequence();
  }
  benchmark::DoNotOptimize(sum);
}

void BM_BlackboardCopyInPublishAndRead(benchmark::State& state) {
  Blackboard<cv::Mat> bb("img", [](cv::Mat& m) { m.create(480, 640, CV_8UC1); });
  bb.allocate(2);
  cv::Mat frame(480, 640, CV_8UC1, cv::Scalar(3));
  uint64_t sum = 0;
  for (auto _ : state) {
    cv::Mat& w = bb.begin_write();
    std::memcpy(w.data, frame.data, frame.total());
    bb.commit(TimePoint(0));
    auto r = bb.read();
    sum += r->data[100];
  }
  benchmark::DoNotOptimize(sum);
}

void BM_ImageMemcpy(benchmark::State& state) {
  cv::Mat a(480, 640, CV_8UC1, cv::Scalar(3)), b(480, 640, CV_8UC1);
  for (auto _ : state) {
    std::memcpy(b.data, a.data, a.total());
    benchmark::DoNotOptimize(b.data);
    benchmark::ClobberMemory();
  }
}

}  // namespace

BENCHMARK(BM_ModuleChain)->Arg(1)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_ModuleChainSampledTiming)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_ModuleChainSetCalls)->Arg(100)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_HandWrittenChain)->Arg(1)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_EdgeCopy)->Arg(8)->Arg(64)->Arg(512)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_EdgeCopyPermuted)->Arg(8)->Arg(64)->Arg(512)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_Memcpy)->Arg(8)->Arg(64)->Arg(512)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_BlackboardPublishAndRead)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_BlackboardCopyInPublishAndRead)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_ImageMemcpy)->Unit(benchmark::kNanosecond);

int main(int argc, char** argv) {
  using mca::bench::Ratio;
  std::vector<Ratio> r;
  for (int n : {1, 10, 100, 1000}) {
    std::string s = std::to_string(n);
    r.push_back({"module step, chain N=" + s + ", timing off", "BM_ModuleChain/" + s, "BM_HandWrittenChain/" + s, 0.0,
                 double(n + 1), double(n + 1)});
  }
  // the default settings (sampled hook timing): issue "step cost" targets
  for (int n : {10, 100, 1000}) {
    std::string s = std::to_string(n);
    r.push_back({"module step, chain N=" + s + ", default timing", "BM_ModuleChainSampledTiming/" + s, "BM_HandWrittenChain/" + s,
                 n == 1000 ? 1.25 : 1.10, double(n + 1), double(n + 1)});
  }
  r.push_back({"module step, chain N=100, 8 set() calls per step", "BM_ModuleChainSetCalls/100", "BM_HandWrittenChain/100",
               0.0, 101.0, 101.0});
  for (int n : {8, 64, 512}) {
    std::string s = std::to_string(n);
    r.push_back({"edge copy " + s + " doubles", "BM_EdgeCopy/" + s, "BM_Memcpy/" + s, n == 512 ? 1.3 : 0.0});
    r.push_back({"edge copy " + s + " doubles, permuted", "BM_EdgeCopyPermuted/" + s, "BM_Memcpy/" + s, 0.0});
  }
  r.push_back({"blackboard publish + newest-read 640x480", "BM_BlackboardPublishAndRead", "BM_ImageMemcpy", 0.1});
  r.push_back({"blackboard copy-in + publish + read 640x480", "BM_BlackboardCopyInPublishAndRead", "BM_ImageMemcpy", 1.3});
  return mca::bench::run_with_ratios(argc, argv, r);
}
