// Graph building: binding blackboard ports to boards (one writer each, types checked) and
// compiling the edge specs of every group into element copies, with every check an edge
// needs (direction, sizes, an input element written twice, cross-loop mailboxes).
#include <map>

#include "mca/part.h"
#include "mca/registry.h"
#include "module_state.h"
#include "part_internal.h"

namespace mca {

using detail::describe;
using detail::visit;

namespace {

// Throws the error of a second writer `p` (of `m`) of `board`, whose writer is already `first`
// (port `first_port`). A port a library added for the user is told where the user asked for it.
[[noreturn]] void two_writers(const BlackboardBase& board, Module& first, BlackboardPortBase* first_port, Module& m,
                              BlackboardPortBase* p, const SourceLocation& w) {
  Module* other = &first;
  BlackboardPortBase* other_port = first_port;
  const BlackboardPortBase* added = p;
  if (!added->writer_origin()) {
    added = other_port;
    other = &m;
    other_port = p;
  }
  if (const auto* o = added->writer_origin())
    throw ConfigError(o->where, o->who + ": blackboard '" + board.name() + "' already has a writer, " + describe(*other) +
                                    " (port '" + other_port->name() + "'); a blackboard has one writer" + o->advice);
  throw ConfigError(w.known() ? w : board.where,
                    "blackboard '" + board.name() + "' has two writers: " + describe(first) + " (port '" +
                        first_port->name() + "') and " + describe(m) + " (port '" + p->name() +
                        "'); a blackboard has one writer");
}

// A board's buffers for its readers, its writer and tools.
void allocate_board(const std::string& name, BlackboardBase& board, size_t readers) {
  try {
    board.allocate(readers + 1);  // +1 for tools
  } catch (const std::exception& e) {
    throw ConfigError(board.where, "blackboard '" + name + "' cannot allocate its " + std::to_string(readers + 4) +
                                       " buffers: " + e.what());
  }
}

// The element indices an edge copies, source `si` to target `di`: by its 'map', by common
// names ('match: names') or by the selections of its two ends (of one size).
void select_edge_elements(const EdgeSpec& spec, const Endpoint& from, const Endpoint& to, const DataVector& sv,
                          const DataVector& dv, const std::string& sname, const std::string& dname,
                          std::vector<uint32_t>& si, std::vector<uint32_t>& di) {
  const SourceLocation& w = spec.where;
  if (!spec.map.empty()) {
    if (from.has_selection || to.has_selection)
      throw ConfigError(w, "an edge with 'map' connects whole vectors; drop the element selection from '" +
                               (from.has_selection ? spec.from : spec.to) + "'");
    for (const auto& kv : spec.map) {
      si.push_back(detail::select_element(sv, kv.first, sname, w));
      di.push_back(detail::select_element(dv, kv.second, dname, w));
    }
  } else if (spec.match_names) {
    auto sel = detail::select_elements(sv, from, sname, w);
    for (uint32_t i : sel)
      if (auto j = dv.find(sv.element(i).name)) {
        si.push_back(i);
        di.push_back(uint32_t(*j));
      }
    if (si.empty())
      throw ConfigError(w, "'match: names' found no common element names between " + sname + " (" + sv.names() + ") and " +
                               dname + " (" + dv.names() + ")");
  } else {
    si = detail::select_elements(sv, from, sname, w);
    di = detail::select_elements(dv, to, dname, w);
    if (si.size() != di.size())
      throw ConfigError(w, "size mismatch: '" + spec.from + "' selects " + std::to_string(si.size()) + " element(s) (" +
                               sv.names() + ") but '" + spec.to + "' selects " + std::to_string(di.size()) + " (" +
                               dv.names() + ")");
  }
}

EdgeKind edge_kind(VectorKind from, VectorKind to) {
  const bool ss = is_sense_side(from), ds = is_sense_side(to);
  return ss ? (ds ? EdgeKind::kSense : EdgeKind::kSenseToControl) : (ds ? EdgeKind::kControlToSense : EdgeKind::kControl);
}

}  // namespace

void Part::bind_all() {
  std::map<BlackboardPortBase*, BlackboardBase*> bound;
  std::vector<std::string> board_names;
  for (const auto& kv : boards_) board_names.push_back(kv.first);
  const std::string known_boards = board_names.empty() ? "(none: declare them under 'blackboards:')" : join(board_names);
  for (const auto& b : bindings_) {
    Module* m = find(b.module);
    if (!m) throw ConfigError(b.where, "blackboard binding for unknown module '" + b.module + "'");
    BlackboardPortBase* port = m->find_port(b.port);
    if (!port) {
      std::vector<std::string> ports;
      for (auto* p : m->blackboard_ports()) ports.push_back(p->name());
      throw ConfigError(b.where, unknown_message("blackboard port", b.port, " of " + describe(*m), join(ports),
                                                 "(none: this module uses no blackboards)"));
    }
    BlackboardBase* board = blackboard(b.board);
    if (!board)
      throw ConfigError(b.where, unknown_message("blackboard", b.board, " for port '" + b.port + "' of " + describe(*m),
                                                 known_boards));
    bound[port] = board;
  }
  std::map<BlackboardBase*, std::pair<Module*, BlackboardPortBase*>> writers;
  std::map<BlackboardBase*, size_t> readers;
  std::map<BlackboardPortBase*, SourceLocation> port_where;
  for (const auto& b : bindings_)
    if (Module* m = find(b.module))
      if (auto* p = m->find_port(b.port)) port_where[p] = b.where;
  visit(root_, [&](Module& m) {
    for (BlackboardPortBase* p : m.blackboard_ports()) {
      BlackboardBase* board = nullptr;
      auto it = bound.find(p);
      if (it != bound.end()) board = it->second;
      else board = blackboard(p->name());  // default: the board named like the port
      SourceLocation w = port_where.count(p) ? port_where[p] : detail::location_of(m);
      if (!board) {
        if (!p->required()) continue;
        throw ConfigError(w, "blackboard port '" + p->name() + "' of " + describe(m) +
                                 " is not bound; add `blackboards: {" + p->name() +
                                 ": BOARD}` to the module; known boards: " + known_boards);
      }
      if (board->type() != p->type())
        throw ConfigError(w.known() ? w : board->where,
                          "blackboard '" + board->name() + "' holds '" + board->type_name() + "' but port '" + p->name() +
                              "' of " + describe(m) + " expects '" + registry().type_label(p->type()) + "'");
      if (p->is_writer()) {
        auto wit = writers.find(board);
        if (wit != writers.end()) two_writers(*board, *wit->second.first, wit->second.second, m, p, w);
        writers[board] = {&m, p};
        board->writer = m.path();
      } else {
        ++readers[board];
        board->readers.push_back(m.path());
      }
      p->bind(board);
    }
  });
  for (auto& kv : boards_) allocate_board(kv.first, *kv.second, readers[kv.second.get()]);
}

void Part::resolve_edges(Group& g) {
  const bool at_root = &g == &root_;
  std::map<std::pair<const DataVector*, uint32_t>, const EdgeSpec*>& written = written_;
  for (const EdgeSpec& spec : g.edge_specs()) {
    const SourceLocation& w = spec.where;
    Endpoint from = parse_endpoint(spec.from, w);
    Endpoint to = parse_endpoint(spec.to, w);
    if (at_root && ((from.path.size() == 1 && from.path[0] == "self") || (to.path.size() == 1 && to.path[0] == "self")))
      throw ConfigError(w, "edges between groups use full paths; the part itself has no vectors ('self')");
    Module& src = detail::walk(g, from.path, w, spec.from);
    Module& dst = detail::walk(g, to.path, w, spec.to);
    const bool src_self = &src == &g, dst_self = &dst == &g;
    if (src_self ? is_output(from.kind) : !is_output(from.kind))
      throw ConfigError(w, "edge source '" + spec.from + "' is " + (src_self ? "the group's output" : "an input") +
                               "; sources are outputs (so, co) of modules, or self.si / self.ci inside a group");
    if (dst_self ? !is_output(to.kind) : is_output(to.kind))
      throw ConfigError(w, "edge target '" + spec.to + "' is " + (dst_self ? "the group's input" : "an output") +
                               "; targets are inputs (si, ci) of modules, or self.so / self.co inside a group");
    const DataVector& sv = src.vec(from.kind);
    DataVector& dv = dst.vec(to.kind);
    const std::string sname = (src.path().empty() ? name_ : src.path()) + "." + to_string(from.kind);
    const std::string dname = (dst.path().empty() ? name_ : dst.path()) + "." + to_string(to.kind);
    std::vector<uint32_t> si, di;
    select_edge_elements(spec, from, to, sv, dv, sname, dname, si, di);
    if (si.empty()) throw ConfigError(w, "edge '" + spec.from + "' -> '" + spec.to + "' copies nothing: " + sname + " is empty");
    for (uint32_t j : di) {
      auto key = std::make_pair(static_cast<const DataVector*>(&dv), j);
      auto it = written.find(key);
      if (it != written.end())
        throw ConfigError(w, "element '" + dname + "." + dv.element(j).name + "' is written by two edges; the other is '" +
                                 it->second->from + "' -> '" + it->second->to + "' at " + it->second->where.str());
      written[key] = &spec;
    }
    EdgeInfo info;
    info.spec = spec;
    info.from_module = src.path();
    info.to_module = dst.path();
    info.from_kind = from.kind;
    info.to_kind = to.kind;
    info.kind = edge_kind(from.kind, to.kind);
    for (size_t k = 0; k < si.size(); ++k) info.elements.emplace_back(sv.element(si[k]).name, dv.element(di[k]).name);
    Loop* ls = loop_of(src);
    Loop* ld = loop_of(dst);
    info.from_loop = ls ? ls->name() : "";
    info.to_loop = ld ? ld->name() : "";
    auto copy = std::make_unique<EdgeCopy>(&sv, &dv, si, di);
    if (ls && ld && ls != ld) {
      copy->make_cross_loop();
      info.cross_loop = true;
      ld->add_incoming(copy.get());
    }
    detail::attach_edge(src, from.kind, copy.get());
    info.copy = copy.get();
    copies_.push_back(std::move(copy));
    edge_infos_.push_back(std::move(info));
  }
  for (const auto& c : g.children())
    if (auto* cg = dynamic_cast<Group*>(c.get())) resolve_edges(*cg);
}

}  // namespace mca
