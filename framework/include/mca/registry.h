// Registry: module types and blackboard types by dotted name, config sections by key. The only global mutable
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
#include "mca/config_section.h"
#include "mca/module.h"

namespace mca {

struct BoardCodec;  // mca/channel.h

struct ModuleType {
  std::string name;          // dotted type name, "tactile.Features"
  std::string description;   // one line
  std::function<std::unique_ptr<Module>()> make;  // may throw (use Registry::create)
  std::string library;       // the executable or shared library that registered it
};

struct BlackboardType {
  std::string name;
  std::string description;
  std::type_index type;
  std::function<std::unique_ptr<BlackboardBase>(const std::string& board, BlackboardOptions&)> make;
  // How its boards become channels (mca/channel.h) and messages; none: not exposed.
  std::shared_ptr<const BoardCodec> codec = nullptr;
  // More channels of the same boards (another message of the same snapshot, e.g. the plan's
  // 3-D scene beside its image annotations): topic /blackboards/<board>/<view's topic_suffix>.
  std::vector<std::shared_ptr<const BoardCodec>> views = {};
  std::string library = {};  // the executable or shared library that registered it (set on registration)
};

class Registry {
 public:
  static Registry& instance();
  // Registration (static initialisation of a library). A second type of the same name is
  // not taken: it is recorded as a conflict naming both libraries (see conflicts()).
  void add_module(ModuleType t);
  void add_blackboard(BlackboardType t);
  void add_section(ConfigSection s);  // mca/config_section.h
  // "type 'x.Y' is registered twice: by LIB1 and by LIB2", one per conflict; load_part()
  // and load_plugin() turn them into errors.
  const std::vector<std::string>& conflicts() const { return conflicts_; }
  // Makes a module of type `t`; an exception from its constructor becomes a ConfigError at
  // `where` naming `label` (the module's path) and the type. Configuration time only.
  std::unique_ptr<Module> create(const ModuleType& t, const std::string& label, const SourceLocation& where = {}) const;

  const ModuleType* find_module(const std::string& name) const;          // nullptr if none
  const BlackboardType* find_blackboard(const std::string& name) const;  // by config name
  const BlackboardType* find_blackboard(std::type_index t) const;        // by C++ type
  std::vector<const ModuleType*> modules() const;  // sorted by name
  std::vector<const BlackboardType*> blackboards() const;  // sorted by name
  const ConfigSection* find_section(const std::string& key) const;
  std::vector<const ConfigSection*> sections() const;  // sorted by key
  std::string module_names() const;      // "a.B, c.D" for messages
  std::string blackboard_names() const;  // likewise
  std::string type_label(std::type_index t) const;  // registered name, else the C++ type

 private:
  std::vector<ModuleType> modules_;
  std::vector<BlackboardType> blackboards_;
  std::vector<std::unique_ptr<ConfigSection>> sections_;  // stable addresses
  std::vector<std::string> conflicts_;
};

// Loads a shared library of modules (its static registrations run on load). Throws
// std::runtime_error when it cannot be loaded or registers a type name that exists already.
void load_plugin(const std::string& path);

namespace detail {
struct ModuleRegistrar {
  ModuleRegistrar(const char* name, const char* description, std::function<std::unique_ptr<Module>()> make);
};
// The file of the executable or shared library that holds `address` (dladdr).
std::string library_of(const void* address);
struct BlackboardRegistrar {
  BlackboardRegistrar(BlackboardType t);
};
template <class T>
std::unique_ptr<BlackboardBase> make_plain_board(const std::string& board, BlackboardOptions& opts) {
  opts.reject_unknown(board, {"type"});
  return std::make_unique<Blackboard<T>>(board);
}
}  // namespace detail

#ifndef MCA_CONCAT
#define MCA_CONCAT_INNER(a, b) a##b
#define MCA_CONCAT(a, b) MCA_CONCAT_INNER(a, b)
#endif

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
