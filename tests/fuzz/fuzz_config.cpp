// Fuzz target: the part configuration loader with every module type of the tree linked,
// building the part (load_part with build = true). The input is the top-level config file,
// in a folder that also holds the tree's configs, calib/, scenes/ and frames/ (so includes
// and module file parameters resolve). Only mca::ConfigError is expected. Modules' default
// output folders are relative: tools/run-fuzz.sh runs the fuzzer in its artifact folder.
// Inputs naming "output_dir" are skipped: HeatMap and Overlay create that folder when
// configured, and a fuzzed absolute path would create folders anywhere.
#include <filesystem>

#include "fuzz_util.h"
#include "mca/config.h"
#include "mca/error.h"

namespace fs = std::filesystem;

namespace {

bool setup() {
  const std::string& dir = mca::fuzz::work_dir();
  const fs::path config = fs::path(MCA_SOURCE_DIR) / "config";
  for (const auto& e : fs::directory_iterator(config)) {
    std::error_code ec;
    fs::create_symlink(e.path(), fs::path(dir) / e.path().filename(), ec);
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool ready = setup();
  (void)ready;
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (text.find("output_dir") != std::string::npos || text.find("output\\") != std::string::npos) return 0;
  const std::string path = mca::fuzz::write_input("fuzz_part.yaml", data, size);
  try {
    mca::LoadOptions options;
    options.build = true;
    auto part = mca::load_part(path, options);
  } catch (const mca::ConfigError&) {
  } catch (const std::exception& e) {
    mca::fuzz::unexpected("config", &e);
  } catch (...) {
    mca::fuzz::unexpected("config", nullptr);
  }
  return 0;
}
