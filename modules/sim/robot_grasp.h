// Where a robot's gripper closes on the true object of a scene (sim::StereoScene), for the
// protocol-level robot simulator (tools/robot_sim). The arm that carries the gripper has no
// driver of its own, so its grasp is fixed: the fingers close along a horizontal line through
// the top face's area centroid of one object, at an angle to the object's x axis, and land
// with a systematic positioning error along the object (u) and downwards (v). The object is
// as wide as that line's chord through its outline; each pad sees its contact at the
// negated positioning error (pad coordinates, as sim.Gripper without a world).
#pragma once
#include <opencv2/core.hpp>
#include <string>

#include "sim/stereo_scene.h"

namespace mca::sim {

struct RobotGraspSpec {
  size_t object = 0;         // index into the scene's objects
  double closing_deg = 0;    // closing line against the object's x axis
  double error_u_mm = 0, error_v_mm = 0;
};

struct RobotGrasp {
  double width_mm = 0;             // chord of the outline along the closing line
  double cu_mm = 0, cv_mm = 0;     // the contact on both pads (pad coordinates)
  cv::Point3d contact[2];          // the true contact points (head frame, m)
  double true_error_mm() const;    // distance of the contact from the pad centre
};

// Throws std::invalid_argument (with the reason) when the object does not exist or the line
// misses it.
RobotGrasp robot_grasp(const StereoScene& scene, const RobotGraspSpec& spec);

}  // namespace mca::sim
