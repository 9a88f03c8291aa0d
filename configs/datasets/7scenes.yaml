# Microsoft 7-Scenes (Kinect v1 depth, 640x480, a room-sized scene): `footfall fuse FOLDER
# --config configs/datasets/7scenes.yaml`. Depth only, no state estimate: visual tracking.
# The ICP residuals take the Kinect's depth sigma (0.0012 + 0.0019 (z - 0.4)^2 m), which grows
# to ~2 cm at 3.5 m, and a tighter normal gate than the stereo default; together they cut the
# redkitchen ATE from 6.0 to 4.6 cm (docs/results/fusion.md).
fusion:
  voxel_size_m: 0.02
  truncation_m: 0.06
  volume_size_m: [4, 4, 4]
  min_observations: 4
  window_height_offset_m: 0
  tracking:
    mode: visual
    icp_depth_sigma_weighting: true
    icp_sigma_m: 0.001
    max_normal_angle_deg: 25
