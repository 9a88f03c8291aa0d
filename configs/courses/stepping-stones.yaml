# Stepping stones: staggered 0.30 x 0.26 m stones across a 0.40 m deep pit, tops within -4..+6 cm.
footfall_course: 1
name: stepping-stones
description: "Stepping stones: staggered 0.30 x 0.26 m stones across a 0.40 m deep pit, tops within -4..+6 cm."
materials:
  floor: {texture: carpet, contrast: 0.5, color: [0.3, 0.3, 0.3], scale_m: 0.02}
  block: {texture: concrete, contrast: 0.6, color: [0.62, 0.62, 0.62], scale_m: 0.03}
  block_dark: {texture: gravel, contrast: 0.5, color: [0.5, 0.5, 0.5], scale_m: 0.025}
block_size_m: [0.40, 0.20, 0.15]
start: {xy: [0.0, 0.0], yaw_deg: 0.0}
goal_x_m: 5.19
floor: {height_m: -0.40, material: floor}
boxes:
  - {center: [-0.15, 0, -0.2], size: [1.7, 1.4, 0.4], material: block}
  - {center: [0.88, 0.126, -0.2038], size: [0.3, 0.26, 0.3924], material: block}
  - {center: [1.15, -0.1571, -0.1875], size: [0.3, 0.26, 0.4251], material: block_dark}
  - {center: [1.42, 0.1346, -0.1932], size: [0.3, 0.26, 0.4136], material: block_dark}
  - {center: [1.69, -0.1397, -0.2171], size: [0.3, 0.26, 0.3658], material: block}
  - {center: [1.96, 0.1373, -0.2181], size: [0.3, 0.26, 0.3637], material: block_dark}
  - {center: [2.23, -0.1564, -0.2165], size: [0.3, 0.26, 0.367], material: block_dark}
  - {center: [2.5, 0.1531, -0.1988], size: [0.3, 0.26, 0.4025], material: block}
  - {center: [2.77, -0.1511, -0.2138], size: [0.3, 0.26, 0.3724], material: block_dark}
  - {center: [3.04, 0.1579, -0.1886], size: [0.3, 0.26, 0.4227], material: block_dark}
  - {center: [3.31, -0.1441, -0.1911], size: [0.3, 0.26, 0.4177], material: block}
  - {center: [3.58, 0.1219, -0.1712], size: [0.3, 0.26, 0.4576], material: block_dark}
  - {center: [3.85, -0.1484, -0.1771], size: [0.3, 0.26, 0.4458], material: block_dark}
  - {center: [4.12, 0.1247, -0.2128], size: [0.3, 0.26, 0.3744], material: block}
  - {center: [4.39, -0.1274, -0.2046], size: [0.3, 0.26, 0.3908], material: block_dark}
  - {center: [5.39, 0, -0.2], size: [1.6, 1.4, 0.4], material: block}
