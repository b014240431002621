// Blackboard payloads of the vision layer (registered as blackboard types):
//   object_features   ObjectFeatures (eq. 1's V)
//   grasp_candidates  GraspList: planned grasps, best first
//   stereo_matches    StereoMatches: one PointMatch per finger of the best grasp
#pragma once
#include <vector>

#include "vision/features.h"
#include "vision/grasp_planner.h"
#include "vision/stereo_matcher.h"

namespace mca::vision {

struct GraspList {
  uint64_t frame = 0;  // left image sequence number
  std::vector<GraspCandidate> grasps;
};

struct StereoMatches {
  uint64_t frame = 0;
  int grasp_index = -1;            // which candidate of the GraspList
  std::vector<PointMatch> points;  // per finger
  double max_deviation_px = 0;     // t the points were accepted with (MatchParams)
  cv::Matx33d K = cv::Matx33d::eye();  // the left camera matrix of the calibration used
  cv::Matx33d F = cv::Matx33d::zeros();  // its fundamental matrix, x_r^T F x_l = 0 (undistorted px)
};

}  // namespace mca::vision
