# Two wide FPM robots meeting at junctions, with more seeds than the moving
# suite: corridors 1.6 and 2.0 m wide meeting at 90 and 45 degrees, the second
# robot coming out of the side corridor (success: both reach their goals
# within 80 s, no contact of any cause). How often a meeting in the narrowest
# junction resolves in time, not one seed's luck.
name: junctions
description: junction meetings of two wide robots, corridors 1.6 and 2.0 m at 90 and 45 degrees, 12 seeds each
mode: kinematic
methods: [capsule]
entries:
  - family: junction
    grid: {width: [1.6, 2.0], angle: [1.5708, 0.7854]}
    seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]
