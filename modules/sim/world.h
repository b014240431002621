// sim::World: the one simulated world of a part (blackboard type `sim_world`, written once by
// sim.StereoScene): the true scene (objects, their poses and sizes, the head over the table)
// and the true cameras. The synthetic head renders it; sim.Gripper closes on it. Vision sees
// it only through the images, so what vision gets wrong (calibration, segmentation) becomes
// real contact offsets at the fingers.
#pragma once
#include <memory>

#include "sim/stereo_scene.h"

namespace mca::sim {

struct World {
  // Immutable after configuration; const access never allocates or locks.
  std::shared_ptr<const StereoScene> scene;
};

}  // namespace mca::sim
