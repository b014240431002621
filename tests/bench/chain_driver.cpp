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

#include "chain_modules.h"

using namespace mca;

namespace {
int floor_chain(int n, long cycles) {
  chain::HandChain hand(n);
  for (long k = 0; k < cycles; ++k) {
    hand.cycle();
    asm volatile("" ::: "memory");
  }
  return hand.mods.back()->out[0] < 0;
}

template <class P>
int mcakit_chain(int n, long cycles, HookTiming timing) {
  chain::Chain<P> c(n, timing);
  for (long k = 0; k < cycles; ++k) c.loop->run_cycle(TimePoint(k * 1000000));
  c.part.stop();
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
  if (mode == "off") return mcakit_chain<chain::Pass8>(n, cycles, HookTiming::kOff);
  if (mode == "sampled") return mcakit_chain<chain::Pass8>(n, cycles, HookTiming::kSampled);
  if (mode == "set") return mcakit_chain<chain::Pass8Set>(n, cycles, HookTiming::kSampled);
  std::cerr << "chain_driver: unknown mode '" << mode << "' (floor, off, sampled, set)\n";
  return 2;
}
