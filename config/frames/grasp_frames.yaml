# Frames of the simulated grasping system (metres). The head pose over the table (WCS->HCS)
# and the object poses follow from the scene file (config/scenes/two_objects.yaml) and reach
# the hand through the world blackboard; they are not restated here. On a robot without a
# simulated world, give the head pose as
#   wcs_hcs: {translation: [x, y, z], rotation: [9 values, row-major]}
# Pads in the gripper frame. GCS: x along the closing line (finger 0 to finger 1, horizontal),
# z up (the table normal), y = z x x along the object; the grasp modules put GCS at each
# finger's planned contact. Pad axes: x (8 columns) = GCS y (lateral), y (7 rows) = -GCS z
# (down), z = -GCS x; the same for both pads, so one gripper move is one pad offset.
gcs_tcs_0: {translation: [0.0, 0.0, 0.0], rotation: [0, 0, -1, 1, 0, 0, 0, -1, 0]}
gcs_tcs_1: {translation: [0.0, 0.0, 0.0], rotation: [0, 0, -1, 1, 0, 0, 0, -1, 0]}
