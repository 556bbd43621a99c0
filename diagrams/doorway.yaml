# A 1.2 m door in a 14 m wall, 1 m off the straight way and met at 30°: the
# 1 m wide robot must find the door (path guidance on the map it builds from
# its own scans) and turn side-on to pass (passage alignment). The full
# capability, every default: no setting here pins the paper's behaviour.
name: doorway
description: >-
  A 1.2 m doorway in a long wall, offset 1 m from the straight way and met at
  30 degrees: guidance on the sensed map finds it, passage alignment turns the
  robot side-on to pass.
method: capsule
robot:
  start: {x: -3.1, y: -1.6, theta: 0.36}
goal: {x: 3.07, y: 1.68, theta: 0.5}
world:
  walls:
    - {name: wall_low, start: [0.0, -7.0], end: [0.0, 0.4]}
    - {name: wall_high, start: [0.0, 1.6], end: [0.0, 7.0]}
