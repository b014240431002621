// `mca render-scene`: renders a synthetic stereo scene to PNG pairs (and writes the head's
// calibration), so that the file-based parts and tools have data without a camera.
#include <boost/program_options.hpp>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "commands.h"
#include "mca/config.h"
#include "sim/stereo_scene.h"
#include "vision/input_limits.h"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace mca::tool {

namespace {

// Renders `frames` pairs into the folder `out` (created) as left_NN.png and right_NN.png;
// 1 when an image cannot be written, else 0.
int write_pairs(sim::StereoScene& s, const std::string& out, int frames) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out))
    throw std::runtime_error("cannot create the output folder '" + out + "'" + (ec ? ": " + ec.message() : ": not a folder"));
  cv::Mat l, r;
  for (int i = 0; i < frames; ++i) {
    s.frame(l, r, uint64_t(i));
    char a[32], b[32];
    std::snprintf(a, sizeof a, "left_%02d.png", i + 1);
    std::snprintf(b, sizeof b, "right_%02d.png", i + 1);
    for (const auto& [name, img] : {std::pair<const char*, const cv::Mat*>{a, &l}, {b, &r}}) {
      const std::string path = (fs::path(out) / name).string();
      bool ok = vision::check_output_file(path, "").ok();
      try {
        ok = ok && cv::imwrite(path, *img);
      } catch (const cv::Exception&) {
        ok = false;
      }
      if (!ok) {
        std::cerr << "mca render-scene: cannot write '" << path << "' (read-only or full folder?)\n";
        return 1;
      }
    }
    std::cerr << "pair " << i + 1 << "/" << frames << "\n";
  }
  return 0;
}

}  // namespace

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
  if (frames < 1 || frames > 10000) {
    std::cerr << "mca render-scene: --frames must be in 1..10000\n";
    return 2;
  }
  if (vm.count("noise")) {
    Status in_range = vision::check_number(noise, 0, 255);
    if (!in_range) {
      std::cerr << "mca render-scene: --noise " << noise << " " << in_range.message() << " (grey levels)\n";
      return 2;
    }
  }
  return guarded("mca render-scene", [&] {
    sim::SceneSpec spec = sim::SceneSpec::load(scene);
    if (!rig.empty()) {
      spec.rig = vision::StereoRig::load(rig);
      spec.use_rig = true;
    }
    if (vm.count("noise")) spec.noise_sigma = noise;
    if (!write_rig.empty()) {
      Status writable = vision::check_output_file(write_rig, "the calibration");
      if (!writable) throw std::runtime_error(writable.message());
    }
    std::cerr << "rendering " << spec.head.size.width << "x" << spec.head.size.height << " x2 with "
              << spec.supersampling * spec.supersampling << " rays per pixel ...\n";
    sim::StereoScene s(spec);
    if (!write_rig.empty()) {
      s.rig().save(write_rig);
      std::cerr << "wrote " << write_rig << "\n";
    }
    return out.empty() ? 0 : write_pairs(s, out, frames);
  });
}

}  // namespace mca::tool
