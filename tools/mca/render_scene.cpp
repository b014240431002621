// `mca render-scene`: renders a synthetic stereo scene to PNG pairs (and writes the head's
// calibration), so that the file-based parts and tools have data without a camera.
#include <boost/program_options.hpp>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "commands.h"
#include "mca/config.h"
#include "sim/stereo_scene.h"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace mca::tool {

int render_scene(int argc, char** argv) {
  po::options_description opts("Options");
  std::string scene, rig, out, write_rig;
  int frames = 1;
  double noise = -1;
  opts.add_options()("help,h", "show this help")("rig", po::value(&rig), "cameras from this calibration file")(
      "out,o", po::value(&out), "output folder (created); writes left_NN.png and right_NN.png")(
      "frames,n", po::value(&frames), "number of pairs (fresh noise each), default 1")(
      "noise", po::value(&noise), "noise sigma in grey levels (default: the scene file's)")(
      "write-rig", po::value(&write_rig), "write the cameras' calibration (M1 D1 M2 D2 R T) to this file");
  po::variables_map vm;
  if (!parse_args(argc, argv, opts, "scene", &scene, vm, "mca render-scene")) return 2;
  if (vm.count("help")) {
    std::cout << "Usage: mca render-scene SCENE.yaml [--out DIR] [--frames N] [--rig CALIB] [--write-rig CALIB]\n"
                 "Renders the synthetic stereo scene (see config/scenes/) to PNG pairs.\n\n"
              << opts;
    return 0;
  }
  if (scene.empty() || (out.empty() && write_rig.empty())) {
    std::cerr << "mca render-scene: give a scene file and --out DIR and/or --write-rig FILE\n";
    return 2;
  }
  if (frames < 1) {
    std::cerr << "mca render-scene: --frames must be >= 1\n";
    return 2;
  }
  return guarded("mca render-scene", [&] {
    sim::SceneSpec spec = sim::SceneSpec::load(scene);
    if (!rig.empty()) {
      spec.rig = vision::StereoRig::load(rig);
      spec.use_rig = true;
    }
    if (noise >= 0) spec.noise_sigma = noise;
    std::cerr << "rendering " << spec.head.size.width << "x" << spec.head.size.height << " x2 with "
              << spec.supersampling * spec.supersampling << " rays per pixel ...\n";
    sim::StereoScene s(spec);
    if (!write_rig.empty()) {
      s.rig().save(write_rig);
      std::cerr << "wrote " << write_rig << "\n";
    }
    if (!out.empty()) {
      fs::create_directories(out);
      cv::Mat l, r;
      for (int i = 0; i < frames; ++i) {
        s.frame(l, r, uint64_t(i));
        char a[32], b[32];
        std::snprintf(a, sizeof a, "left_%02d.png", i + 1);
        std::snprintf(b, sizeof b, "right_%02d.png", i + 1);
        if (!cv::imwrite((fs::path(out) / a).string(), l) || !cv::imwrite((fs::path(out) / b).string(), r)) {
          std::cerr << "mca render-scene: cannot write into '" << out << "'\n";
          return 1;
        }
        std::cerr << "pair " << i + 1 << "/" << frames << "\n";
      }
    }
    return 0;
  });
}

}  // namespace mca::tool
