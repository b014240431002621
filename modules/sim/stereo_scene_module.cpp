// sim.StereoScene: the synthetic stereo head as a source module. Renders the scene once at
// configuration and publishes both images every cycle with fresh noise.
#include "mca/config.h"
#include "mca/registry.h"
#include "vision/opencv_threads.h"
#include "sim/stereo_scene.h"
#include "sim/world.h"

namespace mca::sim {
namespace {

// The scene of a module's `scene` and `rig` parameters (sim.StereoScene's and sim.World's).
std::shared_ptr<StereoScene> load_scene(const Parameter<std::string>& scene, const Parameter<std::string>& rig) {
  vision::run_opencv_on_calling_thread();
  if (scene().empty()) throw ConfigError("parameter 'scene' is required (a scene file, e.g. config/scenes/two_objects.yaml)");
  SceneSpec spec = SceneSpec::load(scene.resolve_path(scene()));
  if (!rig().empty()) {
    spec.rig = vision::StereoRig::load(rig.resolve_path(rig()));
    spec.use_rig = true;
  }
  return std::make_shared<StereoScene>(std::move(spec));
}

}  // namespace

class StereoSceneModule : public Module {
 public:
  BlackboardWriter<cv::Mat> left{this, "left", "left camera image (8-bit grey)"};
  BlackboardWriter<cv::Mat> right{this, "right", "right camera image (8-bit grey)"};
  BlackboardWriter<World> world{this, "world", "the true scene and cameras, for sim.Gripper (published once)", false};
  Parameter<std::string> scene{this, "scene", "", ParamInfo().file().describe("scene file (objects, head pose); required")};
  Parameter<std::string> rig{this, "rig", "", ParamInfo().file().describe("calibration file for the cameras; empty = the scene head's nominal pinhole")};
  Parameter<double> noise_sigma{this, "noise_sigma", -1, ParamInfo().min(-1).unit("grey levels").describe("image noise; -1 = as in the scene file").runtime()};

  SoElement frames{this, "frame", "", 0, "frames published"};
  SoElement objects{this, "objects", "", 0, "objects in the scene"};

  void configure() override {
    scene_ = load_scene(scene, rig);
    if (world.connected()) world.for_each_buffer([this](World& w) { w.scene = scene_; });
    file_noise_ = scene_->spec().noise_sigma;
    const cv::Size s = scene_->spec().head.size;
    left.for_each_buffer([s](cv::Mat& m) { m.create(s, CV_8UC1); });
    right.for_each_buffer([s](cv::Mat& m) { m.create(s, CV_8UC1); });
  }
  void sense() override {
    scene_->set_noise(noise_sigma() >= 0 ? noise_sigma() : file_noise_);
    scene_->frame(left.begin_write(), right.begin_write(), cycle());
    left.commit();
    right.commit();
    if (world.connected() && !world_published_) {
      world.begin_write();  // every buffer already holds the scene
      world.commit();
      world_published_ = true;
    }
    frames.set(double(cycle() + 1));
    objects.set(double(scene_->spec().objects.size()));
  }
  const StereoScene& scene_model() const { return *scene_; }

 private:
  std::shared_ptr<StereoScene> scene_;
  double file_noise_ = 0;
  bool world_published_ = false;
};

// sim.World: the world of a scene file without cameras, for a part that simulates the hand
// only (the hand part of a distributed grasp system): the same scene file gives the same world
// as the vision part's sim.StereoScene.
class WorldModule : public Module {
 public:
  BlackboardWriter<World> world{this, "world", "the true scene and cameras, for sim.Gripper (published once)"};
  Parameter<std::string> scene{this, "scene", "", ParamInfo().file().describe("scene file (objects, head pose); required")};
  Parameter<std::string> rig{this, "rig", "", ParamInfo().file().describe("calibration file for the cameras; empty = the scene head's nominal pinhole")};
  SoElement objects{this, "objects", "", 0, "objects in the scene"};

  void configure() override {
    scene_ = load_scene(scene, rig);
    world.for_each_buffer([this](World& w) { w.scene = scene_; });
  }
  void start() override { published_ = false; }
  void sense() override {
    if (published_) return;
    world.begin_write();
    world.commit();
    published_ = true;
    objects.set(double(scene_->spec().objects.size()));
  }

 private:
  std::shared_ptr<StereoScene> scene_;
  bool published_ = false;
};

}  // namespace mca::sim

MCA_REGISTER_MODULE(mca::sim::WorldModule, "sim.World", "the world of a scene file without cameras (for a hand-only part)")
MCA_REGISTER_MODULE(mca::sim::StereoSceneModule, "sim.StereoScene",
                    "synthetic stereo head over planar objects on a table (mock cameras)")
MCA_REGISTER_BLACKBOARD_TYPE(mca::sim::World, "sim_world", "sim::World: the true scene and cameras of a simulation")
