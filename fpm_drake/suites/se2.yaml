# SE(2) worlds (issue 30): places where the position and the heading must be
# planned together — closed L and Z corridors with 90 and 135 degree bends, a
# door right before a sideways corridor, goals a half turn away in a narrow
# place, furnished rooms, rooms with several doors. Every world is feasible
# for the true 0.4 x 1.0 m body keeping d_s = 0.3 m by construction (a
# certified witness path); benchmarks/se2_reference.py puts an SE(2)
# planner's bound (OMPL) beside each run. Ten worlds also run mirrored
# (y -> -y): symmetry. Default capability, kinematic mode.
name: se2
description: SE(2) worlds - bends, door then turn, half-turn goals, furniture, rooms with several doors; ten mirrored twins
mode: kinematic
methods: [capsule]
entries:
  - family: bend
    grid: {width: [1.1, 1.4], angle: [1.5708, 2.3562]}
    options: {shape: L}
    seeds: [0]
    mirror_twins: true
  - family: bend
    grid: {width: [1.1, 1.4], angle: [1.5708, 2.3562]}
    options: {shape: Z}
    seeds: [1]
  - family: door_then_turn
    grid: {door_width: [1.1, 1.4], corridor_width: [1.1, 1.6]}
    seeds: [0]
  - family: half_turn_goal
    params: {width: 1.2}
    options: {kind: dead_end}
    seeds: [0, 1]
    mirror_twins: true
  - family: half_turn_goal
    params: {width: 1.2}
    options: {kind: L}
    seeds: [0, 1]
  - family: half_turn_goal
    params: {width: 1.2}
    options: {kind: pocket}
    seeds: [0, 1]
  - family: furniture
    grid: {count: [30, 80]}
    seeds: [0, 1]
  - family: furniture
    params: {count: 55}
    seeds: [2, 3]
    mirror_twins: true
  - family: multi_door_room
    params: {doors: 2}
    seeds: [0, 1]
    mirror_twins: true
  - family: multi_door_room
    params: {doors: 3}
    seeds: [2, 3]
