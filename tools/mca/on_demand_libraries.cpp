// Where `mca` finds the libraries it loads on demand: the installed library folder beside
// the executable (bin/../lib) when the file is there, else the build tree's file (both taken
// relative to the executable, so that no path of the build tree is built in).
#include <dlfcn.h>
#include <unistd.h>

#include <iostream>

#include "commands.h"
#include "mca/on_demand.h"
#include "mca/part_main.h"
#include "mca_on_demand_table.h"

namespace mca::tool {
namespace {

std::string locate(const char* file_name, const char* build_dir) {
  const std::string installed = beside_executable(std::string(kLibdirFromBindir) + "/" + file_name);
  return ::access(installed.c_str(), F_OK) == 0 ? installed : beside_executable(std::string(build_dir) + "/" + file_name);
}

}  // namespace

void add_on_demand_libraries() {
  for (OnDemandEntry& e : on_demand_table())
    add_on_demand_library(OnDemandLibrary{locate(e.file_name, e.build_dir), std::move(e.modules), std::move(e.blackboards)});
}

int run_vision_command(const std::string& name, int argc, char** argv) {
  const std::string path = locate(kVisionCommandsName, kVisionCommandsBuildDir);
  // RTLD_GLOBAL: the module libraries it pulls in register into the one registry, as plugins do.
  void* h = ::dlopen(path.c_str(), RTLD_NOW | RTLD_GLOBAL);
  if (!h) {
    const char* e = ::dlerror();
    std::cerr << "mca " << name << ": cannot load the vision commands library '" << path << "': " << (e ? e : "unknown error")
              << "\n";
    return 1;
  }
  using Entry = int (*)(const char*, int, char**);
  auto entry = reinterpret_cast<Entry>(::dlsym(h, "mca_vision_command"));
  if (!entry) {
    std::cerr << "mca " << name << ": '" << path << "' has no mca_vision_command\n";
    return 1;
  }
  return entry(name.c_str(), argc, argv);  // the handle stays open: the process ends soon
}

}  // namespace mca::tool
