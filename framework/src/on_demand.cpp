#include "mca/on_demand.h"

#include <algorithm>
#include <mutex>

#include "mca/registry.h"

namespace mca {
namespace {

struct Entry {
  OnDemandLibrary lib;
  bool loaded = false;
};

// Configuration-time state only: the loader runs before any loop starts.
std::mutex& libraries_mutex() {
  static std::mutex m;
  return m;
}
std::vector<Entry>& libraries() {
  static std::vector<Entry> v;
  return v;
}

bool load(Entry& e) {
  if (e.loaded) return false;
  e.loaded = true;  // a library that failed to load is not tried again
  load_plugin(e.lib.path);
  return true;
}

}  // namespace

void add_on_demand_library(OnDemandLibrary library) {
  std::lock_guard<std::mutex> lock(libraries_mutex());
  libraries().push_back(Entry{std::move(library), false});
}

bool load_on_demand(const std::string& name, bool blackboard) {
  std::lock_guard<std::mutex> lock(libraries_mutex());
  for (Entry& e : libraries()) {
    const auto& names = blackboard ? e.lib.blackboards : e.lib.modules;
    if (std::find(names.begin(), names.end(), name) != names.end() && load(e)) return true;
  }
  bool any = false;
  for (Entry& e : libraries()) any = load(e) || any;
  return any;
}

bool load_all_on_demand() {
  std::lock_guard<std::mutex> lock(libraries_mutex());
  bool any = false;
  for (Entry& e : libraries()) any = load(e) || any;
  return any;
}

}  // namespace mca
