// The module chain of the step-cost benchmark (bench_framework.cpp) and of its valgrind driver
// (chain_driver.cpp): 8-double pass-through modules behind a source, and the floor, the same
// work written by hand as well as we can: objects with one virtual sense() per step (the
// modules have no control()), each comparing and storing 8 values with a changed flag in the
// same branch-free form as DataVector::write, then copying 8 values to the next. The floor's
// compare is plain C++ (the compiler unrolls it); DataVector::write compares two values at a
// time with SSE2.
#pragma once
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "mca/part.h"

namespace chain {

constexpr size_t kWidth = 8;

// SI -> SO in sense() with the bulk write (the way a module that writes a whole vector
// writes it). Pass8Set does the same with 8 set() calls.
class Pass8 : public mca::Module {
 public:
  Pass8() {
    std::vector<mca::ElementSpec> e;
    for (size_t i = 0; i < kWidth; ++i) e.push_back({"x" + std::to_string(i), "", 0, ""});
    declare(mca::VectorKind::kSI, e);
    declare(mca::VectorKind::kSO, e);
  }
  void sense() override { so().write(si().data(), kWidth); }
};
class Pass8Set : public Pass8 {
 public:
  void sense() override {
    for (size_t i = 0; i < kWidth; ++i) so().set(i, si()[i]);
  }
};
class Source8 : public mca::Module {
 public:
  Source8() {
    std::vector<mca::ElementSpec> e;
    for (size_t i = 0; i < kWidth; ++i) e.push_back({"x" + std::to_string(i), "", 0, ""});
    declare(mca::VectorKind::kSO, e);
  }
  void sense() override {
    double v[kWidth];
    for (size_t i = 0; i < kWidth; ++i) v[i] = double(cycle() + i);
    so().write(v, kWidth);
  }
};

// A part with one loop and a group: a source and n modules P, each fed by the one before.
template <class P = Pass8>
struct Chain {
  mca::Part part{"chain"};
  mca::Loop* loop;
  Chain(int n, mca::HookTiming timing) {
    mca::LoopConfig c{std::chrono::milliseconds(1)};
    c.timing = timing;
    loop = &part.add_loop("l", c);
    mca::Group& g = part.add_group("g", "l");
    g.add<Source8>("src");
    for (int i = 0; i < n; ++i) {
      g.add<P>("p" + std::to_string(i));
      g.connect((i == 0 ? std::string("src") : "p" + std::to_string(i - 1)) + ".so", "p" + std::to_string(i) + ".si");
    }
    part.use_sim_clock(true);
    part.start();
  }
};

// The floor.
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
struct HandChain {
  std::vector<std::unique_ptr<HandBase>> mods;
  explicit HandChain(int n) {
    mods.push_back(std::make_unique<HandSource>());
    for (int i = 0; i < n; ++i) mods.push_back(std::make_unique<HandPass>());
    for (size_t i = 0; i + 1 < mods.size(); ++i) mods[i]->next = mods[i + 1].get();
  }
  void cycle() {
    for (auto& m : mods) {
      m->sense();
      m->in_changed = false;
      if (m->out_changed && m->next) {
        std::memcpy(m->next->in, m->out, sizeof m->out);
        m->next->in_changed = true;
      }
      m->out_changed = false;
    }
  }
};

}  // namespace chain
