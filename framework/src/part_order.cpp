// Ordering: a stable topological sort of every group's children per phase, from the sense
// and control edges between them (constraints live at the lowest common ancestor); a cycle
// is an error that prints its whole path.
#include <algorithm>
#include <functional>
#include <map>
#include <set>

#include "mca/part.h"
#include "module_state.h"

namespace mca {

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
  // s before d at their lowest common ancestor, in the phases of `phases` (bit 0 sense, bit 1 control)
  auto add = [&](const Module* s, const Module* d, int phases, const std::string& text) {
    auto cs = chain_of(s), cd = chain_of(d);
    size_t k = 0;
    while (k < cs.size() && k < cd.size() && cs[k] == cd[k]) ++k;
    if (k == cs.size() || k == cd.size()) return;  // self edge of an enclosing group
    auto* lca = static_cast<const Group*>(cs[k - 1]);
    int from = -1, to = -1;
    for (size_t i = 0; i < lca->children().size(); ++i) {
      if (lca->children()[i].get() == cs[k]) from = int(i);
      if (lca->children()[i].get() == cd[k]) to = int(i);
    }
    for (int p = 0; p < 2; ++p)
      if (phases & (1 << p)) cons[p][lca].push_back(Constraint{from, to, text});
  };
  for (const EdgeInfo& e : edge_infos_) {
    if (e.cross_loop) continue;
    if (e.kind != EdgeKind::kSense && e.kind != EdgeKind::kControl) continue;
    const Module* s = e.from_module.empty() ? &root_ : find(e.from_module);
    const Module* d = e.to_module.empty() ? &root_ : find(e.to_module);
    // A module's own output into its own input in one phase (a.co -> a.ci, a.so -> a.si)
    // is a cycle of length one; self.ci -> self.co inside a group is a pass-through.
    if (s == d && is_output(e.from_kind) && !is_output(e.to_kind)) {
      const char* phase = e.kind == EdgeKind::kSense ? "sense" : "control";
      const Group* parent = s->parent();
      std::string label = !parent || parent == &root_ ? "part '" + name_ + "'" : "group '" + parent->path() + "'";
      throw ConfigError(e.spec.where, std::string("cycle in the ") + phase + " phase of " + label + ": " + e.spec.from +
                                          " -> " + e.spec.to + " -> " + s->name() +
                                          "; break it with a control->sense (CO -> SI) edge, which delays by one cycle, "
                                          "or regroup the modules");
    }
    add(s, d, e.kind == EdgeKind::kSense ? 1 : 2, e.spec.from + " -> " + e.spec.to);
  }
  // A blackboard's readers in the writer's loop run after the writer, in both phases (a module
  // may read or write in sense() or control()): they then see the data of the same cycle.
  // Readers in other loops take the newest version whenever they run.
  for (const auto& [name, board] : boards_) {
    const Module* w = board->writer.empty() ? nullptr : find(board->writer);
    if (!w) continue;
    for (const std::string& r : board->readers) {
      const Module* m = find(r);
      if (!m || m == w || loop_of(*m) != loop_of(*w)) continue;
      add(w, m, 3, "blackboard '" + name + "': " + w->path() + " writes, " + m->path() + " reads");
    }
  }
  std::function<void(Group&)> order = [&](Group& g) {
    std::string label = &g == &root_ ? "part '" + name_ + "'" : "group '" + g.path() + "'";
    auto so = order_children(g, cons[0][&g], "sense", label);
    auto co = order_children(g, cons[1][&g], "control", label);
    detail::ModuleState::set_order(g, std::move(so), std::move(co));
    for (const auto& c : g.children())
      if (auto* cg = dynamic_cast<Group*>(c.get())) order(*cg);
  };
  order(root_);
}

}  // namespace mca
