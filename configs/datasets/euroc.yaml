# EuRoC MAV (VI-Sensor stereo, 752x480, B = 0.11 m): `footfall fuse FOLDER --config
# configs/datasets/euroc.yaml [--ground-truth FILE]`. Raw pairs are rectified from the mav0
# sensor.yaml files; tracking is visual (no state estimate).
stereo:
  num_disparities_px: 96   # the floor just below the camera reaches ~70 px
fusion:
  window_height_offset_m: 0  # the camera is 0.9 m above the floor: centre the 2 m tall window on it
  # The floor is seen from 0.9 m up out to 4 m, at 13-20 deg of elevation: a surface's SDF there
  # changes by 1 / sin(elevation) = 3-4.5 voxel sizes per voxel, past the default shadow gate of 3
  # (which then leaves stripes of unknown floor: coverage 21% instead of 29%).
  heightmap_max_crossing_step_voxels: 5
