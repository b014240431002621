# The grasp part: the whole system of the paper on simulated sensors.
#   vision loop (33 ms): synthetic stereo head -> features -> grasp planning -> stereo matching
#   hand loop (5 ms):    simulated gripper + tactile pads -> tactile features -> tactile-visual
#                        matching (Hausdorff, eq. 14) -> grasp controller -> gripper
# One world: sim.StereoScene publishes the true scene (blackboard `world`); the cameras render
# it and the gripper closes on it, at the 3-D points the vision planned. The plan crosses from
# the vision loop to the hand loop as one record (blackboard `plan`, vision.PlanRecord), which
# hand.matcher latches for the duration of a grasp.
# Prints Table 1, the tactile features per finger and the grasp error over time; writes
# overlays and tactile heat maps into out/grasp_part.
part: grasp
include: stereo_grasp.yaml

loops:
  hand: {period: 5ms, priority: 20}

blackboards:
  world: {type: sim_world}   # written by vision.head, read by hand.gripper and hand.matcher
  frames: {type: grasp_frames}   # hand.matcher: WCS->HCS->GCS->TCS (live view, recordings)
  pads: {type: tactile_pads}     # hand.heatmap: the pads as an image (live view, recordings)

params:
  vision.overlay.output_dir: out/grasp_part
  vision.overlay.every_n: 15

groups:
  hand:
    loop: hand
    modules:
      gripper:   {type: sim.Gripper, params: {error_u_mm: 6.0}}
      features0: {type: tactile.Features}
      features1: {type: tactile.Features}
      matcher:   {type: grasp.TactileVisualMatcher, params: {window: 7, frames: frames/grasp_frames.yaml}, blackboards: {frame_set: frames}}
      controller: {type: grasp.Controller, params: {target_force: 3.0, tolerance_mm: 1.0}}
      heatmap:   {type: tactile.HeatMap, params: {output_dir: out/grasp_part, every_n: 40}, blackboards: {image: pads}}
    edges:
      - "gripper.so[0:56] -> features0.si"
      - "gripper.so[56:112] -> features1.si"
      - "gripper.so[0:112] -> matcher.si[0:112]"
      - "gripper.so[0:112] -> heatmap.si"
      - "features0.so[force, contact] -> controller.si[force0, contact0]"
      - "features1.so[force, contact] -> controller.si[force1, contact1]"
      - "gripper.so[opening, pos_u, pos_v] -> controller.si[opening, pos_u, pos_v]"
      - "matcher.so[valid, seq, cu, cv, error, at_border0, at_border1, hausdorff0, hausdorff1] -> controller.si[match_valid, match_seq, cu, cv, error, at_border0, at_border1, hausdorff0, hausdorff1]"
      - "matcher.so[plan_ok, plan_width, plan_frame, X0, Y0, Z0, X1, Y1, Z1] -> controller.si[plan_ok, width, plan_frame, X0, Y0, Z0, X1, Y1, Z1]"
      - "controller.co[opening, pos_u, pos_v, X0, Y0, Z0, X1, Y1, Z1] -> gripper.ci[opening, pos_u, pos_v, X0, Y0, Z0, X1, Y1, Z1]"
      - controller.co.measure -> matcher.si.measure     # control -> sense: answered next cycle
      - controller.co.hold -> matcher.si.hold           # keeps the plan latched during a grasp
