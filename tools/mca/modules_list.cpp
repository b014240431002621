// `mca modules`: every registered module type with its vectors, parameters and blackboard
// ports, and every blackboard type - as text, or as the Markdown of docs/modules.md.
// Each type is instantiated alone with its defaults; a type whose constructor fails is
// reported (with the reason) and makes the command exit 1, the others are still listed.
#include <ostream>

#include "commands.h"
#include "mca/registry.h"

namespace mca::tool {

namespace {

// One row per element, or one row per declared block of more than one element.
struct Row {
  std::string name, unit, default_text, description;
};

std::vector<Row> rows_of(const DataVector& v) {
  std::vector<Row> rows;
  size_t b = 0;
  for (size_t i = 0; i < v.size();) {
    while (b < v.blocks().size() && v.blocks()[b].offset < i) ++b;
    if (b < v.blocks().size() && v.blocks()[b].offset == i) {
      const BlockSpec& bs = v.blocks()[b];
      const ElementSpec& first = v.element(i);
      const ElementSpec& last = v.element(i + bs.size - 1);
      rows.push_back(Row{first.name + " .. " + last.name, first.unit, format_param(first.default_value),
                         "block '" + bs.name + "' of " + std::to_string(bs.size) + " elements" +
                             (first.description.empty() ? "" : ": " + first.description)});
      i += bs.size;
      continue;
    }
    const ElementSpec& e = v.element(i);
    rows.push_back(Row{e.name, e.unit, format_param(e.default_value), e.description});
    ++i;
  }
  return rows;
}

std::string md(const std::string& s) {  // a table cell: pipes escaped, no newlines
  std::string out;
  for (char c : s) {
    if (c == '|') out += "\\|";
    else out += c == '\n' ? ' ' : c;
  }
  return out;
}

void text_type(std::ostream& out, const Registry& r, const ModuleType& t, const Module& m) {
  out << t.name << " - " << t.description << "\n";
  for (int k = 0; k < kVectorKinds; ++k) {
    const DataVector& v = m.vec(VectorKind(k));
    if (v.empty()) continue;
    out << "  " << to_string(VectorKind(k)) << ":";
    bool first = true;
    for (const Row& row : rows_of(v)) {
      out << (first ? " " : ", ") << row.name;
      if (!row.unit.empty()) out << " [" << row.unit << "]";
      first = false;
    }
    out << "\n";
  }
  for (const ParameterBase* p : m.parameters()) {
    out << "  param " << p->name() << ": " << to_string(p->kind()) << " = " << p->default_text();
    if (!p->info().unit_.empty()) out << " " << p->info().unit_;
    std::string c = p->constraint_text();
    if (!c.empty()) out << " " << c;
    out << (p->is_runtime() ? " (runtime)" : " (static)");
    if (p->info().file_) out << " (file)";
    if (!p->info().description_.empty()) out << " - " << p->info().description_;
    out << "\n";
  }
  for (const BlackboardPortBase* b : m.blackboard_ports())
    out << "  blackboard " << b->name() << ": " << (b->is_writer() ? "writes " : "reads ") << r.type_label(b->type())
        << (b->required() ? "" : " (optional)") << (b->description().empty() ? "" : " - " + b->description()) << "\n";
}

void markdown_type(std::ostream& out, const Registry& r, const ModuleType& t, const Module& m) {
  out << "## " << t.name << "\n\n" << t.description << "\n\n";
  static const char* kVectorTitle[] = {"SI (sensor input)", "SO (sensor output)", "CI (controller input)",
                                       "CO (controller output)"};
  bool any_vector = false;
  for (int k = 0; k < kVectorKinds; ++k) {
    const DataVector& v = m.vec(VectorKind(k));
    if (v.empty()) continue;
    if (!any_vector) out << "| vector | element | unit | default | description |\n|---|---|---|---|---|\n";
    any_vector = true;
    for (const Row& row : rows_of(v))
      out << "| " << kVectorTitle[k] << " | `" << md(row.name) << "` | " << md(row.unit) << " | " << row.default_text
          << " | " << md(row.description) << " |\n";
  }
  if (!any_vector) out << "No data vector elements (their layout may depend on static parameters: see configure()).\n";
  out << "\n";
  if (!m.parameters().empty()) {
    out << "| parameter | type | default | unit | range | changes | description |\n|---|---|---|---|---|---|---|\n";
    for (const ParameterBase* p : m.parameters())
      out << "| `" << p->name() << "` | " << to_string(p->kind()) << (p->info().file_ ? " (file)" : "") << " | `"
          << md(p->default_text()) << "` | " << md(p->info().unit_) << " | " << md(p->constraint_text()) << " | "
          << (p->is_runtime() ? "runtime" : "static") << " | " << md(p->info().description_) << " |\n";
    out << "\n";
  }
  if (!m.blackboard_ports().empty()) {
    out << "| blackboard port | access | type | description |\n|---|---|---|---|\n";
    for (const BlackboardPortBase* b : m.blackboard_ports())
      out << "| `" << b->name() << "` | " << (b->is_writer() ? "writes" : "reads") << (b->required() ? "" : " (optional)")
          << " | " << r.type_label(b->type()) << " | " << md(b->description()) << " |\n";
    out << "\n";
  }
}

}  // namespace

int list_modules(std::ostream& out, std::ostream& err, const std::string& only, bool markdown) {
  const Registry& r = Registry::instance();
  bool any = false;
  int rc = 0;
  if (markdown)
    out << "# Module reference\n\n"
        << "Every module type of mcakit with its data vector elements, parameters and blackboard ports, as\n"
        << "`mca modules --markdown` prints them. Generated; do not edit: run\n"
        << "`build/tools/mca modules --markdown > docs/modules.md` after changing a module\n"
        << "(the test `docs.ModuleReferenceIsCurrent` fails until you do).\n\n"
        << "Element defaults are the values before anything arrives. Parameters marked *runtime* may change\n"
        << "while the part runs (applied at the next cycle boundary); *static* ones only in the config or\n"
        << "with `--set`. Relative paths in *file* parameters are taken against the config file's directory.\n\n";
  for (const ModuleType* t : r.modules()) {
    if (!only.empty() && t->name != only) continue;
    any = true;
    std::unique_ptr<Module> m;
    try {
      m = r.create(*t, t->name);
    } catch (const ConfigError& e) {
      err << "mca modules: " << e.what() << " [" << t->library << "]\n";
      rc = 1;
      continue;
    }
    if (markdown) markdown_type(out, r, *t, *m);
    else text_type(out, r, *t, *m);
  }
  if (!only.empty() && !any) throw ConfigError(unknown_message("module type", only, "", r.module_names()));
  if (only.empty()) {
    out << (markdown ? "## Blackboard types\n\n| type | description |\n|---|---|\n" : "\nblackboard types:\n");
    for (const BlackboardType* b : r.blackboards())
      out << (markdown ? "| `" + b->name + "` | " + md(b->description) + " |" : "  " + b->name + " - " + b->description)
          << "\n";
  }
  for (const auto& c : r.conflicts()) {
    err << "mca modules: " << c << "\n";
    rc = 1;
  }
  return rc;
}

}  // namespace mca::tool
