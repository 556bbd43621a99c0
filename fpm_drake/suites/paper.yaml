# The paper's §4.2 gap (both methods) with a few start jitters.
name: paper
description: paper §4.2 four-column gap, 1.8 m inner spacing, five seeds
mode: kinematic
methods: [capsule, circle]
entries:
  - family: four_column_gap
    params: {spacing: 1.8}
    seeds: [0, 1, 2, 3, 4]
