// The chain of bench_framework.cpp as a plain program, for instruction and cache counts under
// valgrind (tools/count-step-instructions.sh): `chain_driver MODE N CYCLES`, MODE one of
// floor, off, sampled, set (8 set() calls per step instead of one bulk write, sampled timing).
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "mca/part.h"

using namespace mca;

namespace {
constexpr size_t kWidth = 8;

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

// the floor, as in bench_framework.cpp
struct HandBase {
  virtual ~HandBase() = default;
  virtual void sense() = 0;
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
};

int floor_chain(int n, long cycles) {
  std::vector<std::unique_ptr<HandBase>> mods;
  mods.push_back(std::make_unique<HandSource>());
  for (int i = 0; i < n; ++i) mods.push_back(std::make_unique<HandPass>());
  for (size_t i = 0; i + 1 < mods.size(); ++i) mods[i]->next = mods[i + 1].get();
  for (long k = 0; k < cycles; ++k) {
    for (auto& m : mods) {
      m->sense();
      m->in_changed = false;
      if (m->out_changed && m->next) {
        std::memcpy(m->next->in, m->out, sizeof m->out);
        m->next->in_changed = true;
      }
      m->out_changed = false;
    }
    asm volatile("" ::: "memory");
  }
  return mods.back()->out[0] < 0;
}

template <class P>
int mcakit_chain(int n, long cycles, HookTiming timing) {
  Part part{"chain"};
  LoopConfig c{std::chrono::milliseconds(1)};
  c.timing = timing;
  Loop* loop = &part.add_loop("l", c);
  Group& g = part.add_group("g", "l");
  g.add<Source8>("src");
  for (int i = 0; i < n; ++i) {
    g.add<P>("p" + std::to_string(i));
    g.connect((i == 0 ? std::string("src") : "p" + std::to_string(i - 1)) + ".so", "p" + std::to_string(i) + ".si");
  }
  part.use_sim_clock(true);
  part.start();
  for (long k = 0; k < cycles; ++k) loop->run_cycle(TimePoint(k * 1000000));
  part.stop();
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 || std::string(argv[1]) == "--help") {
    std::cerr << "usage: chain_driver floor|off|sampled|set N CYCLES\n"
                 "  runs CYCLES cycles of a chain of N 8-double pass-through modules (or the floor)\n";
    return argc == 2 ? 0 : 2;
  }
  const std::string mode = argv[1];
  const int n = std::atoi(argv[2]);
  const long cycles = std::atol(argv[3]);
  if (n < 1 || cycles < 1) {
    std::cerr << "chain_driver: N and CYCLES must be positive\n";
    return 2;
  }
  if (mode == "floor") return floor_chain(n, cycles);
  if (mode == "off") return mcakit_chain<Pass8>(n, cycles, HookTiming::kOff);
  if (mode == "sampled") return mcakit_chain<Pass8>(n, cycles, HookTiming::kSampled);
  if (mode == "set") return mcakit_chain<Pass8Set>(n, cycles, HookTiming::kSampled);
  std::cerr << "chain_driver: unknown mode '" << mode << "' (floor, off, sampled, set)\n";
  return 2;
}
