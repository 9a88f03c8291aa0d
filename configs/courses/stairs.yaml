# Stairs: five steps up (rise 0.15 m, run 0.30 m), a 0.9 m landing, five steps down.
footfall_course: 1
name: stairs
description: "Stairs: five steps up (rise 0.15 m, run 0.30 m), a 0.9 m landing, five steps down."
floor: {height_m: 0.0, material: floor}
materials:
  floor: {texture: concrete, contrast: 0.5, color: [0.52, 0.52, 0.52], scale_m: 0.04}
  block: {texture: concrete, contrast: 0.6, color: [0.64, 0.64, 0.64], scale_m: 0.03}
  block_dark: {texture: brick, contrast: 0.5, color: [0.5, 0.5, 0.5], scale_m: 0.03}
block_size_m: [0.40, 0.20, 0.15]
start: {xy: [0.0, 0.0], yaw_deg: 0.0}
goal_x_m: 5.5
boxes:
  - {center: [2.75, 0, 0.075], size: [3.9, 1.2, 0.15], material: block}
  - {center: [2.75, 0, 0.15], size: [3.3, 1.2, 0.3], material: block_dark}
  - {center: [2.75, 0, 0.225], size: [2.7, 1.2, 0.45], material: block}
  - {center: [2.75, 0, 0.3], size: [2.1, 1.2, 0.6], material: block_dark}
  - {center: [2.75, 0, 0.375], size: [1.5, 1.2, 0.75], material: block}
