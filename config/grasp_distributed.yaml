# The grasp system as two processes over Cyclone DDS (issue #14), started, watched and stopped
# together by one command (the launch form of tools/run-distributed.sh):
#   build/tools/mca launch config/grasp_distributed.yaml                    # until Ctrl-C
#   build/tools/mca launch config/grasp_distributed.yaml -- --duration 20s  # args go to both parts
# The hand part (tactile loop, grasp controller) and the vision part (stereo head, planner,
# plan record on /grasp/plan); each prints its summary when stopped. When either ends the other
# is stopped (SIGINT, SIGTERM after 5 s, then SIGKILL).
# The network: CYCLONEDDS_URI from the environment when it is set there (that one wins), else
# config/dds/loopback.xml (this machine only, no multicast).
launch:
  env:
    CYCLONEDDS_URI: "file://${dir}/dds/loopback.xml"
  parts:
    - {name: hand, config: hand_part.yaml}
    - {name: vision, config: vision_part.yaml}
