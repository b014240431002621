# Frames of the simulated grasping system (metres). WCS: the table, z up. HCS: the left
# camera of the head, 0.7 m from the table origin at 55 degrees elevation, as in
# config/scenes/two_objects.yaml (columns of the rotation: the camera axes in the world).
wcs_hcs:
  translation: [0.0, -0.401503, 0.573413]
  rotation: [1.0, 0.0, 0.0,
             0.0, -0.819152, 0.573576,
             0.0, -0.573576, -0.819152]
wcs_ocs: {translation: [-0.01, 0.0, 0.0], rpy_deg: [0, 0, 15]}
# Pads in the gripper frame. GCS: x along the closing line (finger 0 to finger 1, horizontal),
# z up (the table normal), y = z x x along the object; the grasp modules put GCS at each
# finger's planned contact. Pad axes: x (8 columns) = GCS y (lateral), y (7 rows) = -GCS z
# (down), z = -GCS x; the same for both pads, so one gripper move is one pad offset.
gcs_tcs_0: {translation: [0.0, 0.0, 0.0], rotation: [0, 0, -1, 1, 0, 0, 0, -1, 0]}
gcs_tcs_1: {translation: [0.0, 0.0, 0.0], rotation: [0, 0, -1, 1, 0, 0, 0, -1, 0]}
