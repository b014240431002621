# Synthetic scene for the stereo grasp part: two planar objects on a table, seen by a
# MEGA-D-like head (640x480, 4.8 mm lenses, 6 um pixels -> f = 800 px, 9 cm baseline).
head: {width: 640, height: 480, focal_mm: 4.8, pixel_um: 6.0, baseline_m: 0.09,
       vergence_deg: 3.0, distance_m: 0.7, elevation_deg: 55}
table_albedo: 0.3
table_texture: 0.25
light: [0.3, -0.6, 1.0]
noise_sigma: 1.0
supersampling: 4
objects:
  # obj1: an L-shaped plate (non-convex), 9 x 7 cm, 2 cm thick
  - {polygon: [[-0.045, -0.035], [0.045, -0.035], [0.045, 0.0], [0.0, 0.0], [0.0, 0.035], [-0.045, 0.035]],
     height: 0.02, x: -0.01, y: 0.0, yaw_deg: 15, albedo: 0.9, texture: 0.15}
  # obj2: a small triangular plate to the right (smaller: the features take the largest object)
  - {polygon: [[-0.025, -0.02], [0.03, -0.015], [0.0, 0.03]], height: 0.015, x: 0.11, y: 0.04, yaw_deg: -10,
     albedo: 0.8, texture: 0.1}
