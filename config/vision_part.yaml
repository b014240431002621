# The vision part of the distributed grasp system (issue #14): the vision loop of
# config/grasp_part.yaml (synthetic stereo head -> features -> planning -> stereo matching ->
# plan record), publishing the plan record on the ROS 2 topic /grasp/plan as
# mcakit_msgs/msg/GraspPlan (named fields; the interface package is framework/dds/ros/mcakit_msgs)
# and flat on /grasp/plan_flat (std_msgs/msg/Float64MultiArray, vision.PlanOut's layout), the
# stereo matches on /vision/matches (mcakit_msgs/msg/StereoMatches), the matcher's outputs on
# /vision/matcher and the left image on /camera/left (sensor_msgs/msg/Image, 10 Hz).
# Its partner is config/hand_part.yaml; tools/run-distributed.sh starts both.
# Network: CYCLONEDDS_URI (tools/run-distributed.sh uses config/dds/loopback.xml).
part: vision
include: stereo_grasp.yaml

params:
  vision.overlay.output_dir: out/vision_part
  vision.overlay.every_n: 15

groups:
  link:
    loop: vision
    modules:
      plan_out: {type: vision.PlanOut}
      matches_out: {type: vision.MatchesOut}

# The DDS domain: --domain, else ROS_DOMAIN_ID, else 0.
remote:
  publish:
    - {topic: grasp/plan, from: link.plan_out.so, type: mcakit_msgs/msg/GraspPlan, qos: {deadline: 200ms}}
    - {topic: grasp/plan_flat, from: link.plan_out.so, qos: {deadline: 200ms}}
    - {topic: vision/matches, from: link.matches_out.so, type: mcakit_msgs/msg/StereoMatches}
    - {topic: vision/matcher, from: vision.matcher.so}
    - {topic: camera/left, from_blackboard: left_image, type: sensor_msgs/msg/Image, rate: 10Hz}
