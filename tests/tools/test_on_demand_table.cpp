// The table of module libraries `mca` loads on demand (tools/CMakeLists.txt reads it from
// their sources) against what the libraries register when they are loaded: every type of a
// listed library is listed under it, and no listed name is missing or under another library.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "mca/registry.h"
#include "mca_on_demand_table.h"

namespace {

std::string file_name(const std::string& path) { return path.substr(path.find_last_of('/') + 1); }

// library file name -> the names it registers, from the registry (modules or blackboards)
template <class Types>
std::map<std::string, std::set<std::string>> registered(const Types& types, const std::set<std::string>& libraries) {
  std::map<std::string, std::set<std::string>> by_library;
  for (const auto* t : types)
    if (libraries.count(file_name(t->library))) by_library[file_name(t->library)].insert(t->name);
  return by_library;
}

TEST(OnDemandTable, ListsWhatEachLibraryRegisters) {
  const auto table = mca::tool::on_demand_table();
  ASSERT_GE(table.size(), 8u);
  std::set<std::string> libraries;
  std::map<std::string, std::set<std::string>> modules, boards;
  for (const auto& e : table) {
    EXPECT_TRUE(libraries.insert(e.file_name).second) << e.file_name << " is listed twice";
    modules[e.file_name].insert(e.modules.begin(), e.modules.end());
    if (!e.blackboards.empty()) boards[e.file_name].insert(e.blackboards.begin(), e.blackboards.end());
  }
  const mca::Registry& r = mca::Registry::instance();
  auto reg_modules = registered(r.modules(), libraries);
  for (const auto& lib : libraries) EXPECT_EQ(modules[lib], reg_modules[lib]) << "module types of " << lib;
  EXPECT_EQ(boards, registered(r.blackboards(), libraries)) << "blackboard types";
  // the table is not empty where it matters: the axis part's types, the vision boards
  EXPECT_TRUE(modules["libmcakit_sim_axis.so.0"].count("sim.Axis1D"));
  EXPECT_TRUE(modules["libmcakit_control.so.0"].count("control.Pid"));
  EXPECT_TRUE(boards["libmcakit_vision.so.0"].count("image"));
}

}  // namespace
