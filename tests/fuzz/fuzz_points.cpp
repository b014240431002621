// Fuzz target: the points file of `mca stereo-match --points` (tool::read_points), for a
// 640x480 left image. std::runtime_error is its documented error; any other exception is a
// finding, and so is an accepted point that is not finite or lies outside the image.
#include <cmath>

#include "fuzz_util.h"
#include "stereo_files.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mca::fuzz::write_input("points.txt", data, size);
  const cv::Size image(640, 480);
  try {
    for (const cv::Point2d& q : mca::tool::read_points(path, image))
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || q.x < 0 || q.y < 0 || q.x > image.width - 1 || q.y > image.height - 1)
        mca::fuzz::broken("points", "accepted a point that is not finite or outside the image");
  } catch (const std::runtime_error&) {
  } catch (const std::exception& e) {
    mca::fuzz::unexpected("points", &e);
  } catch (...) {
    mca::fuzz::unexpected("points", nullptr);
  }
  return 0;
}
