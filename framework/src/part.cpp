#include "mca/part.h"

#include <pthread.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <iomanip>
#include <map>
#include <ostream>
#include <set>
#include <sstream>
#include <thread>

#include "mca/registry.h"

namespace mca {

Part::Part(std::string name) : name_(std::move(name)) { root_.set_identity(name_, "", "part", nullptr); }

Part::~Part() {
  try {
    if (running_) stop();
  } catch (...) {
  }
}

Loop& Part::add_loop(const std::string& name, LoopConfig config) {
  check_name(name, "loop", config.where);
  if (loop(name)) throw ConfigError(config.where, "duplicate loop name '" + name + "'");
  if (config.period <= Duration(0))
    throw ConfigError(config.where, "loop '" + name + "' needs a period > 0");
  if (config.priority < 0 || config.priority > 99)
    throw ConfigError(config.where, "loop '" + name + "' priority " + std::to_string(config.priority) +
                                        " is outside 0..99 (0 = normal scheduling, 1..99 = SCHED_FIFO)");
  int ncpu = int(std::thread::hardware_concurrency());
  if (config.cpu < -1 || (ncpu > 0 && config.cpu >= ncpu))
    throw ConfigError(config.where, "loop '" + name + "' cpu " + std::to_string(config.cpu) +
                                        " does not exist (this machine has CPUs 0.." + std::to_string(ncpu - 1) + ")");
  loops_.push_back(std::make_unique<Loop>(name, std::move(config)));
  return *loops_.back();
}

Loop* Part::loop(const std::string& name) const {
  for (const auto& l : loops_)
    if (l->name() == name) return l.get();
  return nullptr;
}

static std::string loop_names(const std::vector<std::unique_ptr<Loop>>& loops) {
  std::vector<std::string> n;
  for (const auto& l : loops) n.push_back(l->name());
  return n.empty() ? "(none: declare one under 'loops:')" : join(n);
}

Group& Part::add_group(const std::string& name, const std::string& loop_name, const SourceLocation& where) {
  if (!loop(loop_name))
    throw ConfigError(where, "unknown loop '" + loop_name + "' for group '" + name + "'; known: " + loop_names(loops_));
  Group& g = root_.add_group(name, where);
  group_loop_[name] = loop_name;
  return g;
}

void Part::add_blackboard(std::unique_ptr<BlackboardBase> board) {
  const std::string n = board->name();
  check_name(n, "blackboard", board->where);
  if (boards_.count(n))
    throw ConfigError(board->where, "duplicate blackboard '" + n + "' (first declared at " + boards_[n]->where.str() + ")");
  if (board->type_name().empty()) board->set_type_name(Registry::instance().type_label(board->type()));
  boards_[n] = std::move(board);
}

void Part::bind_blackboard(const std::string& module_path, const std::string& port, const std::string& board,
                           const SourceLocation& where) {
  bindings_.push_back(Binding{module_path, port, board, where});
}

void Part::set_initial_parameter(const std::string& path, const std::string& value, const SourceLocation& where) {
  initial_params_.emplace_back(path, value);
  initial_param_where_.push_back(where);
}

BlackboardBase* Part::blackboard(const std::string& name) const {
  auto it = boards_.find(name);
  return it == boards_.end() ? nullptr : it->second.get();
}

Module* Part::find(const std::string& path) const {
  const Module* cur = &root_;
  size_t start = 0;
  while (start <= path.size()) {
    size_t dot = path.find('.', start);
    std::string tok = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    auto* g = dynamic_cast<const Group*>(cur);
    if (!g) return nullptr;
    cur = g->child(tok);
    if (!cur) return nullptr;
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return const_cast<Module*>(cur);
}

// Walks a dotted path from `g`, throwing a ConfigError that names the known children.
static Module& walk(Group& g, const std::vector<std::string>& path, const SourceLocation& where,
                    const std::string& text) {
  if (path.size() == 1 && path[0] == "self") return g;
  Module* cur = &g;
  std::string so_far = g.path();
  for (const auto& tok : path) {
    auto* cg = dynamic_cast<Group*>(cur);
    if (!cg)
      throw ConfigError(where, "in '" + text + "': '" + cur->path() + "' is a module, not a group; it has no '" + tok + "' inside");
    Module* c = cg->child(tok);
    if (!c)
      throw ConfigError(where, "in '" + text + "': unknown module '" + tok + "' in " +
                                   (so_far.empty() ? std::string("the part") : "group '" + so_far + "'") +
                                   "; known: " + cg->child_names());
    cur = c;
    so_far = cur->path();
  }
  return *cur;
}

Module& Part::get(const std::string& path) const {
  std::vector<std::string> tok;
  size_t start = 0;
  while (true) {
    size_t dot = path.find('.', start);
    tok.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return walk(const_cast<Group&>(root_), tok, {}, path);
}

// Element index list of a selection in vector `v` (owned by `owner`, text for messages).
static std::vector<uint32_t> select(const DataVector& v, const Endpoint& ep, const std::string& vec_name,
                                    const SourceLocation& where) {
  std::vector<uint32_t> idx;
  if (!ep.has_selection) {
    for (size_t i = 0; i < v.size(); ++i) idx.push_back(uint32_t(i));
    return idx;
  }
  auto parse_index = [&](const std::string& s, size_t& out) {
    if (s.empty()) return false;
    for (char c : s)
      if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    out = size_t(std::stoul(s));
    return true;
  };
  for (const auto& item : ep.items) {
    size_t colon = item.find(':');
    if (colon != std::string::npos) {
      std::string a = item.substr(0, colon), b = item.substr(colon + 1);
      size_t lo = 0, hi = v.size();
      if ((!a.empty() && !parse_index(a, lo)) || (!b.empty() && !parse_index(b, hi)))
        throw ConfigError(where, "bad range '" + item + "' in '" + ep.text + "'; expected 'first:end' with indices (end excluded)");
      if (lo >= hi || hi > v.size())
        throw ConfigError(where, "range [" + item + "] is out of bounds for " + vec_name + " (size " +
                                     std::to_string(v.size()) + "; elements: " + v.names() + ")");
      for (size_t i = lo; i < hi; ++i) idx.push_back(uint32_t(i));
      continue;
    }
    size_t i;
    if (parse_index(item, i)) {
      if (i >= v.size())
        throw ConfigError(where, "index " + item + " is out of range for " + vec_name + " (size " +
                                     std::to_string(v.size()) + "; elements: " + v.names() + ")");
      idx.push_back(uint32_t(i));
      continue;
    }
    auto f = v.find(item);
    if (!f) throw ConfigError(where, "unknown element '" + item + "' of " + vec_name + "; known: " + v.names());
    idx.push_back(uint32_t(*f));
  }
  return idx;
}

static uint32_t element_index(const DataVector& v, const std::string& item, const std::string& vec_name,
                              const SourceLocation& where) {
  Endpoint ep;
  ep.has_selection = true;
  ep.items = {item};
  ep.text = vec_name + "." + item;
  auto idx = select(v, ep, vec_name, where);
  if (idx.size() != 1) throw ConfigError(where, "map entry '" + item + "' of " + vec_name + " must name one element");
  return idx[0];
}

const double* Part::element(const std::string& element_path) const {
  Endpoint ep = parse_endpoint(element_path, {});
  Module& m = walk(const_cast<Group&>(root_), ep.path, {}, element_path);
  const DataVector& v = m.vec(ep.kind);
  std::string vname = m.path() + "." + to_string(ep.kind);
  auto idx = select(v, ep, vname, {});
  if (!ep.has_selection || idx.size() != 1)
    throw ConfigError("'" + element_path + "' must name exactly one element, like 'group.module.so.position'");
  return v.data() + idx[0];
}

Loop* Part::loop_of(const Module& m) const {
  const Module* top = &m;
  while (top->parent() && top->parent() != &root_) top = top->parent();
  auto it = group_loop_.find(top->name());
  return it == group_loop_.end() ? nullptr : loop(it->second);
}

void Part::visit(Module& m, const std::function<void(Module&)>& fn) {
  fn(m);
  if (auto* g = dynamic_cast<Group*>(&m))
    for (const auto& c : g->children()) visit(*c, fn);
}

static std::string describe(const Module& m) {
  return "module '" + m.path() + "' (" + m.type_name() + ")";
}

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
      throw ConfigError(b.where, "unknown blackboard port '" + b.port + "' of " + describe(*m) + "; known: " +
                                     (ports.empty() ? std::string("(none: this module uses no blackboards)") : join(ports)));
    }
    BlackboardBase* board = blackboard(b.board);
    if (!board)
      throw ConfigError(b.where, "unknown blackboard '" + b.board + "' for port '" + b.port + "' of " + describe(*m) +
                                     "; known: " + known_boards);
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
      SourceLocation w = port_where.count(p) ? port_where[p] : SourceLocation{};
      if (!board) {
        if (!p->required()) continue;
        throw ConfigError(w, "blackboard port '" + p->name() + "' of " + describe(m) +
                                 " is not bound; add `blackboards: {" + p->name() +
                                 ": BOARD}` to the module; known boards: " + known_boards);
      }
      if (board->type() != p->type())
        throw ConfigError(w.known() ? w : board->where,
                          "blackboard '" + board->name() + "' holds '" + board->type_name() + "' but port '" + p->name() +
                              "' of " + describe(m) + " expects '" + Registry::instance().type_label(p->type()) + "'");
      if (p->is_writer()) {
        auto wit = writers.find(board);
        if (wit != writers.end())
          throw ConfigError(w.known() ? w : board->where,
                            "blackboard '" + board->name() + "' has two writers: " + describe(*wit->second.first) +
                                " (port '" + wit->second.second->name() + "') and " + describe(m) + " (port '" +
                                p->name() + "'); a blackboard has one writer");
        writers[board] = {&m, p};
        board->writer = m.path();
      } else {
        ++readers[board];
        board->readers.push_back(m.path());
      }
      p->bind(board);
    }
  });
  for (auto& kv : boards_) kv.second->allocate(readers[kv.second.get()] + 1);  // +1 for tools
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
    Module& src = walk(g, from.path, w, spec.from);
    Module& dst = walk(g, to.path, w, spec.to);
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
    if (!spec.map.empty()) {
      if (from.has_selection || to.has_selection)
        throw ConfigError(w, "an edge with 'map' connects whole vectors; drop the element selection from '" +
                                 (from.has_selection ? spec.from : spec.to) + "'");
      for (const auto& kv : spec.map) {
        si.push_back(element_index(sv, kv.first, sname, w));
        di.push_back(element_index(dv, kv.second, dname, w));
      }
    } else if (spec.match_names) {
      auto sel = select(sv, from, sname, w);
      for (uint32_t i : sel)
        if (auto j = dv.find(sv.element(i).name)) {
          si.push_back(i);
          di.push_back(uint32_t(*j));
        }
      if (si.empty())
        throw ConfigError(w, "'match: names' found no common element names between " + sname + " (" + sv.names() +
                                 ") and " + dname + " (" + dv.names() + ")");
    } else {
      si = select(sv, from, sname, w);
      di = select(dv, to, dname, w);
      if (si.size() != di.size())
        throw ConfigError(w, "size mismatch: '" + spec.from + "' selects " + std::to_string(si.size()) +
                                 " element(s) (" + sv.names() + ") but '" + spec.to + "' selects " +
                                 std::to_string(di.size()) + " (" + dv.names() + ")");
    }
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
    bool ss = is_sense_side(from.kind), ds = is_sense_side(to.kind);
    info.kind = ss ? (ds ? EdgeKind::kSense : EdgeKind::kSenseToControl) : (ds ? EdgeKind::kControlToSense : EdgeKind::kControl);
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
    src.attach_edge(from.kind, copy.get());
    info.copy = copy.get();
    copies_.push_back(std::move(copy));
    edge_infos_.push_back(std::move(info));
  }
  for (const auto& c : g.children())
    if (auto* cg = dynamic_cast<Group*>(c.get())) resolve_edges(*cg);
}

namespace {
struct Constraint {
  int from, to;
  std::string text;  // "a.so.x -> b.si.x"
};
}  // namespace

static std::vector<const Module*> chain_of(const Module* m) {
  std::vector<const Module*> c;
  for (; m; m = m->parent()) c.push_back(m);
  std::reverse(c.begin(), c.end());
  return c;
}

// Stable topological sort of a group's children; throws with the cycle's full path.
static std::vector<Module*> order_children(const Group& g, const std::vector<Constraint>& cons, const char* phase,
                                           const std::string& group_label) {
  const int n = int(g.children().size());
  std::vector<std::vector<const Constraint*>> out(size_t(n) + 0);
  std::vector<int> indeg(size_t(n), 0);
  std::set<std::pair<int, int>> seen;
  for (const auto& c : cons) {
    out[size_t(c.from)].push_back(&c);
    if (seen.insert({c.from, c.to}).second) ++indeg[size_t(c.to)];
  }
  std::set<int> ready;
  for (int i = 0; i < n; ++i)
    if (indeg[size_t(i)] == 0) ready.insert(i);
  std::vector<Module*> order;
  std::set<std::pair<int, int>> used;
  while (!ready.empty()) {
    int i = *ready.begin();
    ready.erase(ready.begin());
    order.push_back(g.children()[size_t(i)].get());
    for (const Constraint* c : out[size_t(i)])
      if (used.insert({c->from, c->to}).second && --indeg[size_t(c->to)] == 0) ready.insert(c->to);
  }
  if (int(order.size()) == n) return order;
  // A cycle remains among the nodes with indegree > 0: walk it.
  std::vector<int> state(size_t(n), 0);  // 0 new, 1 on stack, 2 done
  std::vector<const Constraint*> stack;
  std::vector<const Constraint*> cycle;
  std::function<bool(int)> dfs = [&](int u) -> bool {
    state[size_t(u)] = 1;
    for (const Constraint* c : out[size_t(u)]) {
      if (indeg[size_t(c->to)] == 0 && state[size_t(c->to)] == 0) continue;
      if (state[size_t(c->to)] == 1) {
        stack.push_back(c);
        auto it = std::find_if(stack.begin(), stack.end(), [&](const Constraint* e) { return e->from == c->to; });
        cycle.assign(it, stack.end());
        return true;
      }
      if (state[size_t(c->to)] == 0) {
        stack.push_back(c);
        if (dfs(c->to)) return true;
        stack.pop_back();
      }
    }
    state[size_t(u)] = 2;
    return false;
  };
  for (int i = 0; i < n && cycle.empty(); ++i)
    if (indeg[size_t(i)] > 0 && state[size_t(i)] == 0) dfs(i);
  std::string path;
  for (const Constraint* c : cycle) path += (path.empty() ? "" : " -> ") + c->text;
  std::string first = cycle.empty() ? "?" : g.children()[size_t(cycle.front()->from)]->name();
  path += " -> " + first;
  throw ConfigError(g.child_where(cycle.empty() ? 0 : size_t(cycle.front()->from)),
                    std::string("cycle in the ") + phase + " phase of " + group_label + ": " + path +
                        "; break it with a control->sense (CO -> SI) edge, which delays by one cycle, or regroup the modules");
}

void Part::order_groups() {
  std::map<const Group*, std::vector<Constraint>> cons[2];  // [0] sense, [1] control
  for (const EdgeInfo& e : edge_infos_) {
    if (e.cross_loop) continue;
    if (e.kind != EdgeKind::kSense && e.kind != EdgeKind::kControl) continue;
    const Module* s = e.from_module.empty() ? &root_ : find(e.from_module);
    const Module* d = e.to_module.empty() ? &root_ : find(e.to_module);
    auto cs = chain_of(s), cd = chain_of(d);
    size_t k = 0;
    while (k < cs.size() && k < cd.size() && cs[k] == cd[k]) ++k;
    if (k == cs.size() || k == cd.size()) continue;  // self edge of an enclosing group
    auto* lca = static_cast<const Group*>(cs[k - 1]);
    int from = -1, to = -1;
    for (size_t i = 0; i < lca->children().size(); ++i) {
      if (lca->children()[i].get() == cs[k]) from = int(i);
      if (lca->children()[i].get() == cd[k]) to = int(i);
    }
    cons[e.kind == EdgeKind::kSense ? 0 : 1][lca].push_back(Constraint{from, to, e.spec.from + " -> " + e.spec.to});
  }
  std::function<void(Group&)> order = [&](Group& g) {
    std::string label = &g == &root_ ? "part '" + name_ + "'" : "group '" + g.path() + "'";
    auto so = order_children(g, cons[0][&g], "sense", label);
    auto co = order_children(g, cons[1][&g], "control", label);
    g.set_order(std::move(so), std::move(co));
    for (const auto& c : g.children())
      if (auto* cg = dynamic_cast<Group*>(c.get())) order(*cg);
  };
  order(root_);
}

void Part::build() {
  if (built_) return;
  if (loops_.empty()) throw ConfigError("part '" + name_ + "' has no loops; declare one under 'loops:'");
  // 1. initial parameters
  for (size_t i = 0; i < initial_params_.size(); ++i) {
    const auto& [path, value] = initial_params_[i];
    const SourceLocation& w = initial_param_where_[i];
    size_t dot = path.rfind('.');
    if (dot == std::string::npos || dot == 0)
      throw ConfigError(w, "parameter path '" + path + "' must look like 'group.module.parameter'");
    std::string mpath = path.substr(0, dot), pname = path.substr(dot + 1);
    Module* m = find(mpath);
    if (!m) {
      std::vector<std::string> tok;
      size_t st = 0;
      while (true) {
        size_t d = mpath.find('.', st);
        tok.push_back(mpath.substr(st, d == std::string::npos ? std::string::npos : d - st));
        if (d == std::string::npos) break;
        st = d + 1;
      }
      walk(root_, tok, w, path);  // throws with known names
    }
    ParameterBase* p = m->find_parameter(pname);
    if (!p)
      throw ConfigError(w, "unknown parameter '" + pname + "' of " + describe(*m) + "; known: " + m->parameter_names());
    std::string err = p->set_text(value);
    if (!err.empty()) throw ConfigError(w, "parameter '" + pname + "' of " + describe(*m) + ": " + err);
  }
  // 2. blackboards
  bind_all();
  // 3. configure every module
  visit(root_, [&](Module& m) {
    if (&m == &root_) return;
    try {
      m.configure();
    } catch (const ConfigError& e) {
      throw ConfigError(e.where().known() ? e.where() : SourceLocation{}, describe(m) + ": " + e.message());
    } catch (const std::exception& e) {
      throw ConfigError(describe(m) + ": configure() failed: " + e.what());
    }
    m.freeze_vectors();
  });
  // 4. loops and contexts
  for (const auto& c : root_.children()) {
    Loop* l = loop(group_loop_[c->name()]);
    visit(*c, [&](Module& m) { m.set_context(&l->context()); });
  }
  // 5. edges and order
  resolve_edges(root_);
  order_groups();
  for (auto& l : loops_) {
    std::vector<Group*> so, co;
    for (Module* g : root_.sense_order())
      if (group_loop_[g->name()] == l->name()) so.push_back(static_cast<Group*>(g));
    for (Module* g : root_.control_order())
      if (group_loop_[g->name()] == l->name()) co.push_back(static_cast<Group*>(g));
    l->set_groups(std::move(so), std::move(co));
  }
  built_ = true;
}

void Part::start() {
  if (running_) return;
  build();
  visit(root_, [&](Module& m) {
    for (int k = 0; k < kVectorKinds; ++k) m.vec(VectorKind(k)).mark_changed();  // first cycle propagates all
  });
  visit(root_, [&](Module& m) {
    if (&m == &root_) return;
    try {
      m.start();
    } catch (const std::exception& e) {
      throw std::runtime_error(describe(m) + ": start() failed: " + e.what());
    }
  });
  running_ = true;
  for (auto& l : loops_) l->set_simulated(sim_clock_);
  if (sim_clock_) {
    sim_next_.assign(loops_.size(), sim_now_);
    return;
  }
  if (realtime_ && mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    rt_warning_ = std::string("mlockall not permitted (") + std::strerror(errno) + "); memory may be paged. ";
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  mask_saved_ = pthread_sigmask(SIG_BLOCK, &set, &saved_mask_) == 0;
  for (auto& l : loops_) {
    std::string w;
    l->start_thread(realtime_, &w);
    rt_warning_ += w;
  }
}

void Part::stop() {
  if (!running_) return;
  for (auto& l : loops_) l->request_stop();
  for (auto& l : loops_) l->join();
  running_ = false;
  std::vector<Module*> all;
  visit(root_, [&](Module& m) {
    if (&m != &root_) all.push_back(&m);
  });
  std::string failures;
  for (auto it = all.rbegin(); it != all.rend(); ++it) {
    try {
      (*it)->stop();
    } catch (const std::exception& e) {
      failures += describe(**it) + ": stop() failed: " + e.what() + "\n";
    }
  }
  if (mask_saved_) {
    pthread_sigmask(SIG_SETMASK, &saved_mask_, nullptr);
    mask_saved_ = false;
  }
  if (!failures.empty()) throw std::runtime_error(failures);
}

void Part::run_for(Duration d) {
  if (!running_) start();
  if (!sim_clock_) {
    TimePoint end = monotonic_now() + d;
    while (monotonic_now() < end && !any_loop_faulted())
      std::this_thread::sleep_for(std::min<Duration>(end - monotonic_now(), std::chrono::milliseconds(20)));
    return;
  }
  const TimePoint end = sim_now_ + d;
  for (;;) {
    int best = -1;
    for (size_t i = 0; i < loops_.size(); ++i) {
      if (sim_next_[i] >= end) continue;
      if (best < 0 || sim_next_[i] < sim_next_[size_t(best)] ||
          (sim_next_[i] == sim_next_[size_t(best)] && loops_[i]->config().priority > loops_[size_t(best)]->config().priority))
        best = int(i);
    }
    if (best < 0) break;
    sim_now_ = sim_next_[size_t(best)];
    loops_[size_t(best)]->run_cycle(sim_now_);
    sim_next_[size_t(best)] += loops_[size_t(best)]->config().period;
  }
  sim_now_ = end;
}

bool Part::any_loop_faulted() const {
  for (const auto& l : loops_)
    if (l->faulted()) return true;
  return false;
}

bool Part::run_until_signal(Duration limit) {
  if (!running_) start();
  if (sim_clock_) {
    run_for(limit);
    return true;
  }
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  const TimePoint deadline = limit > Duration(0) ? monotonic_now() + limit : TimePoint::max();
  for (;;) {
    if (any_loop_faulted()) return false;
    TimePoint now = monotonic_now();
    if (now >= deadline) return true;
    Duration wait = std::min<Duration>(deadline - now, std::chrono::milliseconds(50));
    timespec ts{time_t(wait.count() / 1000000000LL), long(wait.count() % 1000000000LL)};
    if (sigtimedwait(&set, nullptr, &ts) > 0) return true;
  }
}

std::string Part::set_parameter(const std::string& path, const std::string& value) {
  size_t dot = path.rfind('.');
  if (dot == std::string::npos) return "parameter path '" + path + "' must look like 'group.module.parameter'";
  Module* m = find(path.substr(0, dot));
  if (!m) return "unknown module '" + path.substr(0, dot) + "'";
  ParameterBase* p = m->find_parameter(path.substr(dot + 1));
  if (!p) return "unknown parameter '" + path.substr(dot + 1) + "' of " + describe(*m) + "; known: " + m->parameter_names();
  Command c;
  c.kind = Command::kParam;
  c.param = p;
  std::string err = p->parse(value, c.value);
  if (!err.empty()) return "parameter '" + p->name() + "' of " + describe(*m) + ": " + err;
  if (!running_) {
    p->apply(c.value);
    return "";
  }
  if (!p->is_runtime())
    return "parameter '" + p->name() + "' of " + describe(*m) +
           " is static: set it in the config or with --set before the part starts";
  Loop* l = loop_of(*m);
  if (!l || !l->commands().push(std::move(c))) return "the command queue of the module's loop is full; try again";
  return "";
}

std::string Part::set_value(const std::string& element_path, double value) {
  try {
    Endpoint ep = parse_endpoint(element_path, {});
    Module& m = walk(root_, ep.path, {}, element_path);
    DataVector& v = m.vec(ep.kind);
    auto idx = select(v, ep, m.path() + "." + to_string(ep.kind), {});
    if (!ep.has_selection || idx.size() != 1) return "'" + element_path + "' must name exactly one element";
    if (!running_) {
      v.set(idx[0], value);
      return "";
    }
    Command c;
    c.kind = Command::kValue;
    c.vec = &v;
    c.index = idx[0];
    c.number = value;
    Loop* l = loop_of(m);
    if (!l || !l->commands().push(std::move(c))) return "the command queue of the module's loop is full; try again";
    return "";
  } catch (const ConfigError& e) {
    return e.message();
  }
}

Observer& Part::observe(const std::string& loop_name, const std::vector<std::string>& elements, size_t capacity) {
  Loop* l = loop(loop_name);
  if (!l) throw ConfigError("unknown loop '" + loop_name + "'; known: " + loop_names(loops_));
  if (running_ && !sim_clock_) throw std::logic_error("add observers before the part starts");
  std::vector<Probe> probes;
  for (const auto& e : elements) {
    Endpoint ep = parse_endpoint(e, {});
    Module& m = walk(root_, ep.path, {}, e);
    if (loop_of(m) != l)
      throw ConfigError("element '" + e + "' belongs to loop '" + (loop_of(m) ? loop_of(m)->name() : "?") +
                        "', not '" + loop_name + "'");
    probes.push_back(Probe{e, element(e)});
  }
  observers_.push_back(std::make_unique<Observer>(std::move(probes), capacity));
  l->add_observer(observers_.back().get());
  return *observers_.back();
}

static std::string us(int64_t ns) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << double(ns) / 1000.0;
  return s.str();
}

void Part::print_summary(std::ostream& out) const {
  out << "=== part '" << name_ << "' summary (" << (sim_clock_ ? "simulated clock" : "real clock") << ") ===\n";
  out << std::left << std::setw(12) << "loop" << std::right << std::setw(10) << "period" << std::setw(10) << "cycles"
      << std::setw(10) << "overruns" << std::setw(9) << "missed" << std::setw(12) << "late max"
      << std::setw(11) << "wake p50" << std::setw(11) << "wake p99" << std::setw(11) << "wake max" << "\n";
  for (const auto& l : loops_) {
    const LoopStats& s = l->stats();
    out << std::left << std::setw(12) << l->name() << std::right << std::setw(10) << format_duration(l->config().period)
        << std::setw(10) << s.cycles << std::setw(10) << s.overruns << std::setw(9) << s.missed_periods;
    if (sim_clock_) {
      out << std::setw(12) << "-" << std::setw(11) << "-" << std::setw(11) << "-" << std::setw(11) << "-";
    } else {
      out << std::setw(10) << us(s.max_lateness_ns) << "us" << std::setw(9) << us(s.wakeup.quantile(0.5)) << "us"
          << std::setw(9) << us(s.wakeup.quantile(0.99)) << "us" << std::setw(9) << us(s.wakeup.max()) << "us";
    }
    out << (l->faulted() ? "  FAULTED (too many consecutive overruns)" : "") << "\n";
  }
  size_t cross = 0;
  for (const auto& e : edge_infos_) cross += e.cross_loop;
  out << "edges: " << edge_infos_.size() << " (" << cross << " cross-loop through mailboxes)\n";
  out << std::left << std::setw(34) << "module" << std::setw(22) << "type" << std::right << std::setw(13)
      << "sense mean" << std::setw(12) << "sense max" << std::setw(13) << "control mean" << std::setw(12)
      << "control max" << std::setw(8) << "faults" << "\n";
  std::function<void(const Module&)> row = [&](const Module& m) {
    if (auto* g = dynamic_cast<const Group*>(&m)) {
      for (const auto& c : g->children()) row(*c);
      return;
    }
    const ModuleStats& s = m.stats();
    auto mean = [](const HookStats& h) { return h.timed ? us(h.total_ns / int64_t(h.timed)) + "us" : std::string("-"); };
    auto mx = [](const HookStats& h) { return h.timed ? us(h.max_ns) + "us" : std::string("-"); };
    out << std::left << std::setw(34) << m.path() << std::setw(22) << m.type_name() << std::right << std::setw(13)
        << mean(s.sense) << std::setw(12) << mx(s.sense) << std::setw(13) << mean(s.control) << std::setw(12)
        << mx(s.control) << std::setw(8) << s.faults << "\n";
    if (s.faults) out << "    last fault: " << s.last_fault << "\n";
  };
  row(root_);
  for (const auto& kv : boards_)
    if (kv.second->dropped_writes())
      out << "blackboard '" << kv.first << "': " << kv.second->dropped_writes() << " writes dropped (readers held every slot)\n";
  if (!rt_warning_.empty()) out << "note: " << rt_warning_ << "\n";
}

}  // namespace mca
