# Moving obstacles and other wide robots (issue 13): cylinders crossing the
# way at up to the robot's v_max, corridors 1.6-2.5 m wide in which a second
# wide FPM robot comes the other way, and corridors as wide meeting at 90 and
# 45 degrees with the second robot coming out of the side one (success: both
# reach their goals, no contact of any cause).
name: moving
description: movers crossing at up to v_max; corridors 1.6-2.5 m wide with an oncoming wide robot, head on and at junctions
mode: kinematic
methods: [capsule, circle]
entries:
  - family: moving_crossing
    grid: {speed: [0.3, 0.5]}
    params: {count: 4}
    seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
  - family: corridor
    grid: {width: [1.6, 2.0, 2.5]}
    seeds: [0, 1, 2, 3]
  - family: junction
    grid: {width: [1.6, 2.0, 2.5], angle: [1.5708, 0.7854]}
    seeds: [0, 1, 2, 3]
