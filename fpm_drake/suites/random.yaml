# Random worlds: clutter at three densities, moving crossings, oncoming robots,
# gaps at random approach angles.
name: random
description: clutter, moving obstacles, corridors and angled gaps, ten seeds each
mode: kinematic
methods: [capsule, circle]
entries:
  - family: random_clutter
    grid: {density: [0.05, 0.1, 0.15]}
    seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
  - family: moving_crossing
    params: {count: 4, speed: 0.3}
    seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
  - family: corridor
    grid: {width: [3.5, 4.0, 5.0]}
    seeds: [0, 1, 2, 3]
  - family: gap
    grid: {approach_angle: [-0.6, -0.3, 0.3, 0.6]}
    params: {width: 1.4}
    seeds: [0, 1]
