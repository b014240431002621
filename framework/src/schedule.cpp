// The phase runner (schedule.h): compiling a module's phase into steps and copies, and
// running them.
#include "schedule.h"

#include <cstring>

#include "mca/edge.h"
#include "mca/group.h"
#include "module_state.h"

namespace mca::detail {

uint32_t Schedule::add_copies(Phase& p, const Module& m, VectorKind from) {
  for (EdgeCopy* e : attached_edges(m, from)) {
    Copy c{};
    c.src_changed = e->source()->changed_flag();
    c.dst_changed = e->target()->changed_flag();
    c.n = uint32_t(e->size());
    if (e->cross_loop()) {
      p.slow.push_back(SlowCopy{nullptr, nullptr, e});
      c.slow = uint32_t(p.slow.size());
    } else if (e->contiguous()) {
      c.src = e->source()->data() + e->source_offset();
      c.dst = e->target()->mutable_data() + e->target_offset();
    } else {
      c.src = e->source()->data();
      c.dst = e->target()->mutable_data();
      p.slow.push_back(SlowCopy{e->source_index(), e->target_index(), nullptr});
      c.slow = uint32_t(p.slow.size());
    }
    p.copies.push_back(c);
  }
  return uint32_t(p.copies.size());
}

void Schedule::add(Module& m, bool sense, const CycleContext* ctx) {
  ctx_ = ctx;
  Phase& p = phase_[sense ? 0 : 1];
  const VectorKind in = sense ? VectorKind::kSI : VectorKind::kCI;
  const VectorKind out = sense ? VectorKind::kSO : VectorKind::kCO;
  const unsigned bit = sense ? 1u : 2u;
  Step st{&m, uint32_t(p.copies.size()), 0, 0, kHook};
  if (unfoldable(m, sense)) {
    // A group without an interface in this phase (no vectors, no edges of its own) needs no
    // entry or exit step: there is no flag to take or clear and nothing to copy.
    const bool bare = m.vec(in).empty() && m.vec(out).empty();
    st.kind = kEnter;
    st.post = st.end = add_copies(p, m, in);
    if (!bare || st.end != st.pre) p.steps.push_back(st);
    const Group& g = static_cast<const Group&>(m);
    for (Module* c : sense ? g.sense_order() : g.control_order())
      if (phases(*c) & bit) add(*c, sense, ctx);
    Step ex{&m, uint32_t(p.copies.size()), uint32_t(p.copies.size()), 0, kExit};
    ex.end = add_copies(p, m, out);
    if (!bare || ex.end != ex.post) p.steps.push_back(ex);
    return;
  }
  st.post = add_copies(p, m, in);
  st.end = add_copies(p, m, out);
  if (m.is_group()) {
    // Opaque: one step here; its hook runs a schedule of its children, compiled the same way.
    st.kind = kOpaque;
    Group& g = static_cast<Group&>(m);
    Schedule& own = ModuleState::schedule_of(g);
    own.clear(sense);
    for (Module* c : sense ? g.sense_order() : g.control_order())
      if (phases(*c) & bit) own.add(*c, sense, ctx);
    own.ctx_ = ctx;
  } else {
    st.kind = (ModuleState::of(m).hooks & bit) ? kHook : kEdges;
  }
  p.steps.push_back(st);
}

void Schedule::clear(bool sense) {
  Phase& p = phase_[sense ? 0 : 1];
  p.steps.clear();
  p.copies.clear();
  p.slow.clear();
}

namespace {
// Contiguous copies of source and target that do not overlap each other, without a call or a
// loop for the common small sizes: two fixed-size moves that overlap in the middle cover any
// n in [k, 2k] (the overlap is written twice, with the same values).
template <size_t k>
inline void copy_pair(double* d, const double* s, uint32_t n) {
  std::memcpy(d, s, k * sizeof(double));
  std::memcpy(d + n - k, s + n - k, k * sizeof(double));
}
inline void copy_doubles(double* d, const double* s, uint32_t n) {
  if (n >= 8) {
    if (n <= 16) return copy_pair<8>(d, s, n);
    std::memcpy(d, s, size_t(n) * sizeof(double));
  } else if (n >= 4) {
    copy_pair<4>(d, s, n);
  } else if (n >= 2) {
    copy_pair<2>(d, s, n);
  } else if (n == 1) {
    *d = *s;
  }
}
}  // namespace

// Mapped and cross-loop copies: out of line, so that the common contiguous copy keeps the
// step loop's registers.
[[gnu::noinline]] void Schedule::run_slow_copy(const Copy& c, const SlowCopy& x) {
  if (x.edge) {
    x.edge->run();  // cross-loop: into its mailbox
    return;
  }
  for (uint32_t k = 0; k < c.n; ++k) c.dst[x.dst_idx[k]] = c.src[x.src_idx[k]];
  *c.dst_changed = true;
}

template <bool kSense, bool kTimed>
void Schedule::run_steps(const Phase& p) const {
  constexpr VectorKind kIn = kSense ? VectorKind::kSI : VectorKind::kCI;
  constexpr VectorKind kOut = kSense ? VectorKind::kSO : VectorKind::kCO;
  const Copy* copies = p.copies.data();
  const SlowCopy* slow = p.slow.data();
  auto run_copies = [copies, slow](uint32_t b, uint32_t e) {
    for (; b != e; ++b) {
      const Copy& c = copies[b];
      if (!*c.src_changed) continue;
      if (c.slow == 0) {
        copy_doubles(c.dst, c.src, c.n);
        *c.dst_changed = true;
      } else {
        run_slow_copy(c, slow[c.slow - 1]);
      }
    }
  };
  for (const Step& st : p.steps) {
    Module* m = st.module;
    DataVector& in = m->vec(kIn);
    switch (st.kind) {
      case kEnter:
        ModuleState::input_changed(*m, kSense) = in.changed();
        run_copies(st.pre, st.post);
        break;
      case kExit:
        in.clear_changed();
        run_copies(st.post, st.end);
        m->vec(kOut).clear_changed();
        break;
      case kEdges:
        ModuleState::input_changed(*m, kSense) = in.changed();
        run_copies(st.pre, st.post);
        in.clear_changed();
        run_copies(st.post, st.end);
        m->vec(kOut).clear_changed();
        break;
      case kHook:
      case kOpaque: {
        ModuleState::input_changed(*m, kSense) = in.changed();
        run_copies(st.pre, st.post);
        bool ok = true;
        try {
          if constexpr (kSense) m->sense();
          else m->control();
        } catch (...) {
          record_current_fault(*m, kSense);  // zero cost unless thrown
          ok = false;
        }
        if constexpr (kTimed) {
          if (st.kind == kHook) {  // (an opaque group's children time themselves)
            const uint64_t t = hook_ticks();  // one clock read: the start was the previous hook's end
            HookStats& h = kSense ? ModuleState::of(*m).stats.sense : ModuleState::of(*m).stats.control;
            h.add(int64_t(t - ctx_->mark));
            ctx_->mark = t;
          }
        }
        in.clear_changed();
        if (ok) run_copies(st.post, st.end);
        m->vec(kOut).clear_changed();
        break;
      }
    }
  }
}

void Schedule::run(bool sense) const {
  const bool timed = ctx_ && ctx_->time_hooks;
  if (sense) {
    if (timed) run_steps<true, true>(phase_[0]);
    else run_steps<true, false>(phase_[0]);
  } else {
    if (timed) run_steps<false, true>(phase_[1]);
    else run_steps<false, false>(phase_[1]);
  }
}

}  // namespace mca::detail
