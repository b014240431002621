# Frames of the grasping robot (metres) for config/grasp_robot.yaml, where no simulated world
# tells the hand the head pose. WCS->HCS: the stereo head's axes and origin in the table frame
# (rotation row-major); here the head of config/scenes/two_objects.yaml, as tools/robot_sim
# prints it ("head pose:"). On a real robot, measure the head's pose over the table (or take
# it from the arm's kinematics) and write it here.
wcs_hcs: {translation: [0.0, -0.401504, 0.573406], rotation: [1, 0, 0, 0, -0.819152, 0.573576, 0, -0.573576, -0.819152]}
# Pads in the gripper frame, as in grasp_frames.yaml (the gripper's geometry, not the scene's).
gcs_tcs_0: {translation: [0.0, 0.0, 0.0], rotation: [0, 0, -1, 1, 0, 0, 0, -1, 0]}
gcs_tcs_1: {translation: [0.0, 0.0, 0.0], rotation: [0, 0, -1, 1, 0, 0, 0, -1, 0]}
