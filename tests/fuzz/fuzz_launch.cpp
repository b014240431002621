// Fuzz target: launch files of `mca launch` (load_launch_file). Only mca::ConfigError is
// expected; a file it accepts names at least one part, each with a program to run.
#include "fuzz_util.h"
#include "launch_file.h"
#include "mca/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mca::fuzz::write_input("launch.yaml", data, size);
  try {
    mca::tool::LaunchFile lf = mca::tool::load_launch_file(path, "/bin/true");
    if (lf.parts.empty()) mca::fuzz::broken("launch", "a launch file without parts was accepted");
    for (const auto& p : lf.parts)
      if (p.argv.empty() || p.name.empty()) mca::fuzz::broken("launch", "a part without a name or a program was accepted");
  } catch (const mca::ConfigError&) {
  } catch (const std::exception& e) {
    mca::fuzz::unexpected("launch", &e);
  } catch (...) {
    mca::fuzz::unexpected("launch", nullptr);
  }
  return 0;
}
