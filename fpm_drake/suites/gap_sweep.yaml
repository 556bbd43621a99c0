# The narrowest gap each method passes through (crossing the gap line inside
# the opening; going round does not count): two columns, two walls (a
# doorway), and the paper's four-column layout; head on.
name: gap_sweep
description: gap widths 0.4-2.2 m between two columns and between two walls; the paper layout
mode: kinematic
methods: [capsule, circle]
entries:
  - family: gap
    grid: {width: [0.4, 0.6, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0, 2.2]}
    options: {kind: columns}
    params: {duration: 50.0}
    seeds: [0]
  - family: gap
    grid: {width: [0.4, 0.6, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0, 2.2]}
    options: {kind: walls}
    params: {duration: 50.0}
    seeds: [0]
  - family: four_column_gap
    grid: {spacing: [0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2, 2.4, 2.6]}
    seeds: [0]
