// `mca modules`: every registered module type with its vectors, parameters and
// blackboard ports, and every blackboard type.
#include <ostream>

#include "commands.h"
#include "mca/registry.h"

namespace mca::tool {

void list_modules(std::ostream& out, const std::string& only) {
  const Registry& r = Registry::instance();
  bool any = false;
  for (const ModuleType* t : r.modules()) {
    if (!only.empty() && t->name != only) continue;
    any = true;
    out << t->name << " - " << t->description << "\n";
    std::unique_ptr<Module> m = r.create(*t, t->name);
    for (int k = 0; k < kVectorKinds; ++k) {
      const DataVector& v = m->vec(VectorKind(k));
      if (v.empty()) continue;
      out << "  " << to_string(VectorKind(k)) << ":";
      for (size_t i = 0; i < v.size(); ++i) {
        const ElementSpec& e = v.element(i);
        out << (i ? ", " : " ") << e.name;
        if (!e.unit.empty()) out << " [" << e.unit << "]";
      }
      out << "\n";
    }
    for (const ParameterBase* p : m->parameters()) {
      out << "  param " << p->name() << ": " << to_string(p->kind()) << " = " << p->default_text();
      if (!p->info().unit_.empty()) out << " " << p->info().unit_;
      std::string c = p->constraint_text();
      if (!c.empty()) out << " " << c;
      out << (p->is_runtime() ? " (runtime)" : " (static)");
      if (!p->info().description_.empty()) out << " - " << p->info().description_;
      out << "\n";
    }
    for (const BlackboardPortBase* b : m->blackboard_ports())
      out << "  blackboard " << b->name() << ": " << (b->is_writer() ? "writes " : "reads ") << r.type_label(b->type())
          << (b->required() ? "" : " (optional)") << (b->description().empty() ? "" : " - " + b->description()) << "\n";
  }
  if (!only.empty() && !any) throw ConfigError("unknown module type '" + only + "'; known: " + r.module_names());
  if (only.empty()) {
    out << "\nblackboard types:\n";
    for (const BlackboardType* b : r.blackboards()) out << "  " << b->name << " - " << b->description << "\n";
  }
}

}  // namespace mca::tool
