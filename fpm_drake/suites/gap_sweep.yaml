# The narrowest gap each method passes *through* (crossing the gap line inside
# the opening; going round does not count): two lone columns and a doorway in
# two walls, head on, at 30° and at 45°; and the paper's four-column layout.
# The body's geometric limit with d_s kept: 2·(Ca + d_s) = 1.02 m for the
# turned capsule, 2·(0.6 + d_s) = 1.8 m for Method I's circle.
name: gap_sweep
description: gap widths 0.9-2.2 m between two columns and between two walls at 0°, 30°, 45°; the paper layout
mode: kinematic
methods: [capsule, circle]
entries:
  - family: gap
    grid: {width: [0.9, 1.0, 1.05, 1.1, 1.15, 1.2, 1.3, 1.4, 1.6, 1.8, 1.9, 2.0, 2.2],
           approach_angle: [0.0, 0.5236, 0.7854]}
    options: {kind: columns}
    params: {duration: 50.0}
    seeds: [0]
  - family: gap
    grid: {width: [0.9, 1.0, 1.05, 1.1, 1.15, 1.2, 1.3, 1.4, 1.6, 1.8, 1.9, 2.0, 2.2],
           approach_angle: [0.0, 0.5236, 0.7854]}
    options: {kind: walls}
    params: {duration: 50.0}
    seeds: [0]
  - family: four_column_gap
    grid: {spacing: [0.8, 1.0, 1.1, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2, 2.6]}
    seeds: [0]
