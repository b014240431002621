// Internal to the framework library (not installed): the one phase runner. A Schedule is the
// compiled form of a list of modules' phases: per phase, one contiguous array of steps
// (module hook, group entry, group exit, edges only) and the edge copies they run as
// (source, target, count) records in the order they run. A loop compiles its top-level
// groups into one; an opaque group (a Group subclass with a hook of its own) is one step of
// its parent's schedule and runs a schedule of its own children from its hook - the same
// steps, so that the rules of a phase exist once:
//   - input flag: sensor_input_changed() / controller_input_changed() is what arrived on the
//     input vector since its last phase;
//   - the edges that leave the input vector (a group's self.si / self.ci to its children) run
//     before the hook, the output vector's after it - unless the hook faulted, and then
//     downstream keeps the last good values;
//   - a copy runs only when its source changed, and marks its target changed;
//   - the input and output flags are cleared after the phase;
//   - an exception from a hook is a fault: recorded with the module (no allocation), the
//     cycle goes on;
//   - timed cycles read the clock once per hook (a group's time is its children's).
#pragma once
#include <cstdint>
#include <vector>

#include "mca/module.h"

namespace mca {

class EdgeCopy;

namespace detail {

class Schedule {
 public:
  // Appends the phase of `m` (sense or control): a module's hook step, or a group unfolded
  // into its children between an entry and an exit step. Build time, after the values have
  // their final addresses (the copies keep pointers to them). `ctx` is what the running
  // cycle's timing is read from: the loop's context.
  void add(Module& m, bool sense, const CycleContext* ctx);
  void clear(bool sense);  // forgets that phase's steps and copies
  // One phase of a cycle (real-time safe: no allocation, no lock).
  void run(bool sense) const;

  size_t steps(bool sense) const { return phase_[sense ? 0 : 1].steps.size(); }
  size_t copies(bool sense) const { return phase_[sense ? 0 : 1].copies.size(); }

 private:
  // kHook and kEdges: a module (kHook: its hook is called, and timed); kOpaque: an opaque
  // group (its hook is called; its children time themselves); kEnter / kExit: a group's start
  // (its input flag, its self.si/self.ci edges) and end (its output edges) around its
  // unfolded children.
  enum StepKind : uint8_t { kHook, kEdges, kEnter, kExit, kOpaque };
  struct Step {
    Module* module;
    uint32_t pre, post, end;  // copies[pre, post) before the hook, [post, end) after it
    StepKind kind;
  };
  // An edge copy in compiled form, 40 bytes: contiguous copies (the common case) need nothing
  // else; mapped ones and cross-loop ones (which hand their values to the edge's mailbox) keep
  // the rest in slow[slow - 1].
  struct Copy {
    const bool* src_changed;
    bool* dst_changed;
    const double* src;  // contiguous: the first source value; mapped: the source vector
    double* dst;
    uint32_t n;
    uint32_t slow;  // 0: contiguous
  };
  struct SlowCopy {
    const uint32_t* src_idx;  // mapped copies
    const uint32_t* dst_idx;
    EdgeCopy* edge;           // cross-loop: its mailbox
  };
  struct Phase {
    std::vector<Step> steps;
    std::vector<Copy> copies;
    std::vector<SlowCopy> slow;
  };

  uint32_t add_copies(Phase& p, const Module& m, VectorKind from);
  static void run_slow_copy(const Copy& c, const SlowCopy& x);
  template <bool kSense, bool kTimed>
  void run_steps(const Phase& p) const;

  Phase phase_[2];  // sense, control
  const CycleContext* ctx_ = nullptr;
};

}  // namespace detail
}  // namespace mca
