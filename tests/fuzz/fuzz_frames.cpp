// Fuzz target: coordinate frames files (grasp::Frames::load). Only mca::ConfigError is
// expected, and every accepted pose must be a rigid motion with finite numbers.
#include "fuzz_util.h"
#include "grasp/frames.h"
#include "mca/error.h"

namespace {

void check(const Eigen::Isometry3d& T, const char* name) {
  if (!T.matrix().allFinite()) mca::fuzz::broken("frames", std::string("accepted a pose with a non-finite number: ") + name);
  const Eigen::Matrix3d R = T.linear();
  // the loader's own tolerance: || R R^T - I || <= 1e-4, det R > 0
  if (!((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() <= 1e-4) || !(R.determinant() > 0))
    mca::fuzz::broken("frames", std::string("accepted a rotation that is not orthonormal with det +1: ") + name);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mca::fuzz::write_input("frames.yaml", data, size);
  try {
    mca::grasp::Frames f = mca::grasp::Frames::load(path);
    check(f.wcs_hcs, "wcs_hcs");
    check(f.wcs_ocs, "wcs_ocs");
    check(f.gcs_tcs[0], "gcs_tcs[0]");
    check(f.gcs_tcs[1], "gcs_tcs[1]");
  } catch (const mca::ConfigError&) {
  } catch (const std::exception& e) {
    mca::fuzz::unexpected("frames", &e);
  } catch (...) {
    mca::fuzz::unexpected("frames", nullptr);
  }
  return 0;
}
