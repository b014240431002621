// How a module runs one phase of a cycle (Module::run_sense / run_control, the framework's
// side of the hooks): a group's input edges to its children, the hook (timed, guarded or
// plain), then the output edges when the hook did not fault. It runs the edges' copies
// inline, so it needs mca/edge.h, which a module author's mca/module.h does not include;
// the phase loops (mca/group.h) include this.
#pragma once
#include "mca/edge.h"
#include "mca/module.h"

namespace mca {

template <bool kSense>
inline void Module::run_phase() {
  constexpr int kIn = kSense ? int(VectorKind::kSI) : int(VectorKind::kCI);
  constexpr int kOut = kSense ? int(VectorKind::kSO) : int(VectorKind::kCO);
  DataVector& in = vec_[kIn];
  DataVector& out = vec_[kOut];
  (kSense ? si_changed_ : ci_changed_) = in.changed();
  for (EdgeCopy* e : out_[kIn]) e->run();  // a group's self.si / self.ci -> its children
  bool ok = true;
  if (!(hooks_ & (kSense ? 1u : 2u))) {
    // no hook of its own in this phase: only the output edges (values another hook wrote)
  } else if (ctx_ && ctx_->time_hooks) {
    ok = invoke_timed(kSense);
  } else {
    try {
      if constexpr (kSense) sense();
      else control();
    } catch (...) {
      record_current_fault(kSense);  // zero cost unless thrown
      ok = false;
    }
  }
  in.clear_changed();
  if (ok)
    for (EdgeCopy* e : out_[kOut]) e->run();
  out.clear_changed();
}

inline void Module::run_sense() { run_phase<true>(); }
inline void Module::run_control() { run_phase<false>(); }

}  // namespace mca
