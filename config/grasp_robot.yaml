# The grasp part on a robot: the vision, tactile and grasp modules of config/grasp_part.yaml
# with real drivers only - two cameras (vision.Camera) paired by vision.StereoPair, the
# DSACON32 tactile controller (tactile.Dsacon32) and the WSG 50 gripper (gripper.Wsg50).
#   vision loop (33 ms): cameras -> stereo pairs -> features -> grasp planning -> stereo matching
#   hand loop (5 ms):    DSACON32 frames -> tactile features -> tactile-visual matching ->
#                        grasp controller -> WSG 50 (follows the target opening)
# The addresses are those of tools/robot_sim's defaults (the whole robot simulated at its
# protocols on 127.0.0.1; config/grasp_robot_sim.yaml starts both). On a real robot only the
# addresses (the cameras' sources, the WSG's and the DSACON32's) and the calibration change:
# docs/hardware.md.
# The arm that carries the gripper has no driver here: the controller cannot move the fingers
# along the object (can_position: false), so the first measurement decides - hold, or fail
# when the error exceeds the tolerance. The tolerance (1.5 mm, 1.0 in grasp_part.yaml, which
# corrects until it is met) covers what one measurement cannot resolve: the plan's own error
# and the tactile centroid's, together about 1 mm.
part: grasp_robot

loops:
  vision: {period: 33ms, priority: 10}
  hand: {period: 5ms, priority: 20}

blackboards:
  cam_left:       {type: image, width: 640, height: 480, format: gray8}
  cam_right:      {type: image, width: 640, height: 480, format: gray8}
  left_image:     {type: image, width: 640, height: 480, format: gray8}
  right_image:    {type: image, width: 640, height: 480, format: gray8}
  left_features:  {type: object_features}
  right_features: {type: object_features}
  grasps:         {type: grasp_candidates}
  matches:        {type: stereo_matches}
  plan:           {type: grasp_plan}
  frames:         {type: grasp_frames}
  pads:           {type: tactile_pads}

groups:
  vision:
    loop: vision
    modules:
      cam_left:
        type: vision.Camera
        params:
          kind: gstreamer
          source: "tcpclientsrc host=127.0.0.1 port=5600 ! rawvideoparse width=640 height=480 format=gray8 framerate=30/1 ! videoconvert ! appsink max-buffers=1 drop=true sync=false"
        blackboards: {image: cam_left}
      cam_right:
        type: vision.Camera
        params:
          kind: gstreamer
          source: "tcpclientsrc host=127.0.0.1 port=5601 ! rawvideoparse width=640 height=480 format=gray8 framerate=30/1 ! videoconvert ! appsink max-buffers=1 drop=true sync=false"
        blackboards: {image: cam_right}
      pair:
        type: vision.StereoPair
        params: {fps: 30}
        blackboards: {left_in: cam_left, right_in: cam_right, left: left_image, right: right_image}
      left_features:
        type: vision.ObjectFeatures
        blackboards: {image: left_image, features: left_features}
      right_features:
        type: vision.ObjectFeatures
        blackboards: {image: right_image, features: right_features}
      planner:
        type: vision.GraspPlanner
        params: {fingers: 2, mu: 0.4}
        blackboards: {features: left_features}
      matcher:
        type: vision.StereoMatcher
        params: {calibration: calib/sim_rig.yaml, mode: contour, max_deviation_px: 2.0}
      plan:
        type: vision.PlanRecord
      overlay:
        type: vision.Overlay
        params: {output_dir: out/grasp_robot, every_n: 15, calibration: calib/sim_rig.yaml}

  hand:
    loop: hand
    modules:
      tactile:   {type: tactile.Dsacon32, params: {address: "tcp:127.0.0.1:5000", rate: 200, rle: true}}
      gripper:   {type: gripper.Wsg50, params: {address: "tcp:127.0.0.1:5100", safe_action: keep}}
      features0: {type: tactile.Features}
      features1: {type: tactile.Features}
      matcher:   {type: grasp.TactileVisualMatcher, params: {window: 7, frames: frames/robot_frames.yaml}, blackboards: {frame_set: frames}}
      controller: {type: grasp.Controller, params: {target_force: 3.0, tolerance_mm: 1.5, can_position: false}}
      heatmap:   {type: tactile.HeatMap, params: {output_dir: out/grasp_robot, every_n: 40}, blackboards: {image: pads}}
    edges:
      - "tactile.so[0:56] -> features0.si"
      - "tactile.so[56:112] -> features1.si"
      - "tactile.so[0:112] -> matcher.si[0:112]"
      - "tactile.so[0:112] -> heatmap.si"
      - tactile.so.valid -> controller.si.tactile_valid
      - gripper.so.valid -> controller.si.gripper_valid
      - "features0.so[force, contact] -> controller.si[force0, contact0]"
      - "features1.so[force, contact] -> controller.si[force1, contact1]"
      - gripper.so.opening -> controller.si.opening
      - "matcher.so[valid, seq, cu, cv, error, at_border0, at_border1, hausdorff0, hausdorff1] -> controller.si[match_valid, match_seq, cu, cv, error, at_border0, at_border1, hausdorff0, hausdorff1]"
      - "matcher.so[plan_ok, plan_width, plan_frame, X0, Y0, Z0, X1, Y1, Z1] -> controller.si[plan_ok, width, plan_frame, X0, Y0, Z0, X1, Y1, Z1]"
      - controller.co.opening -> gripper.ci.opening
      - controller.co.measure -> matcher.si.measure
      - controller.co.hold -> matcher.si.hold
