# The gap sweep for each shipped robot model side by side: the narrowest gap
# each passes *through*, between two walls and two columns, head on and at
# 30 degrees. Each model must pass from its own least extent + 2 d_s + 5 %:
# wide_robot 0.4 m -> 1.05 m, mecanum_cart 0.6 m -> 1.26 m,
# three_omni_base 0.45 m -> 1.1025 m (so its grid holds 1.11). Method II (the
# capsule), kinematic mode.
name: gap_sweep_models
description: gap widths 0.9-2.0 m, walls and columns, 0 and 30 degrees, for each shipped robot model
mode: kinematic
methods: [capsule]
entries:
  - family: gap
    grid: {width: [0.9, 1.0, 1.05, 1.1, 1.15, 1.2, 1.26, 1.3, 1.4, 1.6, 2.0],
           approach_angle: [0.0, 0.5236]}
    options: {kind: walls}
    params: {duration: 50.0}
    robot: package://fpm_drake/wide_robot.urdf
  - family: gap
    grid: {width: [0.9, 1.0, 1.05, 1.1, 1.15, 1.2, 1.26, 1.3, 1.4, 1.6, 2.0],
           approach_angle: [0.0, 0.5236]}
    options: {kind: columns}
    params: {duration: 50.0}
    robot: package://fpm_drake/wide_robot.urdf
  - family: gap
    grid: {width: [0.9, 1.0, 1.05, 1.1, 1.15, 1.2, 1.26, 1.3, 1.4, 1.6, 2.0],
           approach_angle: [0.0, 0.5236]}
    options: {kind: walls}
    params: {duration: 50.0}
    robot: package://fpm_drake/mecanum_cart.urdf
  - family: gap
    grid: {width: [0.9, 1.0, 1.05, 1.1, 1.15, 1.2, 1.26, 1.3, 1.4, 1.6, 2.0],
           approach_angle: [0.0, 0.5236]}
    options: {kind: columns}
    params: {duration: 50.0}
    robot: package://fpm_drake/mecanum_cart.urdf
  - family: gap
    grid: {width: [0.9, 1.0, 1.05, 1.1, 1.11, 1.15, 1.2, 1.26, 1.3, 1.4, 1.6, 2.0],
           approach_angle: [0.0, 0.5236]}
    options: {kind: walls}
    params: {duration: 50.0}
    robot: package://fpm_drake/three_omni_base.urdf
  - family: gap
    grid: {width: [0.9, 1.0, 1.05, 1.1, 1.11, 1.15, 1.2, 1.26, 1.3, 1.4, 1.6, 2.0],
           approach_angle: [0.0, 0.5236]}
    options: {kind: columns}
    params: {duration: 50.0}
    robot: package://fpm_drake/three_omni_base.urdf
