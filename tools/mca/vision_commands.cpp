// The entry point of mca's vision commands library: `mca` loads it (dlopen) only for
// render-scene, stereo-match and calibrate, so that its other commands start without OpenCV.
#include <cstring>

#include "commands.h"

extern "C" __attribute__((visibility("default"))) int mca_vision_command(const char* name, int argc, char** argv) {
  if (std::strcmp(name, "render-scene") == 0) return mca::tool::render_scene(argc, argv);
  if (std::strcmp(name, "stereo-match") == 0) return mca::tool::stereo_match(argc, argv);
  if (std::strcmp(name, "calibrate") == 0) return mca::tool::calibrate(argc, argv);
  return -1;
}
