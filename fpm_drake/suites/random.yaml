# Random worlds for the full capability (path guidance on the sensed map,
# passage alignment): clutter at three densities, dense clutter that only the
# turned capsule gets through, doorways off the straight way and at an angle,
# office floors, corridors with an oncoming wide robot, angled gaps.
name: random
description: clutter, dense clutter, doorways, office floors, corridors and angled gaps
mode: kinematic
methods: [capsule, circle]
entries:
  - family: random_clutter
    grid: {density: [0.05, 0.1, 0.15]}
    seeds: [0, 1, 2, 3]
  - family: dense_clutter
    params: {density: 0.25}
    seeds: [0, 1, 2, 3, 4, 5]
  - family: doorway
    grid: {offset: [-2.0, 0.0, 2.0], approach_angle: [0.0, 0.5]}
    params: {width: 1.2}
    seeds: [0]
  - family: office_floor
    seeds: [0, 1, 2, 3, 4, 5]
  - family: corridor
    grid: {width: [3.0, 4.0]}
    seeds: [0, 1, 2]
  - family: gap
    grid: {approach_angle: [-0.6, -0.3, 0.3, 0.6]}
    params: {width: 1.3}
    options: {kind: walls}
    seeds: [0]
