# SE(2) worlds (issue 30): places where the position and the heading must be
# planned together - closed L and Z corridors 1.1 and 1.4 m wide with 90 and
# 135 degree bends, a door right before a sideways corridor, goals a half turn
# away in a narrow place (dead end, L, pocket), furnished rooms, rooms with two
# doors of about 1.1 m and clutter. Every world is feasible for the true
# 0.4 x 1.0 m body keeping d_s = 0.3 m by construction (a certified witness
# path); benchmarks/se2_reference.py writes each world's bound time beside it
# (an SE(2) planner's, OMPL, and the witness's). Fresh seeds (1000 and up: no
# test or tuning used them). Every family also runs mirrored (y -> -y) on some
# of its worlds: a mirrored world must give the mirrored result. Default
# capability, kinematic mode: 38 runs.
name: se2
description: SE(2) worlds - bends, door then turn, half-turn goals, furniture, rooms with two doors; mirrored twins
mode: kinematic
methods: [capsule]
entries:
  - family: bend
    grid: {width: [1.1, 1.4], angle: [1.5707963267948966, 2.356194490192345]}
    options: {shape: L}
    seeds: [1000]
    mirror_twins: true
  - family: bend
    grid: {width: [1.1, 1.4], angle: [1.5707963267948966, 2.356194490192345]}
    options: {shape: Z}
    seeds: [1001]
  - family: door_then_turn
    grid: {door_width: [1.1, 1.4], corridor_width: [1.1, 1.4]}
    seeds: [1002]
  - family: door_then_turn
    params: {door_width: 1.2, corridor_width: 1.2}
    seeds: [1003]
    mirror_twins: true
  - family: half_turn_goal
    params: {width: 1.2}
    options: {kind: dead_end}
    seeds: [1004, 1005]
    mirror_twins: true
  - family: half_turn_goal
    params: {width: 1.2}
    options: {kind: L}
    seeds: [1006, 1007]
  - family: half_turn_goal
    params: {width: 1.2}
    options: {kind: pocket}
    seeds: [1008, 1009]
  - family: furniture
    grid: {count: [30, 80]}
    seeds: [1010]
  - family: furniture
    params: {count: 55}
    seeds: [1011, 1012]
    mirror_twins: true
  - family: multi_door_room
    params: {doors: 2}
    seeds: [1013, 1014, 1015]
    mirror_twins: true
