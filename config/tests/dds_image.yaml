# Test part of tests/dds (loopback only, CYCLONEDDS_URI=config/dds/loopback.xml): the synthetic
# stereo head's left image published as sensor_msgs/msg/Image at 10 Hz on rt/mcakit_test/left.
part: dds_image
loops:
  vision: {period: 33ms}
blackboards:
  left_image:  {type: image, width: 640, height: 480, format: gray8}
  right_image: {type: image, width: 640, height: 480, format: gray8}
groups:
  vision:
    loop: vision
    modules:
      head:
        type: sim.StereoScene
        params: {scene: ../scenes/two_objects.yaml, rig: ../calib/sim_rig.yaml}
        blackboards: {left: left_image, right: right_image}
remote:
  domain: 66
  publish:
    - {topic: mcakit_test/left, from_blackboard: left_image, type: sensor_msgs/msg/Image, rate: 10Hz}
