// Fuzz target: the part configuration loader with every module type of the tree linked,
// building the part (load_part with build = true). The input is the top-level config file,
// in a folder that also holds the tree's configs, calib/, scenes/ and frames/ (so includes
// and module file parameters resolve) and small_scene.yaml. Only mca::ConfigError is expected. Modules' default
// output folders are relative: tools/run-fuzz.sh runs the fuzzer in its artifact folder.
// Inputs naming "output_dir" are skipped: HeatMap and Overlay create that folder when
// configured, and a fuzzed absolute path would create folders anywhere.
#include <cstring>
#include <filesystem>

#include "fuzz_util.h"
#include "mca/config.h"
#include "mca/error.h"

namespace fs = std::filesystem;

namespace {

// A small scene (64x48, no supersampling) for the seeds that render one: the tree's scene
// takes seconds per build under the sanitizers.
const char* const kSmallScene = R"(head: {width: 64, height: 48, focal_mm: 4.8, pixel_um: 60.0, baseline_m: 0.09, vergence_deg: 3.0, distance_m: 0.7, elevation_deg: 55}
supersampling: 1
noise_sigma: 1.0
objects:
  - {polygon: [[-0.045, -0.035], [0.045, -0.035], [0.045, 0.0], [0.0, 0.0], [0.0, 0.035], [-0.045, 0.035]], height: 0.02, x: -0.01, yaw_deg: 15, texture: 0.15}
  - {polygon: [[-0.025, -0.02], [0.03, -0.015], [0.0, 0.03]], height: 0.015, x: 0.11, y: 0.04}
)";

bool setup() {
  const std::string& dir = mca::fuzz::work_dir();
  mca::fuzz::write_input("small_scene.yaml", reinterpret_cast<const uint8_t*>(kSmallScene), std::strlen(kSmallScene));
  const fs::path config = fs::path(MCA_SOURCE_DIR) / "config";
  for (const auto& e : fs::directory_iterator(config)) {
    std::error_code ec;
    fs::create_symlink(e.path(), fs::path(dir) / e.path().filename(), ec);
  }
  // the seed grasp_small.yaml includes the seed stereo_small.yaml under this name
  std::error_code ec;
  fs::create_symlink(fs::path(MCA_SOURCE_DIR) / "tests/fuzz/corpus/config/stereo_small.yaml", fs::path(dir) / "fuzz_stereo_small.yaml", ec);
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
