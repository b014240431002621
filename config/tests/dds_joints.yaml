# Test part of tests/dds (sensor_msgs/msg/JointState into a vector; loopback only,
# CYCLONEDDS_URI=config/dds/loopback.xml): the positions of rt/mcakit_test/joints_in go into
# the first 3 tactile cells of echo.features.si and back out on rt/mcakit_test/joints_out.
part: dds_joints
loops:
  fast: {period: 2ms}
groups:
  echo:
    loop: fast
    modules:
      features: {type: tactile.Features}
remote:
  domain: 69
  subscribe:
    - {topic: mcakit_test/joints_in, type: sensor_msgs/msg/JointState, to: "echo.features.si[0:3]", name: joints_in}
  publish:
    - {topic: mcakit_test/joints_out, from: "echo.features.si[0:3]"}
