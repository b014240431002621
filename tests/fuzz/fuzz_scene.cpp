// Fuzz target: synthetic scene files (SceneSpec::load). Only mca::ConfigError is expected.
#include "fuzz_util.h"
#include "mca/error.h"
#include "sim/stereo_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mca::fuzz::write_input("scene.yaml", data, size);
  try {
    mca::sim::SceneSpec s = mca::sim::SceneSpec::load(path);
    if (s.objects.empty() || s.head.size.width < 16 || s.head.size.height < 16 || s.supersampling < 1 || s.supersampling > 8)
      mca::fuzz::broken("scene", "load accepted a scene it documents as invalid");
  } catch (const mca::ConfigError&) {
  } catch (const std::exception& e) {
    mca::fuzz::unexpected("scene", &e);
  } catch (...) {
    mca::fuzz::unexpected("scene", nullptr);
  }
  return 0;
}
