# A 0.9 m x 0.45 m base on three omni wheels (fpm_drake/models/three_omni_base.urdf)
# through a 1.25 m gap between two columns, met at 30 degrees: it fits only
# turned side-on (its depth 0.45 m + 2 d_s = 1.05 m). Its wheels, capsule and
# mass are read from the model. The full capability, every default.
name: three_omni_gap
description: >-
  A three-omni-wheel base (0.9 m x 0.45 m) passes a 1.25 m gap between two
  columns, met at 30 degrees, turned side-on.
method: capsule
robot:
  model: package://fpm_drake/three_omni_base.urdf
  start: {x: -3.0, y: -1.7, theta: 0.5}
goal: {x: 3.0, y: 1.7, theta: 0.5}
world:
  cylinders:
    - {name: column_left, x: -0.4625, y: 0.8011, radius: 0.3}
    - {name: column_right, x: 0.4625, y: -0.8011, radius: 0.3}
  walls:
    - {name: wall_left, start: [-0.6125, 1.0609], end: [-2.8125, 4.8714]}
    - {name: wall_right, start: [0.6125, -1.0609], end: [2.8125, -4.8714]}
