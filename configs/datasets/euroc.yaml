# EuRoC MAV (VI-Sensor stereo, 752x480, B = 0.11 m): `footfall fuse FOLDER --config
# configs/datasets/euroc.yaml [--ground-truth FILE]`. Raw pairs are rectified from the mav0
# sensor.yaml files; tracking is visual (no state estimate).
stereo:
  num_disparities_px: 96   # the floor just below the camera reaches ~70 px
fusion:
  window_height_offset_m: 0  # a camera near the floor: centre the 2 m tall window on it
