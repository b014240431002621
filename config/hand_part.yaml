# The hand part of the distributed grasp system (issue #14): the hand loop of
# config/grasp_part.yaml (simulated gripper + tactile pads -> tactile features -> Hausdorff
# matching -> grasp controller), with the plan record from the vision part
# (config/vision_part.yaml) over DDS: subscription `plan` (rt/grasp/plan, mcakit_msgs/msg/GraspPlan) -> vision.PlanIn ->
# blackboard `plan`, as the one-process part has it. hand.plan.so.plan_alive gates both: a
# stale plan (older than 200 ms, or its publisher lost) is not passed on, and the controller
# starts no grasp on it. The simulated world comes from the same scene file as the vision
# part's head (sim.World). Publishes the controller's outputs on /grasp/controller.
part: hand

loops:
  hand: {period: 5ms, priority: 20}

blackboards:
  world: {type: sim_world}
  plan:  {type: grasp_plan}

groups:
  hand:
    loop: hand
    modules:
      world:     {type: sim.World, params: {scene: scenes/two_objects.yaml, rig: calib/sim_rig.yaml}}
      plan_in:   {type: vision.PlanIn}
      gripper:   {type: sim.Gripper, params: {error_u_mm: 6.0}}
      features0: {type: tactile.Features}
      features1: {type: tactile.Features}
      matcher:   {type: grasp.TactileVisualMatcher, params: {window: 7, frames: frames/grasp_frames.yaml}}
      controller: {type: grasp.Controller, params: {target_force: 3.0, tolerance_mm: 1.0}}
      heatmap:   {type: tactile.HeatMap, params: {output_dir: out/hand_part, every_n: 40}}
    edges:
      - plan.so.plan_alive -> plan_in.si.alive               # plan: the subscription (remote: below)
      - plan.so.plan_alive -> controller.si.plan_alive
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
      - controller.co.measure -> matcher.si.measure
      - controller.co.hold -> matcher.si.hold

# The DDS domain: --domain, else ROS_DOMAIN_ID, else 0. The plan's subscription has the default
# QoS (a best-effort reader without deadline: any ROS 2 publisher matches); a plan older than
# max_age (by its header stamp, the left image's capture time) is stale. It takes the plan as
# mcakit_msgs/msg/GraspPlan, read back into vision.PlanOut's flat layout; for the flat form
# (/grasp/plan_flat) drop the type and change the topic.
remote:
  subscribe:
    - {topic: grasp/plan, type: mcakit_msgs/msg/GraspPlan, to: "hand.plan_in.si[0:1583]", name: plan, max_age: 200ms}
  publish:
    - {topic: grasp/controller, from: hand.controller.so}
    - {topic: grasp/plan_status, from: "hand.plan.so[plan_age_s, plan_alive, plan_received]"}
