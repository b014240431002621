// The plan record: what the hand needs of one vision frame, as one unit (blackboard type
// `grasp_plan`, written by vision.PlanRecord). The hand loop reads it across loops as one
// consistent version: pixel points, 3-D points, region contours and flags all of the same
// frame, never assembled from parts of different frames. Fixed size: copying it never
// allocates, so a hand module can latch a plan in its real-time path.
#pragma once
#include <opencv2/core/types.hpp>
#include <cstdint>

#include "mca/time.h"

namespace mca::vision {

struct GraspPlan {
  static constexpr int kMaxFingers = 3;
  static constexpr int kMaxRegionPoints = 256;
  struct Finger {
    bool accepted = false;        // matched in both images (d_l, d_r <= t, eq. 12)
    cv::Point2d left, right;      // grasp point in the left and right image (px, as imaged)
    cv::Point3d X;                // triangulated point, head frame (HCS, m)
    cv::Point2d normal;           // outward unit normal of the grasp region in the left image
    int region_points = 0;        // V of eq. 14: edge points of the grasp region, left image (px)
    cv::Point2d region[kMaxRegionPoints];
  };
  uint64_t frame = 0;             // left image sequence number (0: no plan yet)
  TimePoint time{0};              // the left image's time
  int fingers = 0;                // fingers of the best grasp (0: no grasp in this frame)
  int accepted = 0;               // fingers accepted
  double width = 0;               // |X_0 - X_1| (m)
  cv::Matx33d K = cv::Matx33d::eye();  // left camera matrix the 3-D points were computed with
  // Fundamental matrix of that calibration, x_r^T F x_l = 0 in undistorted pixels (eq. 6):
  // L_r = F G_l is a left point's epipolar line in the right image (eq. 11). 0: unknown.
  cv::Matx33d F = cv::Matx33d::zeros();
  Finger finger[kMaxFingers];
  bool ok() const { return fingers >= 2 && accepted == fingers; }
};

}  // namespace mca::vision
