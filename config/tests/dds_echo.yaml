# Test part of tests/dds (loopback only; run with CYCLONEDDS_URI=config/dds/loopback.xml):
# what arrives on rt/mcakit_test/echo_in goes into the first 8 tactile cells of
# echo.features.si and is published back from there on rt/mcakit_test/echo_out, every cycle
# (and as sensor_msgs/msg/JointState on rt/mcakit_test/echo_joints).
part: dds_echo
loops:
  fast: {period: 2ms}
groups:
  echo:
    loop: fast
    modules:
      features: {type: tactile.Features}
remote:
  domain: 61
  subscribe:
    - {topic: mcakit_test/echo_in, to: "echo.features.si[0:8]", name: echo_in}
  publish:
    - {topic: mcakit_test/echo_out, from: "echo.features.si[0:8]"}
    - {topic: mcakit_test/echo_joints, from: "echo.features.si[0:8]", type: sensor_msgs/msg/JointState}
