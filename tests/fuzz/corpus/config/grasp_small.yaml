# The grasp part: the whole system of the paper on simulated sensors.
#   vision loop (33 ms): synthetic stereo head -> features -> grasp planning -> stereo matching
#   hand loop (5 ms):    simulated gripper + tactile pads -> tactile features -> tactile-visual
#                        matching (Hausdorff, eq. 14) -> grasp controller -> gripper
# The plan crosses from the vision loop to the hand loop through mailboxes (cross-loop edges).
# Prints Table 1, the tactile features per finger and the grasp error over time; writes
# overlays and tactile heat maps into out/grasp_part.
part: grasp
include: fuzz_stereo_small.yaml

loops:
  hand: {period: 5ms, priority: 20}

params:
  vision.overlay.every_n: 15

groups:
  hand:
    loop: hand
    modules:
      gripper:   {type: sim.Gripper, params: {error_u_mm: 6.0}}
      features0: {type: tactile.Features}
      features1: {type: tactile.Features}
      matcher:   {type: grasp.TactileVisualMatcher, params: {window: 7, calibration: calib/sim_rig.yaml, frames: frames/grasp_frames.yaml}}
      controller: {type: grasp.Controller, params: {target_force: 3.0, tolerance_mm: 1.0}}
    edges:
      - "gripper.so[0:56] -> features0.si"
      - "gripper.so[56:112] -> features1.si"
      - "gripper.so[0:112] -> matcher.si[0:112]"
      - "gripper.so[0:112] -> heatmap.si"
      - "features0.so[force, contact] -> controller.si[force0, contact0]"
      - "features1.so[force, contact] -> controller.si[force1, contact1]"
      - "gripper.so[opening, pos_u, pos_v] -> controller.si[opening, pos_u, pos_v]"
      - "matcher.so[valid, seq, cu, cv, error, at_border0, at_border1, hausdorff0, hausdorff1] -> controller.si[match_valid, match_seq, cu, cv, error, at_border0, at_border1, hausdorff0, hausdorff1]"
      - "controller.co[opening, pos_u, pos_v] -> gripper.ci"
      - controller.co.measure -> matcher.si.measure     # control -> sense: answered next cycle

edges:   # vision loop -> hand loop, through mailboxes
  - "vision.matcher.so.accepted -> hand.matcher.si.plan_ok"
  - "vision.matcher.so.accepted -> hand.controller.si.plan_ok"
  - "vision.planner.so[u0, v0, u1, v1] -> hand.matcher.si[gu0, gv0, gu1, gv1]"
  - "vision.matcher.so[X0, Y0, Z0, X1, Y1, Z1] -> hand.matcher.si[X0, Y0, Z0, X1, Y1, Z1]"
  - "vision.matcher.so.width -> hand.controller.si.width"
  - "vision.matcher.so.width -> hand.gripper.si.width"
