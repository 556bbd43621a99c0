# A handful of kinematic runs: the end-to-end check of the batch runner.
name: smoke
description: two gap widths and one clutter seed, both methods
mode: kinematic
methods: [capsule, circle]
entries:
  - family: gap
    grid: {width: [1.0, 1.9]}
    params: {duration: 40.0}
    seeds: [0]
  - family: random_clutter
    params: {density: 0.05, duration: 40.0}
    seeds: [0]
