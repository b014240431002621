// Group: a module made of modules and edges, nested freely. Its sense() runs the children's
// sense() in an order derived from the sense edges (a topological sort, declaration order
// among independent children); control() likewise from the control edges. The order is
// computed once when the part is built; a cycle is a configuration error that lists the
// whole path. A group's own vectors are its interface: `self.si` / `self.ci` feed its
// children, `self.so` / `self.co` collect their results.
#pragma once
#include <memory>
#include <string>
#include <string_view>
#include <typeinfo>
#include <unordered_map>
#include <vector>

#include "mca/edge.h"  // EdgeSpec
#include "mca/error.h"
#include "mca/module.h"
#include "mca/module_phase.h"  // the children's phases, their edge copies inlined

namespace mca {

std::string demangle(const char* mangled);
// Throws ConfigError unless `name` is an identifier and not a reserved word (si, so, ci, co, self).
void check_name(const std::string& name, const std::string& what, const SourceLocation& where);

class Group : public Module {
 public:
  Group() = default;
  bool is_group() const override { return true; }

  // ---- building (configuration time) -------------------------------------------------
  // Adds a child (name unique in the group, an identifier); returns it.
  Module& add(const std::string& name, std::unique_ptr<Module> m, const std::string& type_name,
              const SourceLocation& where = {});
  // Constructs a child of type M in place: g.add<Pid>("pid").kp.set_text("2").
  template <class M, class... Args>
  M& add(const std::string& name, Args&&... args) {
    auto p = std::make_unique<M>(std::forward<Args>(args)...);
    M& ref = *p;
    add(name, std::move(p), demangle(typeid(M).name()));
    return ref;
  }
  Group& add_group(const std::string& name, const SourceLocation& where = {});  // a nested group
  // Edges between children, paths relative to this group ("a.so.x", "self.si"); resolved
  // and checked when the part is built.
  void connect(EdgeSpec spec) { edges_.push_back(std::move(spec)); }
  void connect(const std::string& from, const std::string& to) { edges_.push_back(EdgeSpec{from, to, {}, false, {}}); }
  // Declares the group's own interface vector (self.si, self.so, ...).
  void declare_interface(VectorKind k, std::vector<ElementSpec> elements) { declare(k, std::move(elements)); }

  const std::vector<std::unique_ptr<Module>>& children() const { return children_; }  // declaration order
  Module* child(std::string_view name) const;  // nullptr if none
  size_t index_of(std::string_view name) const;  // its index in children(), or children().size()
  std::string child_names() const;             // "a, b" for messages
  const SourceLocation& child_where(size_t i) const { return child_where_[i]; }
  const std::vector<EdgeSpec>& edge_specs() const { return edges_; }

  // The order of the children per phase, computed once by Part::build().
  const std::vector<Module*>& sense_order() const { return sense_order_; }
  const std::vector<Module*>& control_order() const { return control_order_; }
  // The children with work in each phase, in order (after plan_phases()).
  const std::vector<Module*>& sense_run() const { return sense_run_; }
  const std::vector<Module*>& control_run() const { return control_run_; }
  void set_order(std::vector<Module*> sense, std::vector<Module*> control) {
    sense_order_ = std::move(sense);
    control_order_ = std::move(control);
    sense_run_ = sense_order_;  // until plan_phases()
    control_run_ = control_order_;
  }

  // ---- hooks (configure/start/stop of the children are called by the Part, each with
  //      its own error context) ------------------------------------------------------------
  void sense() override {
    for (Module* m : sense_run_) m->run_sense();
  }
  void control() override {
    for (Module* m : control_run_) m->run_control();
  }
  // The children with work in each phase, in order (see Module::plan_phases); the group
  // runs a phase when one of them does.
  unsigned plan_phases() override {
    sense_run_.clear();
    control_run_.clear();
    unsigned any = 0;
    for (Module* m : sense_order_)
      if (m->plan_phases() & 1u) sense_run_.push_back(m);
    for (Module* m : control_order_)
      if (m->phases() & 2u) control_run_.push_back(m);
    if (!sense_run_.empty()) any |= 1u;
    if (!control_run_.empty()) any |= 2u;
    set_phases(any);
    return any;
  }

 private:
  std::vector<std::unique_ptr<Module>> children_;
  std::vector<SourceLocation> child_where_;
  std::unordered_map<std::string, size_t> index_;  // name -> index: lookups and duplicate checks in O(1)
  std::vector<EdgeSpec> edges_;
  std::vector<Module*> sense_order_, control_order_;
  std::vector<Module*> sense_run_, control_run_;  // the children with work in each phase
};

}  // namespace mca
