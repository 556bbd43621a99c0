# BARN-like worlds (issue 30): the cellular-automaton clutter of the BARN
# benchmark (Perille et al., 2020) scaled x2 for a body twice the Jackal's
# width - 0.3 m cells in a closed 12 x 7.2 m room, initial fill 0.2-0.35,
# 2-4 smoothing rounds - each feasible for the true 0.4 x 1.0 m body keeping
# d_s = 0.3 m by a certified witness across the room (cells on its way are
# emptied). benchmarks/se2_reference.py writes each world's bound time beside
# it (OMPL's SE(2) path or the witness). Seeds 3000 and up: no test or tuning
# used them. Some worlds also run mirrored (y -> -y). Default capability,
# kinematic mode: 24 runs.
name: barn
description: BARN-like cellular-automaton clutter, scaled x2; mirrored twins
mode: kinematic
methods: [capsule]
entries:
  - family: barn
    params: {fill: 0.2, smoothing: 2}
    seeds: [3000, 3001, 3002, 3003]
  - family: barn
    params: {fill: 0.25, smoothing: 3}
    seeds: [3004, 3005, 3006, 3007]
  - family: barn
    params: {fill: 0.3, smoothing: 4}
    seeds: [3008, 3009, 3010, 3011]
  - family: barn
    params: {fill: 0.35, smoothing: 3}
    seeds: [3012, 3013, 3014, 3015]
  - family: barn
    params: {fill: 0.3, smoothing: 3}
    seeds: [3016, 3017, 3018, 3019]
    mirror_twins: true
