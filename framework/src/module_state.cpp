// The framework's side of a module (module_state.h): identity and registration, planning
// which phases it has work in, and recording and printing its faults.
#include "module_state.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <stdexcept>

#include "schedule.h"

namespace mca::detail {

void ModuleState::set_identity(Module& m, std::string name, std::string path, std::string type_name, Group* parent) {
  m.name_ = std::move(name);
  m.path_ = std::move(path);
  m.type_name_ = std::move(type_name);
  m.parent_ = parent;
}

void ModuleState::add_parameter(Module& m, ParameterBase* p) {
  for (auto* q : m.params_)
    if (q->name() == p->name()) throw std::logic_error("module declares parameter '" + p->name() + "' twice");
  m.params_.push_back(p);
}

void ModuleState::add_port(Module& m, BlackboardPortBase* p) {
  for (auto* q : m.ports_)
    if (q->name() == p->name()) throw std::logic_error("module declares blackboard port '" + p->name() + "' twice");
  m.ports_.push_back(p);
}

void ModuleState::freeze_vectors(Module& m) {
  for (auto& v : m.vec_) v.freeze();
}

void ModuleState::set_order(Group& g, std::vector<Module*> sense, std::vector<Module*> control) {
  g.sense_order_ = std::move(sense);
  g.control_order_ = std::move(control);
}

Schedule& ModuleState::schedule_of(Group& g) {
  if (!g.schedule_) g.schedule_ = std::make_unique<Schedule>();
  return *g.schedule_;
}

// ---- faults: on the loop thread, counters and fixed buffers only - no allocation, no I/O.
// The message is printed later by print_fault_report() on a thread that is not real time.

void record_fault(Module& m, bool sense_phase, const char* what) {
  ModuleState& s = ModuleState::of(m);
  ++s.stats.faults;
  s.stats.last_fault.assign(what);
  const uint64_t n = s.stats.faults;
  FaultReport& r = s.report;
  if ((n & (n - 1)) == 0 && r.full.load(std::memory_order_acquire) == 0) {  // the 1st, 2nd, 4th, 8th, ...
    r.number = n;
    r.sense = sense_phase;
    r.text.assign(what);
    r.full.store(1, std::memory_order_release);
    const CycleContext* ctx = ModuleState::context(m);
    if (ctx && ctx->fault_reports) ctx->fault_reports->fetch_add(1, std::memory_order_release);
  }
}

void record_current_fault(Module& m, bool sense_phase) {
  try {
    throw;
  } catch (const std::exception& e) {
    record_fault(m, sense_phase, e.what());
  } catch (...) {
    record_fault(m, sense_phase, "unknown exception");
  }
}

bool print_fault_report(Module& m) {
  FaultReport& r = ModuleState::of(m).report;
  if (r.full.load(std::memory_order_acquire) == 0) return false;
  std::fprintf(stderr, "mca: module fault #%llu in %s.%s() [%s]: %s\n", (unsigned long long)r.number,
               m.path().c_str(), r.sense ? "sense" : "control", m.type_name().c_str(), r.text.c_str());
  r.full.store(0, std::memory_order_release);
  return true;
}

// ---- planning

namespace {
// Whether a class overrides a virtual hook, read from the vtable (Itanium C++ ABI, GCC and
// Clang): a pointer to a virtual member function holds the byte offset of its vtable slot
// (x86: 1 + offset; ARM: the offset, with the virtual flag in adj's low bit). On another ABI
// every hook counts as overridden, which only costs the empty calls.
template <class Pmf>
std::ptrdiff_t vtable_offset(Pmf pmf) {
  struct Rep {
    std::uintptr_t ptr;
    std::ptrdiff_t adj;
  };
  static_assert(sizeof(Pmf) == sizeof(Rep), "a pointer to member function is two words");
  Rep r;
  std::memcpy(&r, &pmf, sizeof r);
#if defined(__x86_64__) || defined(__i386__)
  return (r.ptr & 1u) ? std::ptrdiff_t(r.ptr - 1) : -1;
#elif defined(__aarch64__) || defined(__arm__)
  return (r.adj & 1) ? std::ptrdiff_t(r.ptr) : -1;
#else
  return -1;
#endif
}
const void* vtable_entry(const Module* m, std::ptrdiff_t offset) {
  const char* vtable;
  std::memcpy(&vtable, static_cast<const void*>(m), sizeof vtable);
  const void* f;
  std::memcpy(&f, vtable + offset, sizeof f);
  return f;
}
}  // namespace

bool implements(const Module& m, bool sense_hook) {
  static const std::ptrdiff_t sense_at = vtable_offset(&Module::sense), control_at = vtable_offset(&Module::control);
  static const Module plain;  // Module's own, empty hooks
  const std::ptrdiff_t at = sense_hook ? sense_at : control_at;
  if (at < 0) return true;
  return vtable_entry(&m, at) != vtable_entry(&plain, at);
}

bool same_hook_as(const Module& a, const Module& b, bool sense_hook) {
  static const std::ptrdiff_t sense_at = vtable_offset(&Module::sense), control_at = vtable_offset(&Module::control);
  const std::ptrdiff_t at = sense_hook ? sense_at : control_at;
  if (at < 0) return false;
  return vtable_entry(&a, at) == vtable_entry(&b, at);
}

bool unfoldable(const Module& m, bool sense) {
  static const Group plain;
  return m.is_group() && same_hook_as(m, plain, sense);
}

unsigned plan_phases(Module& m) {
  ModuleState& s = ModuleState::of(m);
  if (m.is_group()) {
    // a group runs a phase when one of its children has work in it, and always "calls" its
    // hook there (the hook runs the children)
    const Group& g = static_cast<const Group&>(m);
    unsigned any = 0;
    for (const auto& c : g.children()) any |= plan_phases(*c);
    s.hooks = 3;
    s.runs = static_cast<unsigned char>(any);
    return any;
  }
  const bool sense = implements(m, true), control = implements(m, false);
  s.hooks = static_cast<unsigned char>((sense ? 1u : 0u) | (control ? 2u : 0u));
  // a phase runs for its hook, or for its output edges when the other hook may write them
  const bool run_s = sense || (control && !s.out[int(VectorKind::kSO)].empty());
  const bool run_c = control || (sense && !s.out[int(VectorKind::kCO)].empty());
  s.runs = static_cast<unsigned char>((run_s ? 1u : 0u) | (run_c ? 2u : 0u));
  return s.runs;
}

}  // namespace mca::detail
