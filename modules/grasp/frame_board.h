// The coordinate frames of a running grasp (blackboard type `grasp_frames`, written every
// 10th cycle and on a change by grasp.TactileVisualMatcher when its `frame_set` port is
// bound): the head in the world (WCS->HCS), the gripper at each finger's planned contact (HCS->GCS_f, from the
// latched plan) and each pad in the gripper (GCS_f->TCS_f, the frames file). Plain numbers,
// fixed size: the loop copies it without allocating. As channels (recorders, live views):
// foxglove.FrameTransform, one topic per transform, parent and child named
// "WCS", "HCS", "GCS0", "GCS1", "TCS0", "TCS1".
#pragma once
#include <cstdint>

namespace mca::grasp {

struct FramePose {
  double t[3] = {0, 0, 0};     // the child's origin in the parent (m)
  double q[4] = {0, 0, 0, 1};  // the child's orientation in the parent (x, y, z, w)
};

struct FrameSet {
  bool head_known = false;     // wcs_hcs is set (the world or the frames file gave it)
  bool gripper_known = false;  // hcs_gcs is from a latched plan (else identity: no plan yet)
  FramePose wcs_hcs;
  FramePose hcs_gcs[2];
  FramePose gcs_tcs[2];
};

}  // namespace mca::grasp
