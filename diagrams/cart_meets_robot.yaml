# Robots of different sizes in one world: the 1.4 m mecanum cart meets the
# 1.0 m wide robot head on in a 2.6 m corridor. Each has its own model (its
# capsule, wheels and mass) and tracks the other from its scans (the other's
# true extent, as the scan sees it). Neither can pass the other broadside:
# each turns side-on and keeps right, and they pass inside the corridor (the
# robot at its goal at 21.6 s, the cart at 26.4 s; no contact). The full
# capability.
name: cart_meets_robot
description: >-
  The 1.4 m mecanum cart and the 1.0 m wide robot meet head on in a 2.6 m
  corridor and pass each other inside it, side-on; both reach their goals, no
  contact.
method: capsule
robot:
  model: package://fpm_drake/mecanum_cart.urdf
  start: {x: 0.0, y: -0.1, theta: 0.0}
goal: {x: 10.0, y: 0.0, theta: 0.0}
other_robots:
  - name: wide_robot
    model: package://fpm_drake/wide_robot.urdf
    start: {x: 10.0, y: 0.1, theta: 3.141592653589793}
    goal: {x: 0.0, y: 0.0, theta: 3.141592653589793}
world:
  walls:
    - {name: wall_left, start: [-2.0, 1.35], end: [12.0, 1.35]}
    - {name: wall_right, start: [-2.0, -1.35], end: [12.0, -1.35]}
simulation:
  duration: 150.0
