# The se2 suite's families on other seeds (issue 30): 2000 and up, which no
# test, tuning or earlier measurement used - the check that the se2 suite's
# numbers are the capability's, not its seeds'. The same families, grids and
# mirrored twins as se2.yaml, with a seed more for the L bends, the 1.2 m
# door then turn and the half-turn goal at the end of an L.
# benchmarks/se2_reference.py writes each world's bound time beside it.
# Default capability, kinematic mode: 49 runs.
name: se2_fresh
description: SE(2) worlds on fresh seeds - bends, door then turn, half-turn goals, furniture, rooms with two doors; mirrored twins
mode: kinematic
methods: [capsule]
entries:
  - family: bend
    grid: {width: [1.1, 1.4], angle: [1.5707963267948966, 2.356194490192345]}
    options: {shape: L}
    seeds: [2000, 2100]
    mirror_twins: true
  - family: bend
    grid: {width: [1.1, 1.4], angle: [1.5707963267948966, 2.356194490192345]}
    options: {shape: Z}
    seeds: [2001]
  - family: door_then_turn
    grid: {door_width: [1.1, 1.4], corridor_width: [1.1, 1.4]}
    seeds: [2002]
  - family: door_then_turn
    params: {door_width: 1.2, corridor_width: 1.2}
    seeds: [2003, 2103]
    mirror_twins: true
  - family: half_turn_goal
    params: {width: 1.2}
    options: {kind: dead_end}
    seeds: [2004, 2005]
    mirror_twins: true
  - family: half_turn_goal
    params: {width: 1.2}
    options: {kind: L}
    seeds: [2006, 2007, 2106]
  - family: half_turn_goal
    params: {width: 1.2}
    options: {kind: pocket}
    seeds: [2008, 2009]
  - family: furniture
    grid: {count: [30, 80]}
    seeds: [2010]
  - family: furniture
    params: {count: 55}
    seeds: [2011, 2012]
    mirror_twins: true
  - family: multi_door_room
    params: {doors: 2}
    seeds: [2013, 2014, 2015]
    mirror_twins: true
