// Bounded lock-free multi-producer queue of writes for a loop (parameter changes and
// input values from tools or tests). The loop drains it at the start of each cycle, so a
// change lands on a cycle boundary, never in the middle of a hook. The loop applies each
// command in place in its slot; whatever the command displaces (an old string value) is
// freed later by the producer that reuses the slot, never by the loop.
#pragma once
#include <atomic>
#include <cstdint>
#include <memory>

#include "mca/data_vector.h"
#include "mca/parameter.h"

namespace mca {

struct Command {
  enum Kind { kParam, kValue } kind = kParam;
  ParameterBase* param = nullptr;
  ParamValue value;
  DataVector* vec = nullptr;
  uint32_t index = 0;
  double number = 0.0;
};

class CommandQueue {
 public:
  explicit CommandQueue(size_t capacity_pow2 = 1024);
  // Any thread. Returns false when the queue is full.
  bool push(Command&& c);
  // Loop thread: applies every queued command in place; returns how many.
  size_t drain();

 private:
  struct Cell {
    std::atomic<size_t> seq;
    Command cmd;
  };
  size_t mask_;
  std::unique_ptr<Cell[]> cells_;
  alignas(64) std::atomic<size_t> head_{0};
  alignas(64) std::atomic<size_t> tail_{0};
};

}  // namespace mca
