# The paper's Fig. 1 situation: two wide robots (1 m across, FPM capsule case
# each, deciding alone from their own scans) meet head on in a 2.5 m corridor —
# too narrow for both to pass side by side square-on. Neither talks to the
# other; each tracks the other as a moving obstacle and keeps right. The full
# capability, every default.
name: corridor_meeting
description: >-
  Paper Fig. 1: two wide robots meet head on in a 2.5 m corridor; each tracks
  the other and keeps right, and both reach their goals without contact.
method: capsule
robot:
  start: {x: 0.0, y: -0.1, theta: 0.0}
goal: {x: 10.0, y: 0.0, theta: 0.0}
other_robots:
  - name: oncoming
    start: {x: 10.0, y: 0.1, theta: 3.141592653589793}
    goal: {x: 0.0, y: 0.0, theta: 3.141592653589793}
world:
  walls:
    - {name: wall_left, start: [-2.0, 1.3], end: [12.0, 1.3]}
    - {name: wall_right, start: [-2.0, -1.3], end: [12.0, -1.3]}
simulation:
  duration: 150.0
