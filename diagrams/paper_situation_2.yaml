# Paper §4.1.2, Situation II (Fig. 11b, 12b): the robot is turned +pi/4, its
# narrow side toward the gap; the FPM chooses the direction through the gap,
# reported as 1.37 rad clockwise from the front.
name: paper_situation_2
description: >-
  Paper §4.1 Situation II: robot at (1, 2) heading +pi/4, columns at (1.5, 0.5)
  and (3, 2); expected phi_out = 1.37 rad clockwise (through the gap).
method: capsule
robot:
  start: {x: 1.0, y: 2.0, theta: 0.7853981633974483}
  capsule: {radius: 0.3, left: 0.3, right: 0.3}
goal: {x: 4.0, y: 0.0, theta: 0.0}
world:
  cylinders:
    - {name: column_a, x: 1.5, y: 0.5, radius: 0.3}
    - {name: column_b, x: 3.0, y: 2.0, radius: 0.3}
# The paper's own method: no path guidance, no passage alignment, no tracking
# of movers, no translational hysteresis, no final approach, no finite-move
# notches, no goal-heading snap (all ours).
controller:
  guidance: {mode: none}
  passage: {enabled: false}
  tracking: {enabled: false}
  translational: {hysteresis: 0.0, approach_radius: 0.0, recede_speed: 0.0, travel: 0.0}
  rotational: {goal_snap_radius: 0.0}
