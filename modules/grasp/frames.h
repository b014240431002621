// The coordinate frames of the grasping system (paper section 3, Fig. 4), as Eigen
// isometries (metres):
//   WCS world (the table), HCS head (the left camera frame of the stereo rig), OCS object,
//   GCS gripper (end effector), TCS tactile pad of each finger.
// A frames file gives WCS->HCS, WCS->OCS and GCS->TCS of both pads; the grasp modules place
// GCS at the planned grasp. WCS->HCS (the head pose) is optional: in a simulation it follows
// from the scene (sim::World) and must not be restated; on a robot it comes from this file. Each pose is {translation: [x, y, z], rotation: [9 values,
// row-major]} or {translation: ..., rpy_deg: [roll, pitch, yaw]}.
#pragma once
#include <Eigen/Geometry>
#include <string>

#include "mca/error.h"

namespace mca::grasp {

struct Frames {
  Eigen::Isometry3d wcs_hcs = Eigen::Isometry3d::Identity();  // head pose in the world
  Eigen::Isometry3d wcs_ocs = Eigen::Isometry3d::Identity();  // object pose in the world
  Eigen::Isometry3d gcs_tcs[2] = {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};
  bool has_head = false;          // the file gave wcs_hcs
  mca::SourceLocation head_where;  // where
  // throws mca::ConfigError naming file, line and key
  static Frames load(const std::string& path);
  Eigen::Vector3d table_normal_in_head() const { return wcs_hcs.linear().transpose() * Eigen::Vector3d::UnitZ(); }
  // TCS in HCS for a gripper pose given in HCS
  Eigen::Isometry3d hcs_tcs(const Eigen::Isometry3d& hcs_gcs, int finger) const { return hcs_gcs * gcs_tcs[finger]; }
};

}  // namespace mca::grasp
