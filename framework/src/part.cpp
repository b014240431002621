// Part: declaring loops, groups, blackboards and initial parameters, and build(), which
// runs the steps of graph building (part_graph.cpp), ordering (part_order.cpp) and
// configuration in order. Running: part_run.cpp; commands and observers: part_commands.cpp;
// the summary: part_summary.cpp; name resolution: resolve.cpp.
#include "mca/part.h"

#include <thread>

#include "mca/registry.h"
#include "module_state.h"
#include "part_internal.h"

namespace mca {

using detail::describe;
using detail::visit;

Part::Part(std::string name) : name_(std::move(name)) {
  detail::ModuleState::set_identity(root_, name_, "", "part", nullptr);
}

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

std::string Part::loop_names() const {
  std::vector<std::string> n;
  for (const auto& l : loops_) n.push_back(l->name());
  return n.empty() ? "(none: declare one under 'loops:')" : join(n);
}

Group& Part::add_group(const std::string& name, const std::string& loop_name, const SourceLocation& where) {
  if (!loop(loop_name))
    throw ConfigError(where, unknown_message("loop", loop_name, " for group '" + name + "'", loop_names()));
  Group& g = root_.add_group(name, where);
  group_loop_[name] = loop_name;
  return g;
}

void Part::add_blackboard(std::unique_ptr<BlackboardBase> board) {
  const std::string n = board->name();
  check_name(n, "blackboard", board->where);
  if (boards_.count(n))
    throw ConfigError(board->where, "duplicate blackboard '" + n + "' (first declared at " + boards_[n]->where.str() + ")");
  if (board->type_name().empty()) board->set_type_name(registry().type_label(board->type()));
  boards_[n] = std::move(board);
}

void Part::bind_blackboard(const std::string& module_path, const std::string& port, const std::string& board,
                           const SourceLocation& where) {
  bindings_.push_back(Binding{module_path, port, board, where});
}

void Part::set_initial_parameter(const std::string& path, const std::string& value, const SourceLocation& where,
                                 const std::string& base_dir) {
  initial_params_.push_back(InitialParameter{path, value, where, base_dir});
}

BlackboardBase* Part::blackboard(const std::string& name) const {
  auto it = boards_.find(name);
  return it == boards_.end() ? nullptr : it->second.get();
}

Module* Part::find(const std::string& path) const { return detail::find_path(root_, detail::split_path(path)); }

Module& Part::get(const std::string& path) const {
  return detail::walk(const_cast<Group&>(root_), detail::split_path(path), {}, path);
}

Loop* Part::loop_of(const Module& m) const {
  const Module* top = &m;
  while (top->parent() && top->parent() != &root_) top = top->parent();
  auto it = group_loop_.find(top->name());
  return it == group_loop_.end() ? nullptr : loop(it->second);
}

void Part::build() {
  if (built_) return;
  if (loops_.empty()) throw ConfigError("part '" + name_ + "' has no loops; declare one under 'loops:'");
  // 1. initial parameters ("group.module.param"), in the order given
  for (const InitialParameter& ip : initial_params_) {
    std::vector<std::string> tok = detail::split_path(ip.path);
    if (tok.size() < 2 || tok.front().empty())
      throw ConfigError(ip.where, "parameter path '" + ip.path + "' must look like 'group.module.parameter'");
    const std::string pname = tok.back();
    tok.pop_back();
    if (tok.size() == 1 && tok[0] == "self")
      throw ConfigError(ip.where, "parameter path '" + ip.path + "': the part has no parameters of its own ('self'); "
                                  "name a module, like 'group.module.parameter'");
    Module& m = detail::walk(root_, tok, ip.where, ip.path);
    detail::set_parameter_text(m, pname, ip.value, ip.where, ip.base_dir);
  }
  // 2. blackboards
  bind_all();
  // 3. configure every module
  visit(root_, [&](Module& m) {
    if (&m == &root_) return;
    // A failure names the module's line in the config (where its own error has none).
    try {
      m.configure();
    } catch (const ConfigError& e) {
      throw ConfigError(e.where().known() ? e.where() : detail::location_of(m), describe(m) + ": " + e.message());
    } catch (const std::exception& e) {
      throw ConfigError(detail::location_of(m), describe(m) + ": configure() failed: " + e.what());
    } catch (...) {
      throw ConfigError(detail::location_of(m), describe(m) + ": configure() threw an unknown exception");
    }
    detail::ModuleState::freeze_vectors(m);
  });
  // 4. loops and contexts
  for (const auto& c : root_.children()) {
    Loop* l = loop(group_loop_[c->name()]);
    visit(*c, [&](Module& m) { detail::ModuleState::set_context(m, &l->context()); });
  }
  // 5. edges and order
  resolve_edges(root_);
  order_groups();
  detail::plan_phases(root_);  // hooks a module does not override are not called; empty phases not run
  for (auto& l : loops_) {
    std::vector<Group*> so, co;
    for (Module* g : root_.sense_order())
      if (group_loop_[g->name()] == l->name() && (detail::phases(*g) & 1u)) so.push_back(static_cast<Group*>(g));
    for (Module* g : root_.control_order())
      if (group_loop_[g->name()] == l->name() && (detail::phases(*g) & 2u)) co.push_back(static_cast<Group*>(g));
    l->compile(std::move(so), std::move(co));
  }
  built_ = true;
}


const Registry& Part::registry() const { return registry_ ? *registry_ : Registry::instance(); }

}  // namespace mca
