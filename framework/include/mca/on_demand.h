// On-demand module libraries: a program that does not link its module libraries (the `mca`
// tool: its --help, check and mcap commands must not pay for loading the vision stack) lists
// them here with the module and blackboard type names each registers; the config loader
// loads a library the first time a config names one of its types (load_plugin()).
//   mca::add_on_demand_library({"/usr/lib/libmcakit_control.so.0", {"control.Pid"}, {}});
// Only the global registry (Registry::instance()) loads on demand: a library registers there.
#pragma once
#include <string>
#include <vector>

namespace mca {

struct OnDemandLibrary {
  std::string path;                      // the shared library's file (load_plugin)
  std::vector<std::string> modules;      // module type names it registers
  std::vector<std::string> blackboards;  // blackboard type names it registers
};

void add_on_demand_library(OnDemandLibrary library);
// Loads the library that lists module type `name` (the blackboard type when `blackboard`);
// a name no library lists loads every library (an unknown name's message then lists every
// type). Returns whether anything was loaded; throws like load_plugin().
bool load_on_demand(const std::string& name, bool blackboard);
// Loads every listed library not loaded yet (`mca modules`); returns whether any was.
bool load_all_on_demand();

}  // namespace mca
