// Module's own API: what a module author and tools call (the framework's side of a module:
// module_state.cpp).
#include "mca/module.h"

#include <ostream>

#include "module_state.h"

namespace mca {

TimePoint module_now(const Module* m) { return m ? m->now() : TimePoint(0); }

Module::Module() : state_(std::make_unique<detail::ModuleState>()) {}
Module::~Module() = default;

const ModuleStats& Module::stats() const { return state_->stats; }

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

void FaultText::assign(const char* s) {
  size_t i = 0;
  if (s)
    for (; i + 1 < kCapacity && s[i]; ++i) text[i] = s[i];
  text[i] = 0;
}

std::ostream& operator<<(std::ostream& os, const FaultText& t) { return os << t.text; }

}  // namespace mca
