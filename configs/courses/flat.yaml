# Flat textured ground, 5 m to walk (baseline for perception and walking).
footfall_course: 1
name: flat
description: "Flat textured ground, 5 m to walk (baseline for perception and walking)."
floor: {height_m: 0.0, material: floor}
materials:
  floor: {texture: concrete, contrast: 0.6, color: [0.55, 0.55, 0.55], scale_m: 0.04}
block_size_m: [0.40, 0.20, 0.15]
start: {xy: [0.0, 0.0], yaw_deg: 0.0}
goal_x_m: 5
extent: [-1.0, 6.0, -1.5, 1.5]
boxes: []
