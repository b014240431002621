# The grasp part on the simulated robot: tools/robot_sim (the whole robot at its protocols on
# 127.0.0.1, from the scene of config/grasp_part.yaml) and the unmodified robot part
# config/grasp_robot.yaml, started, watched and stopped together:
#   build/tools/mca launch config/grasp_robot_sim.yaml
# The grasp part starts once robot_sim says it is ready and runs for 20 s (its args below; the
# args after `--` would reach robot_sim too, which takes none of mca run's); when it ends,
# robot_sim is stopped (SIGINT) and prints the ground truth (the true contact error).
# The arm that carries the gripper has no driver: robot_sim holds the fingers at the grasp
# points the vision part plans for this scene (its Table 1, G1 and G2, head frame), so the
# vision's planning error becomes the true contact error. Ports: robot_sim's defaults, which
# are config/grasp_robot.yaml's addresses (cameras 5600, 5601; WSG 50 5100; DSACON32 5000).
launch:
  parts:
    - name: robot
      exec: ["${dir}/../build/tools/robot_sim", --scene, "${dir}/scenes/two_objects.yaml", --rig, "${dir}/calib/sim_rig.yaml",
             --grasp, "0.0353,-0.0154,0.6872,-0.0490,0.0118,0.6676"]
      ready: "robot_sim: ready"
    - {name: grasp, config: grasp_robot.yaml, after: [robot], args: [--duration, 20s]}
