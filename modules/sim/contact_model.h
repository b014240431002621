// The contact model of a parallel gripper closing on the true scene (sim::StereoScene), shared
// by sim.Gripper and tools/robot_sim: the fingers are sent to two commanded grasp points
// (head frame, the plan's), and close along the horizontal line through them on the *true*
// object. The true grasp point of finger f is the point of the true outline that the planned
// point's ray through the true left camera passes closest to (what the planned image point
// depicts). Each pad touches the object there, so its contact appears on the pad at the true
// point's offset from the finger centre (lateral and vertical), and the object is as wide as
// the true points are apart along the closing line. Vision errors become contact offsets.
#pragma once
#include <opencv2/core.hpp>

#include "sim/stereo_scene.h"

namespace mca::sim {

struct FingerContacts {
  double width_mm = 0;            // the object's true width along the closing line; 0: missed
  double cu[2] = {0, 0};          // contact offset on pad f along the object (pad x, mm)
  double cv[2] = {0, 0};          // downwards (pad y, mm)
  double planning_mm = -1;        // mean distance of the commanded points from the true ones
  cv::Vec3d truth[2];             // the true grasp points (table frame, m)
};

// target: the commanded points (head frame, m); along_mm / down_mm: where the finger centres
// are, relative to the commanded points (the gripper's position along the object and
// downwards, with its positioning error). Returns false (width 0) when a planned point is more
// than 1 cm off every outline or the points coincide. No allocation beyond the scene's queries.
bool true_contacts(const StereoScene& scene, const cv::Vec3d target[2], double along_mm, double down_mm, FingerContacts& out);

}  // namespace mca::sim
