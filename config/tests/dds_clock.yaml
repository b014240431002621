# Test part of tests/dds (loopback only, CYCLONEDDS_URI=config/dds/loopback.xml): the part's ROS
# time on /clock (remote.publish_clock), and a JointState whose header stamps are that time.
# Run on the simulated clock the stamps and /clock are virtual time.
part: dds_clock
loops:
  fast: {period: 1ms}
groups:
  echo:
    loop: fast
    modules:
      features: {type: tactile.Features}
remote:
  domain: 75
  publish_clock: true
  publish:
    - {topic: mcakit_test/clock_joints, from: "echo.features.si[0:2]", type: sensor_msgs/msg/JointState, frame_id: pads}
