head: {width: 320, height: 240, focal_mm: 4.8, pixel_um: 6.0, baseline_m: 0.09, vergence_deg: 2, distance_m: 0.6, elevation_deg: 50, distortion: [-0.1, 0.01, 0.001, -0.001, 0.0]}
table_albedo: 0.3
table_texture: 0.2
ambient: 0.4
noise_sigma: 1.5
supersampling: 2
light: [0.3, -0.6, 1.0]
objects:
  - {polygon: [[0, 0], [0.05, 0], [0.05, 0.03], [0, 0.03]], height: 0.02, x: 0.01, y: -0.02, yaw_deg: 30, albedo: 0.8, texture: 0.1}
  - {polygon: [[0, 0], [0.04, 0], [0.02, 0.04]], height: 0.01}
