// Registry: module types and blackboard types by dotted name. The only global mutable
// state of the framework. Register with one line at namespace scope in the module's .cpp:
//   MCA_REGISTER_MODULE(mca::sim::AxisPlant, "sim.Axis1D", "1-D mass with damping: force in, position out");
//   MCA_REGISTER_BLACKBOARD_TYPE(mca::GraspList, "grasp_candidates", "planned grasp candidates");
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <typeindex>
#include <vector>

#include "mca/blackboard.h"
#include "mca/module.h"

namespace mca {

struct ModuleType {
  std::string name;
  std::string description;
  std::function<std::unique_ptr<Module>()> make;
};

struct BlackboardType {
  std::string name;
  std::string description;
  std::type_index type;
  std::function<std::unique_ptr<BlackboardBase>(const std::string& board, BlackboardOptions&)> make;
};

class Registry {
 public:
  static Registry& instance();
  void add_module(ModuleType t);
  void add_blackboard(BlackboardType t);
  const ModuleType* find_module(const std::string& name) const;
  const BlackboardType* find_blackboard(const std::string& name) const;
  const BlackboardType* find_blackboard(std::type_index t) const;
  std::vector<const ModuleType*> modules() const;  // sorted by name
  std::vector<const BlackboardType*> blackboards() const;
  std::string module_names() const;
  std::string blackboard_names() const;
  std::string type_label(std::type_index t) const;  // registered name, else the C++ type

 private:
  std::vector<ModuleType> modules_;
  std::vector<BlackboardType> blackboards_;
};

// Loads a shared library of modules (its static registrations run on load). Throws std::runtime_error.
void load_plugin(const std::string& path);

namespace detail {
struct ModuleRegistrar {
  ModuleRegistrar(const char* name, const char* description, std::function<std::unique_ptr<Module>()> make);
};
struct BlackboardRegistrar {
  BlackboardRegistrar(BlackboardType t);
};
template <class T>
std::unique_ptr<BlackboardBase> make_plain_board(const std::string& board, BlackboardOptions& opts) {
  opts.reject_unknown(board, {"type"});
  return std::make_unique<Blackboard<T>>(board);
}
}  // namespace detail

#define MCA_CONCAT_INNER(a, b) a##b
#define MCA_CONCAT(a, b) MCA_CONCAT_INNER(a, b)

#define MCA_REGISTER_MODULE(Type, name, description)                                        \
  namespace {                                                                               \
  const ::mca::detail::ModuleRegistrar MCA_CONCAT(mca_module_registrar_, __LINE__)(         \
      name, description, []() -> std::unique_ptr<::mca::Module> { return std::make_unique<Type>(); }); \
  }

#define MCA_REGISTER_BLACKBOARD_TYPE(Type, name, description)                               \
  namespace {                                                                               \
  const ::mca::detail::BlackboardRegistrar MCA_CONCAT(mca_board_registrar_, __LINE__)(      \
      ::mca::BlackboardType{name, description, std::type_index(typeid(Type)),               \
                            &::mca::detail::make_plain_board<Type>});                       \
  }

}  // namespace mca
