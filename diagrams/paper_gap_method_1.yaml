# Paper §4.2 (Figs. 13-14): start (0, 0) heading 0, goal (8, 0) heading 0,
# columns of radius 0.3 m at (2.5, ±1.2) and (2.5, ±1.8).
# Method I (conventional): the robot is a circle of radius 0.6 m and does not control its rotation. The paper (Fig. 13): it does not pass between the inner columns, does not collide, and does not reach the goal.
name: paper_gap_method_1
description: >-
  Paper §4.2 gap, Method I (conventional): the robot is a circle of radius 0.6 m and does not control its rotation. The paper (Fig. 13): it does not pass between the inner columns, does not collide, and does not reach the goal.
method: circle
robot:
  start: {x: 0.0, y: 0.0, theta: 0.0}
  capsule: {radius: 0.3, left: 0.3, right: 0.3}
goal: {x: 8.0, y: 0.0, theta: 0.0}
world:
  cylinders:
    - {name: column_inner_left, x: 2.5, y: 1.2, radius: 0.3}
    - {name: column_inner_right, x: 2.5, y: -1.2, radius: 0.3}
    - {name: column_outer_left, x: 2.5, y: 1.8, radius: 0.3}
    - {name: column_outer_right, x: 2.5, y: -1.8, radius: 0.3}
simulation:
  duration: 60.0
# The paper's own method: no path guidance, no passage alignment, no tracking
# of movers, no translational hysteresis, no final approach, no finite-move
# notches, no goal-heading snap (all ours).
controller:
  guidance: {mode: none}
  passage: {enabled: false}
  tracking: {enabled: false}
  translational: {hysteresis: 0.0, approach_radius: 0.0, recede_speed: 0.0, travel: 0.0}
  rotational: {goal_snap_radius: 0.0}
