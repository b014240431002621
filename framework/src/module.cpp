#include "mca/module.h"

#include <cstdint>
#include <cstring>

#include <cstdio>
#include <exception>
#include <ostream>

#include "mca/edge.h"
#include "mca/group.h"

namespace mca {

TimePoint module_now(const Module* m) { return m ? m->now() : TimePoint(0); }

Module::Module() = default;
Module::~Module() = default;

void Module::register_parameter(ParameterBase* p) {
  for (auto* q : params_)
    if (q->name() == p->name())
      throw std::logic_error("module declares parameter '" + p->name() + "' twice");
  params_.push_back(p);
}

void Module::register_port(BlackboardPortBase* p) {
  for (auto* q : ports_)
    if (q->name() == p->name())
      throw std::logic_error("module declares blackboard port '" + p->name() + "' twice");
  ports_.push_back(p);
}

ParameterBase* Module::find_parameter(std::string_view name) const {
  for (auto* p : params_)
    if (p->name() == name) return p;
  return nullptr;
}

std::string Module::parameter_names() const {
  if (params_.empty()) return "(none: this module has no parameters)";
  std::string s;
  for (auto* p : params_) s += (s.empty() ? "" : ", ") + p->name();
  return s;
}

BlackboardPortBase* Module::find_port(std::string_view name) const {
  for (auto* p : ports_)
    if (p->name() == name) return p;
  return nullptr;
}

void Module::set_identity(std::string name, std::string path, std::string type_name, Group* parent) {
  name_ = std::move(name);
  path_ = std::move(path);
  type_name_ = std::move(type_name);
  parent_ = parent;
}

void Module::freeze_vectors() {
  for (auto& v : vec_) v.freeze();
}

void FaultText::assign(const char* s) {
  size_t i = 0;
  if (s)
    for (; i + 1 < kCapacity && s[i]; ++i) text[i] = s[i];
  text[i] = 0;
}

std::ostream& operator<<(std::ostream& os, const FaultText& t) { return os << t.text; }

// On the loop thread: counters and fixed buffers only - no allocation, no I/O. The message
// is printed later by print_fault_report() on a thread that is not real time.
void Module::record_fault(bool sense_phase, const char* what) {
  ++stats_.faults;
  stats_.last_fault.assign(what);
  const uint64_t n = stats_.faults;
  if ((n & (n - 1)) == 0 && report_.full.load(std::memory_order_acquire) == 0) {  // the 1st, 2nd, 4th, 8th, ...
    report_.number = n;
    report_.sense = sense_phase;
    report_.text.assign(what);
    report_.full.store(1, std::memory_order_release);
    if (ctx_ && ctx_->fault_reports) ctx_->fault_reports->fetch_add(1, std::memory_order_release);
  }
}

bool Module::print_fault_report() {
  if (report_.full.load(std::memory_order_acquire) == 0) return false;
  std::fprintf(stderr, "mca: module fault #%llu in %s.%s() [%s]: %s\n", (unsigned long long)report_.number,
               path_.c_str(), report_.sense ? "sense" : "control", type_name_.c_str(), report_.text.c_str());
  report_.full.store(0, std::memory_order_release);
  return true;
}

void Module::record_current_fault(bool sense_phase) {
  try {
    throw;
  } catch (const std::exception& e) {
    record_fault(sense_phase, e.what());
  } catch (...) {
    record_fault(sense_phase, "unknown exception");
  }
}

bool Module::invoke_guarded(bool sense_phase) {
  try {
    if (sense_phase) sense();
    else control();
  } catch (const std::exception& e) {
    record_fault(sense_phase, e.what());
    return false;
  } catch (...) {
    record_fault(sense_phase, "unknown exception");
    return false;
  }
  return true;
}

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

bool Module::implements(bool sense_hook) const {
  static const std::ptrdiff_t sense_at = vtable_offset(&Module::sense), control_at = vtable_offset(&Module::control);
  static const Module plain;  // Module's own, empty hooks
  const std::ptrdiff_t at = sense_hook ? sense_at : control_at;
  if (at < 0) return true;
  return vtable_entry(this, at) != vtable_entry(&plain, at);
}

bool Module::same_hook_as(const Module& other, bool sense_hook) const {
  static const std::ptrdiff_t sense_at = vtable_offset(&Module::sense), control_at = vtable_offset(&Module::control);
  const std::ptrdiff_t at = sense_hook ? sense_at : control_at;
  if (at < 0) return false;
  return vtable_entry(this, at) == vtable_entry(&other, at);
}

unsigned Module::plan_phases() {
  const bool s = implements(true), c = implements(false);
  hooks_ = static_cast<unsigned char>((s ? 1u : 0u) | (c ? 2u : 0u));
  // a phase runs for its hook, or for its output edges when the other hook may write them
  const bool run_s = s || (c && !out_[int(VectorKind::kSO)].empty());
  const bool run_c = c || (s && !out_[int(VectorKind::kCO)].empty());
  runs_ = static_cast<unsigned char>((run_s ? 1u : 0u) | (run_c ? 2u : 0u));
  return runs_;
}

bool Module::invoke_timed(bool sense_phase) {
  if (is_group()) return invoke_guarded(sense_phase);  // a group's time is its children's
  bool ok = invoke_guarded(sense_phase);
  HookStats& hs = sense_phase ? stats_.sense : stats_.control;
  const uint64_t end = hook_ticks();  // one clock read: the start was the previous hook's end
  hs.add(int64_t(end - ctx_->mark));
  ctx_->mark = end;
  return ok;
}

}  // namespace mca
