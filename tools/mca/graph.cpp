// `mca graph`: Graphviz DOT of a part: groups as clusters (labelled with their loop),
// modules as nodes, edges labelled with element names; control edges dashed, one-cycle
// delay edges dotted, cross-loop mailboxes bold red.
#include <functional>
#include <ostream>
#include <set>

#include "commands.h"

namespace mca::tool {

static std::string node_id(const std::string& path) {
  std::string s = "n_";
  for (char c : path) s += (c == '.') ? '_' : c;
  return s;
}

// Escapes for a quoted DOT string; record labels also need their field characters escaped.
static std::string esc(const std::string& s, bool record = false) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\' || (record && (c == '{' || c == '}' || c == '|' || c == '<' || c == '>'))) o += '\\';
    o += c;
  }
  return o;
}

void write_dot(const Part& part, std::ostream& out) {
  std::set<std::string> io_nodes;  // groups that appear as edge endpoints
  for (const auto& e : part.edges()) {
    if (auto* m = part.find(e.from_module); m && m->is_group()) io_nodes.insert(e.from_module);
    if (auto* m = part.find(e.to_module); m && m->is_group()) io_nodes.insert(e.to_module);
  }
  out << "digraph \"" << esc(part.name()) << "\" {\n  rankdir=LR;\n  compound=true;\n"
      << "  node [shape=record, fontname=\"Helvetica\", fontsize=10];\n"
      << "  edge [fontname=\"Helvetica\", fontsize=9];\n";
  std::function<void(const Group&, int)> emit = [&](const Group& g, int depth) {
    std::string ind(size_t(depth * 2 + 2), ' ');
    for (const auto& c : g.children()) {
      if (auto* cg = dynamic_cast<const Group*>(c.get())) {
        out << ind << "subgraph cluster_" << node_id(cg->path()).substr(2) << " {\n";
        std::string label = cg->name();
        if (depth == 0)
          if (Loop* l = part.loop_of(*cg)) label += " (loop " + l->name() + ", " + format_duration(l->config().period) + ")";
        out << ind << "  label=\"" << esc(label) << "\"; style=rounded;\n";
        if (io_nodes.count(cg->path()))
          out << ind << "  " << node_id(cg->path()) << " [shape=ellipse, label=\"" << esc(cg->name()) << " io\"];\n";
        emit(*cg, depth + 1);
        out << ind << "}\n";
      } else {
        out << ind << node_id(c->path()) << " [label=\"{" << esc(c->name(), true) << "|" << esc(c->type_name(), true) << "}\"];\n";
      }
    }
  };
  emit(part.root(), 0);
  for (const auto& e : part.edges()) {
    out << "  " << node_id(e.from_module) << " -> " << node_id(e.to_module) << " [label=\""
        << to_string(e.from_kind) << "->" << to_string(e.to_kind) << ": " << esc(e.label());
    if (e.cross_loop) out << " (mailbox " << esc(e.from_loop) << "->" << esc(e.to_loop) << ")";
    out << "\"";
    if (e.cross_loop) out << ", color=red, penwidth=2, fontcolor=red";
    else if (e.kind == EdgeKind::kControl) out << ", style=dashed";
    else if (e.kind == EdgeKind::kControlToSense) out << ", style=dotted";
    else if (e.kind == EdgeKind::kSenseToControl) out << ", color=blue";
    out << "];\n";
  }
  for (const auto& kv : part.blackboards()) {
    const auto& b = *kv.second;
    std::string id = "bb_" + kv.first;
    out << "  " << id << " [shape=note, label=\"" << esc(kv.first) << "\\n(" << esc(b.type_name()) << ")\"];\n";
    if (!b.writer.empty()) out << "  " << node_id(b.writer) << " -> " << id << " [style=bold, arrowhead=vee];\n";
    for (const auto& r : b.readers) out << "  " << id << " -> " << node_id(r) << " [style=bold, arrowhead=vee];\n";
  }
  out << "}\n";
}

}  // namespace mca::tool
