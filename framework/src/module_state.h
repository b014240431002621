// Internal to the framework library (not installed): the scheduler's side of a module - the
// edges that leave its vectors, which phases it has work in, its hook statistics and its
// pending fault report - and the routines that set a module up for a part (identity,
// context, registration, planning). mca/module.h befriends ModuleState alone, so that a
// module author's API stays elements, parameters, ports, hooks and time.
#pragma once
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "mca/group.h"
#include "mca/module.h"

namespace mca {

class EdgeCopy;

namespace detail {

class Schedule;

// A fault waiting to be printed: the loop thread fills it (no allocation, no I/O) and a thread
// that is not real time prints it (Part: the thread waiting in run_until_signal()/run_for(),
// and stop()). One slot per module: a fault that finds it still full is counted, not printed.
struct FaultReport {
  std::atomic<int> full{0};
  uint64_t number = 0;  // which fault this is (1st, 2nd, 4th, ...)
  bool sense = true;
  FaultText text;
};

struct ModuleState {
  unsigned char hooks = 3;  // bit 0: call sense(), bit 1: call control() (plan_phases)
  unsigned char runs = 3;   // bit 0: run the sense phase, bit 1: the control phase
  std::vector<EdgeCopy*> out[kVectorKinds];  // the edges whose source is each vector
  ModuleStats stats;
  FaultReport report;

  // ---- the way into a Module (and a Group) -------------------------------------------
  static ModuleState& of(Module& m) { return *m.state_; }
  static const ModuleState& of(const Module& m) { return *m.state_; }
  // The flag sensor_input_changed() (sense) / controller_input_changed() reads.
  static bool& input_changed(Module& m, bool sense) { return sense ? m.si_changed_ : m.ci_changed_; }
  static const CycleContext* context(const Module& m) { return m.ctx_; }
  static void set_context(Module& m, const CycleContext* ctx) { m.ctx_ = ctx; }
  static void set_identity(Module& m, std::string name, std::string path, std::string type_name, Group* parent);
  static void add_parameter(Module& m, ParameterBase* p);
  static void add_port(Module& m, BlackboardPortBase* p);
  static void freeze_vectors(Module& m);
  static void set_order(Group& g, std::vector<Module*> sense, std::vector<Module*> control);
  // An opaque group's own compiled schedule of its children (made by the loop's compile).
  static Schedule& schedule_of(Group& g);
};

// Build time, after the edges are attached (Part::build): which phases `m` has work in. A
// hook the module's class does not override is never called (nor timed); a phase with no
// hook and no output edge that another phase's hook may feed is not run at all. Bit 0:
// sense, bit 1: control. A group: what its children need (it then always "calls" its hook,
// which runs them).
unsigned plan_phases(Module& m);
inline unsigned phases(const Module& m) { return ModuleState::of(m).runs; }
// Whether m's class overrides sense() (or control()), read without calling it.
bool implements(const Module& m, bool sense_hook);
// Whether a's sense() (or control()) is the very function b's class has.
bool same_hook_as(const Module& a, const Module& b, bool sense_hook);
// A group whose phase is Group's own (run the children in order): a schedule unfolds it into
// its children. A Group subclass with a hook of its own stays one opaque step.
bool unfoldable(const Module& m, bool sense);

inline void attach_edge(Module& m, VectorKind source, EdgeCopy* e) { ModuleState::of(m).out[int(source)].push_back(e); }
inline const std::vector<EdgeCopy*>& attached_edges(const Module& m, VectorKind source) {
  return ModuleState::of(m).out[int(source)];
}

// On the loop thread: counts the fault in the module's stats and fills its report slot
// (counters and fixed buffers only - no allocation, no I/O).
void record_fault(Module& m, bool sense_phase, const char* what);
void record_current_fault(Module& m, bool sense_phase);  // inside a catch block
// Prints the pending fault report of m, if any, to stderr (not on the loop thread). True if it printed.
bool print_fault_report(Module& m);

}  // namespace detail
}  // namespace mca
