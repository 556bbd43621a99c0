# A 1.4 m x 0.6 m cart on four mecanum wheels (fpm_drake/models/mecanum_cart.urdf)
# through a 1.3 m door in a long wall, offset from the straight way: it fits
# only turned side-on (its depth 0.6 m + 2 d_s = 1.2 m). Its wheels, capsule
# and mass are read from the model. The full capability, every default.
name: mecanum_cart_doorway
description: >-
  A wide mecanum cart (1.4 m x 0.6 m) finds a 1.3 m door 0.8 m off the
  straight way and turns side-on to pass it.
method: capsule
robot:
  model: package://fpm_drake/mecanum_cart.urdf
  start: {x: -3.2, y: -1.0, theta: 0.2}
goal: {x: 3.2, y: 1.0, theta: 0.0}
world:
  walls:
    - {name: wall_low, start: [0.0, -7.0], end: [0.0, 0.15]}
    - {name: wall_high, start: [0.0, 1.45], end: [0.0, 7.0]}
