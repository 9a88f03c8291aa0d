# Uniform blocks: a 5 m lane of cinder blocks at alternating heights and orientations (paper Sect. IV-A).
footfall_course: 1
name: uniform-blocks
description: "Uniform blocks: a 5 m lane of cinder blocks at alternating heights and orientations (paper Sect. IV-A)."
floor: {height_m: 0.0, material: floor}
materials:
  floor: {texture: gravel, contrast: 0.55, color: [0.5, 0.5, 0.5], scale_m: 0.03}
  block: {texture: concrete, contrast: 0.6, color: [0.62, 0.62, 0.62], scale_m: 0.03}
  block_dark: {texture: concrete, contrast: 0.55, color: [0.46, 0.46, 0.46], scale_m: 0.025}
block_size_m: [0.40, 0.20, 0.15]
start: {xy: [0.0, 0.0], yaw_deg: 0.0}
goal_x_m: 6.66
boxes:
  - {center: [0.8, -0.5, 0.075], material: block_dark}
  - {center: [0.8, -0.3, 0.075], material: block_dark}
  - {center: [0.8, -0.1, 0.075], material: block}
  - {center: [0.8, 0.1, 0.075], material: block_dark}
  - {center: [0.8, 0.3, 0.075], material: block_dark}
  - {center: [0.8, 0.5, 0.075], material: block_dark}
  - {center: [1.22, -0.5, 0.075], material: block_dark}
  - {center: [1.22, -0.5, 0.2742], pitch_deg: 15, material: block_dark}
  - {center: [1.22, -0.3, 0.075], material: block_dark}
  - {center: [1.22, -0.3, 0.2742], pitch_deg: -15, material: block_dark}
  - {center: [1.22, -0.1, 0.075], material: block}
  - {center: [1.22, -0.1, 0.2742], pitch_deg: 15, material: block_dark}
  - {center: [1.22, 0.1, 0.075], material: block_dark}
  - {center: [1.22, 0.1, 0.2742], pitch_deg: -15, material: block_dark}
  - {center: [1.22, 0.3, 0.075], material: block_dark}
  - {center: [1.22, 0.3, 0.2742], pitch_deg: 15, material: block_dark}
  - {center: [1.22, 0.5, 0.075], material: block_dark}
  - {center: [1.22, 0.5, 0.2742], pitch_deg: -15, material: block_dark}
  - {center: [1.64, -0.5, 0.0983], roll_deg: 15, material: block}
  - {center: [1.64, -0.3, 0.0983], roll_deg: -15, material: block}
  - {center: [1.64, -0.1, 0.0983], roll_deg: 15, material: block}
  - {center: [1.64, 0.1, 0.0983], roll_deg: -15, material: block}
  - {center: [1.64, 0.3, 0.0983], roll_deg: 15, material: block}
  - {center: [1.64, 0.5, 0.0983], roll_deg: -15, material: block}
  - {center: [2.06, -0.5, 0.075], material: block_dark}
  - {center: [2.06, -0.5, 0.225], material: block}
  - {center: [2.06, -0.3, 0.075], material: block_dark}
  - {center: [2.06, -0.3, 0.225], material: block}
  - {center: [2.06, -0.1, 0.075], material: block}
  - {center: [2.06, -0.1, 0.225], material: block_dark}
  - {center: [2.06, 0.1, 0.075], material: block_dark}
  - {center: [2.06, 0.1, 0.225], material: block}
  - {center: [2.06, 0.3, 0.075], material: block_dark}
  - {center: [2.06, 0.3, 0.225], material: block}
  - {center: [2.06, 0.5, 0.075], material: block_dark}
  - {center: [2.06, 0.5, 0.225], material: block}
  - {center: [2.48, -0.5, 0.1242], pitch_deg: 15, material: block}
  - {center: [2.48, -0.3, 0.1242], pitch_deg: -15, material: block}
  - {center: [2.48, -0.1, 0.1242], pitch_deg: 15, material: block}
  - {center: [2.48, 0.1, 0.1242], pitch_deg: -15, material: block}
  - {center: [2.48, 0.3, 0.1242], pitch_deg: 15, material: block}
  - {center: [2.48, 0.5, 0.1242], pitch_deg: -15, material: block}
  - {center: [2.9, -0.5, 0.075], material: block}
  - {center: [2.9, -0.5, 0.2483], roll_deg: 15, material: block}
  - {center: [2.9, -0.3, 0.075], material: block}
  - {center: [2.9, -0.3, 0.2483], roll_deg: -15, material: block}
  - {center: [2.9, -0.1, 0.075], material: block_dark}
  - {center: [2.9, -0.1, 0.2483], roll_deg: 15, material: block}
  - {center: [2.9, 0.1, 0.075], material: block}
  - {center: [2.9, 0.1, 0.2483], roll_deg: -15, material: block}
  - {center: [2.9, 0.3, 0.075], material: block}
  - {center: [2.9, 0.3, 0.2483], roll_deg: 15, material: block}
  - {center: [2.9, 0.5, 0.075], material: block}
  - {center: [2.9, 0.5, 0.2483], roll_deg: -15, material: block}
  - {center: [3.32, -0.5, 0.075], material: block}
  - {center: [3.32, -0.3, 0.075], material: block}
  - {center: [3.32, -0.1, 0.075], material: block_dark}
  - {center: [3.32, 0.1, 0.075], material: block}
  - {center: [3.32, 0.3, 0.075], material: block}
  - {center: [3.32, 0.5, 0.075], material: block}
  - {center: [3.74, -0.5, 0.075], material: block}
  - {center: [3.74, -0.5, 0.2742], pitch_deg: 15, material: block}
  - {center: [3.74, -0.3, 0.075], material: block}
  - {center: [3.74, -0.3, 0.2742], pitch_deg: -15, material: block}
  - {center: [3.74, -0.1, 0.075], material: block_dark}
  - {center: [3.74, -0.1, 0.2742], pitch_deg: 15, material: block}
  - {center: [3.74, 0.1, 0.075], material: block}
  - {center: [3.74, 0.1, 0.2742], pitch_deg: -15, material: block}
  - {center: [3.74, 0.3, 0.075], material: block}
  - {center: [3.74, 0.3, 0.2742], pitch_deg: 15, material: block}
  - {center: [3.74, 0.5, 0.075], material: block}
  - {center: [3.74, 0.5, 0.2742], pitch_deg: -15, material: block}
  - {center: [4.16, -0.5, 0.0983], roll_deg: 15, material: block_dark}
  - {center: [4.16, -0.3, 0.0983], roll_deg: -15, material: block_dark}
  - {center: [4.16, -0.1, 0.0983], roll_deg: 15, material: block_dark}
  - {center: [4.16, 0.1, 0.0983], roll_deg: -15, material: block_dark}
  - {center: [4.16, 0.3, 0.0983], roll_deg: 15, material: block_dark}
  - {center: [4.16, 0.5, 0.0983], roll_deg: -15, material: block_dark}
  - {center: [4.58, -0.5, 0.075], material: block}
  - {center: [4.58, -0.5, 0.225], material: block_dark}
  - {center: [4.58, -0.3, 0.075], material: block}
  - {center: [4.58, -0.3, 0.225], material: block_dark}
  - {center: [4.58, -0.1, 0.075], material: block_dark}
  - {center: [4.58, -0.1, 0.225], material: block}
  - {center: [4.58, 0.1, 0.075], material: block}
  - {center: [4.58, 0.1, 0.225], material: block_dark}
  - {center: [4.58, 0.3, 0.075], material: block}
  - {center: [4.58, 0.3, 0.225], material: block_dark}
  - {center: [4.58, 0.5, 0.075], material: block}
  - {center: [4.58, 0.5, 0.225], material: block_dark}
  - {center: [5, -0.5, 0.1242], pitch_deg: 15, material: block}
  - {center: [5, -0.3, 0.1242], pitch_deg: -15, material: block}
  - {center: [5, -0.1, 0.1242], pitch_deg: 15, material: block}
  - {center: [5, 0.1, 0.1242], pitch_deg: -15, material: block}
  - {center: [5, 0.3, 0.1242], pitch_deg: 15, material: block}
  - {center: [5, 0.5, 0.1242], pitch_deg: -15, material: block}
  - {center: [5.42, -0.5, 0.075], material: block_dark}
  - {center: [5.42, -0.5, 0.2483], roll_deg: 15, material: block_dark}
  - {center: [5.42, -0.3, 0.075], material: block_dark}
  - {center: [5.42, -0.3, 0.2483], roll_deg: -15, material: block_dark}
  - {center: [5.42, -0.1, 0.075], material: block}
  - {center: [5.42, -0.1, 0.2483], roll_deg: 15, material: block_dark}
  - {center: [5.42, 0.1, 0.075], material: block_dark}
  - {center: [5.42, 0.1, 0.2483], roll_deg: -15, material: block_dark}
  - {center: [5.42, 0.3, 0.075], material: block_dark}
  - {center: [5.42, 0.3, 0.2483], roll_deg: 15, material: block_dark}
  - {center: [5.42, 0.5, 0.075], material: block_dark}
  - {center: [5.42, 0.5, 0.2483], roll_deg: -15, material: block_dark}
  # A single-height flat row to step down on: the last tilted row is two blocks high (0.32 m),
  # more than the robot's 0.25 m step-down limit above the floor.
  - {center: [5.84, -0.5, 0.075], material: block}
  - {center: [5.84, -0.3, 0.075], material: block_dark}
  - {center: [5.84, -0.1, 0.075], material: block}
  - {center: [5.84, 0.1, 0.075], material: block}
  - {center: [5.84, 0.3, 0.075], material: block_dark}
  - {center: [5.84, 0.5, 0.075], material: block}
