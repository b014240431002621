// Fuzz target: stereo calibration files (vision::StereoRig::load, OpenCV FileStorage: YAML,
// XML or JSON by content). Only mca::ConfigError is expected, and an accepted rig has finite
// derived matrices.
#include "fuzz_util.h"
#include "mca/error.h"
#include "vision/stereo_rig.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mca::fuzz::write_input("calibration.yml", data, size);
  try {
    mca::vision::StereoRig r = mca::vision::StereoRig::load(path);
    for (int i = 0; i < 9; ++i)
      if (!std::isfinite(r.F.val[i]) || !std::isfinite(r.E.val[i])) mca::fuzz::broken("calibration", "accepted a rig with a non-finite F or E");
  } catch (const mca::ConfigError&) {
  } catch (const std::exception& e) {
    mca::fuzz::unexpected("calibration", &e);
  } catch (...) {
    mca::fuzz::unexpected("calibration", nullptr);
  }
  return 0;
}
