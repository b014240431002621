// Where a robot's gripper closes on the true object of a scene (sim::StereoScene), for the
// protocol-level robot simulator (tools/robot_sim). The arm that carries the gripper has no
// driver of its own, so its grasp is fixed for a run, in one of two ways:
// - at two commanded grasp points (head frame, e.g. the ones the vision part plans): the
//   contact model of sim.Gripper (sim/contact_model.h) finds the true contacts on the outline,
//   so the planning error becomes a contact offset;
// - else along a horizontal line through the top face's area centroid of one object, at an
//   angle to the object's x axis: the object is as wide as that chord, and the contacts sit
//   at the pads' centres.
// Either way the fingers land with a systematic positioning error along the object (u) and
// downwards (v) on top. The true error is that of the fingers' mean contact, as sim.Gripper
// reports it.
#pragma once
#include <opencv2/core.hpp>
#include <string>

#include "sim/stereo_scene.h"

namespace mca::sim {

struct RobotGraspSpec {
  size_t object = 0;         // index into the scene's objects
  double closing_deg = 0;    // closing line against the object's x axis
  double error_u_mm = 0, error_v_mm = 0;
  bool at_points = false;    // use the commanded points below instead of the chord
  cv::Vec3d points[2];       // commanded grasp points, head frame (m)
};

struct RobotGrasp {
  double width_mm = 0;             // chord of the outline along the closing line
  double cu_mm[2] = {0, 0}, cv_mm[2] = {0, 0};  // the contact on pad f (pad coordinates, mm)
  cv::Point3d contact[2];          // the true contact points (head frame, m)
  double planning_mm = -1;         // distance of the commanded points from the true ones (-1: chord)
  double true_error_mm() const;    // distance of the fingers' mean contact from the pad centre
};

// Throws std::invalid_argument (with the reason) when the object does not exist or the grasp
// misses every object.
RobotGrasp robot_grasp(const StereoScene& scene, const RobotGraspSpec& spec);

}  // namespace mca::sim
