#include "mca/module.h"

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

namespace {
std::atomic<uint64_t> g_fault_reports{0};
}

uint64_t fault_report_generation() { return g_fault_reports.load(std::memory_order_acquire); }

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
    g_fault_reports.fetch_add(1, std::memory_order_release);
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

bool Module::invoke_timed(bool sense_phase) {
  if (is_group()) return invoke_guarded(sense_phase);  // a group's time is its children's
  TimePoint t0 = monotonic_now();
  bool ok = invoke_guarded(sense_phase);
  HookStats& hs = sense_phase ? stats_.sense : stats_.control;
  int64_t ns = (monotonic_now() - t0).count();
  ++hs.timed;
  hs.total_ns += ns;
  if (ns > hs.max_ns) hs.max_ns = ns;
  return ok;
}

}  // namespace mca
