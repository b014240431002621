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
#include "ratio_report.h"

using namespace mca;

namespace {

constexpr size_t kWidth = 8;

// The framework's pass-through module: SI -> SO in sense() with the bulk write (the way a
// module that writes a whole vector writes it). Pass8Set does the same with 8 set() calls.
class Pass8 : public Module {
 public:
  Pass8() {
    std::vector<ElementSpec> e;
    for (size_t i = 0; i < kWidth; ++i) e.push_back({"x" + std::to_string(i), "", 0, ""});
    declare(VectorKind::kSI, e);
    declare(VectorKind::kSO, e);
  }
  void sense() override { so().write(si().data(), kWidth); }
};
class Pass8Set : public Pass8 {
 public:
  void sense() override {
    for (size_t i = 0; i < kWidth; ++i) so().set(i, si()[i]);
  }
};

class Source8 : public Module {
 public:
  Source8() {
    std::vector<ElementSpec> e;
    for (size_t i = 0; i < kWidth; ++i) e.push_back({"x" + std::to_string(i), "", 0, ""});
    declare(VectorKind::kSO, e);
  }
  void sense() override {
    double v[kWidth];
    for (size_t i = 0; i < kWidth; ++i) v[i] = double(cycle() + i);
    so().write(v, kWidth);
  }
};

template <class P = Pass8>
struct Chain {
  Part part{"bench"};
  Loop* loop;
  explicit Chain(int n, HookTiming timing) {
    LoopConfig c{std::chrono::milliseconds(1)};
    c.timing = timing;
    loop = &part.add_loop("l", c);
    Group& g = part.add_group("g", "l");
    g.add<Source8>("src");
    for (int i = 0; i < n; ++i) {
      g.add<P>("p" + std::to_string(i));
      g.connect((i == 0 ? std::string("src") : "p" + std::to_string(i - 1)) + ".so", "p" + std::to_string(i) + ".si");
    }
    part.use_sim_clock(true);
    part.start();
  }
};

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

// The floor: the same work written by hand, as well as we can. Objects with virtual
// sense()/control(), each comparing and storing 8 values with a changed flag (in the same
// branch-free form as DataVector::write), then copying 8 values to the next.
// Instructions per module step, measured once with callgrind (tools/count-step-instructions.sh:
// tests/bench/chain_driver.cpp, this file's modules and floor, runs 1000 and 3000 cycles of a
// chain of N = 100; the difference of the totals over 2000 x 101 module steps), 2026-12-13:
//   floor (this loop)                                        88
//   mcakit before issue 11's schedule (ff48264), timing off  145, sampled 149 (write()); 139 / 143 (set())
//   mcakit now, timing off                                   99, sampled 101 (write()); 128 / 130 (set())
// D1 cache lines missed per module step at N = 1000 (cachegrind, same driver): floor 2.63,
// before 12.80, now 4.01. The floor's compare is plain C++ (the compiler unrolls it);
// DataVector::write compares two values at a time with SSE2.
struct HandBase {
  virtual ~HandBase() = default;
  virtual void sense() = 0;
  virtual void control() = 0;
  double in[kWidth] = {}, out[kWidth] = {};
  bool in_changed = false, out_changed = false;
  HandBase* next = nullptr;
};
struct HandPass : HandBase {
  void sense() override {
    bool diff = false;
    for (size_t i = 0; i < kWidth; ++i) {
      diff |= !(out[i] == in[i]);
      out[i] = in[i];
    }
    out_changed = out_changed || diff;
  }
  void control() override {}
};
struct HandSource : HandBase {
  uint64_t cycle = 0;
  void sense() override {
    bool diff = false;
    for (size_t i = 0; i < kWidth; ++i) {
      double v = double(cycle + i);
      diff |= !(out[i] == v);
      out[i] = v;
    }
    out_changed = out_changed || diff;
    ++cycle;
  }
  void control() override {}
};

void BM_HandWrittenChain(benchmark::State& state) {
  const int n = int(state.range(0));
  std::vector<std::unique_ptr<HandBase>> mods;
  mods.push_back(std::make_unique<HandSource>());
  for (int i = 0; i < n; ++i) mods.push_back(std::make_unique<HandPass>());
  for (size_t i = 0; i + 1 < mods.size(); ++i) mods[i]->next = mods[i + 1].get();
  for (auto _ : state) {
    for (auto& m : mods) {
      m->sense();
      m->in_changed = false;
      if (m->out_changed && m->next) {
        std::memcpy(m->next->in, m->out, sizeof m->out);
        m->next->in_changed = true;
      }
      m->out_changed = false;
    }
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
