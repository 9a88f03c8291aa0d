# The stereo head at its own resolution, 1024 x 1024 (Multisense SL; the simulator renders
# 512 x 512 by default so that two cores keep up): `footfall sim render ... --config
# configs/sensors/multisense-1024.yaml`, then `footfall fuse ... --config` the same file.
sim:
  camera:
    width_px: 1024
    height_px: 1024
stereo:
  num_disparities_px: 128  # twice the focal length: twice the disparity at the same near limit
fusion:
  # A rim's disparity step is twice as large against the same matcher smear, so the occlusion
  # shadows behind rims barely fill with ramps and the shadow gate can let the grazing crests of
  # pitched tops through (docs/results/fusion.md, "Map accuracy with 1024 x 1024 stereo").
  heightmap_max_crossing_step_voxels: 4
