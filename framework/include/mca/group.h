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

namespace mca {

namespace detail {
class Schedule;  // the phase runner (internal to the library)
}

std::string demangle(const char* mangled);
// Throws ConfigError unless `name` is an identifier and not a reserved word (si, so, ci, co, self).
void check_name(const std::string& name, const std::string& what, const SourceLocation& where);

class Group : public Module {
 public:
  Group();
  ~Group() override;
  bool is_group() const override { return true; }

  // ---- building (configuration time) -------------------------------------------------
  // Adds a child (name unique in the group, an identifier); returns it.
  Module& add(const std::string& name, std::unique_ptr<Module> m, const std::string& type_name,
              const SourceLocation& where = {});
  // Constructs a child of type M in place and returns it: Pid& pid = g.add<Pid>("pid");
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

  // ---- hooks (configure/start/stop of the children are called by the Part, each with
  //      its own error context) ------------------------------------------------------------
  // The children's sense phase (control(): their control phase), in order, with their edges.
  // A loop runs a plain Group's children itself; a subclass that overrides a hook (to do
  // something around its children) calls Group::sense() / Group::control() to run them.
  void sense() override;
  void control() override;

 private:
  friend struct detail::ModuleState;  // the framework sets the order and compiles the schedule

  std::vector<std::unique_ptr<Module>> children_;
  std::vector<SourceLocation> child_where_;
  std::unordered_map<std::string, size_t> index_;  // name -> index: lookups and duplicate checks in O(1)
  std::vector<EdgeSpec> edges_;
  std::vector<Module*> sense_order_, control_order_;
  std::unique_ptr<detail::Schedule> schedule_;  // an opaque group's children, compiled
};

}  // namespace mca
