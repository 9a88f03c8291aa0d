# Random cinder-block course: rows of blocks at random heights (0-3 layers) and tilts (up to
# 15 deg x difficulty) with cracks and gaps (up to 0.12 m x difficulty). The seed comes from
# --seed (sim.seed), the difficulty from sim.difficulty. Generated candidates are rejected until
# a ground-truth footstep path exists, so every seed is traversable by the configured robot.
footfall_course: 1
name: random
description: "Random cinder-block course (seeded, difficulty knob, always traversable)."
generator: {type: random, rows: 12}
