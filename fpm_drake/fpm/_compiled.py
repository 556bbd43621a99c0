"""The compiled twins of the kernels (:func:`fpm_drake.fpm.backend.kernel`):
each takes its numpy reference's arguments, hands the numbers to
``fpm_drake.fpm._core`` and builds the reference's result from what comes
back.

The core returns ``NotImplemented`` where the inputs leave its domain
(non-finite obstacles or goal, sizes that do not match, a grid size out of
range); the twin then runs the reference, which gives its own answer or
error. What is computed once per process in Python (the cached capsule
contour and beam directions, Python's own ``math.hypot`` of the goal, which
is not libm's, and :func:`~fpm_drake.fpm.translational.notch_travel`) is
passed in.
"""

from __future__ import annotations

import math
import operator

import numpy as np

from fpm_drake.fpm import (
    _core,
    guidance_step,
    kinematics,
    passage,
    planar_scene,
    rotational,
    safety,
    step,
    tracking,
    translational,
)
from fpm_drake.fpm import capsule as capsule_module
from fpm_drake.fpm import wheel_step as wheel_step_module
from fpm_drake.fpm.capsule import capsule_contour_on_grid
from fpm_drake.fpm.directions import (
    MAX_DIRECTIONS,
    MIN_DIRECTIONS,
    grid_cos_sin,
    grid_unit_vectors,
)
from fpm_drake.fpm.planner import NEIGHBOURS, path_following
from fpm_drake.fpm.planner import evidence as evidence_module
from fpm_drake.fpm.se2 import route, validity

_NAN = math.nan


def _shape(c) -> tuple[float, float, float]:
    return (c.radius, c.left, c.right)


def translational_decision(params, p_RQ, obstacle_radii, p_RG, previous_direction_R=None,
                           with_narrow_outline=False, for_ever=False):
    t = params.translational
    g_x, g_y = float(p_RG[0]), float(p_RG[1])
    travel = math.inf if for_ever else translational.notch_travel(t, p_RG)
    result = _core.translational_decision(
        params.num_directions, _shape(params.capsule), p_RQ, obstacle_radii, g_x, g_y,
        math.hypot(g_x, g_y), travel,
        _NAN if previous_direction_R is None else previous_direction_R,
        bool(with_narrow_outline), t.safety_distance, t.sensing_range, t.epsilon, t.eta,
        t.v_max, t.v_min, t.hysteresis, t.approach_radius, t.recede_speed,
        params.rotational.goal_snap_radius, t.approach_deceleration,
        params.control_period)
    if result is NotImplemented:
        return translational.translational_decision.reference(
            params, p_RQ, obstacle_radii, p_RG, previous_direction_R, with_narrow_outline,
            for_ever)
    return translational.TranslationalDecision(*result)


def obstacle_pmfs(directions, capsules, p_RQ, obstacle_radii, safety_distance, sensing_range,
                  travel=math.inf):
    result = _core.obstacle_pmfs(len(directions), [_shape(c) for c in capsules], p_RQ,
                                 obstacle_radii, safety_distance, sensing_range, travel)
    if result is NotImplemented:
        return translational.obstacle_pmfs.reference(directions, capsules, p_RQ, obstacle_radii,
                                                     safety_distance, sensing_range, travel)
    return result


def swept_clearance(capsule, p_RQ, radii, headings_R, direction_R, travel=math.inf,
                    exact_below=math.inf):
    result = _core.swept_clearance(_shape(capsule), p_RQ, radii, headings_R, direction_R, travel,
                                   exact_below)
    if result is NotImplemented:
        return capsule_module.swept_clearance.reference(capsule, p_RQ, radii, headings_R,
                                                        direction_R, travel, exact_below)
    return result


def align(params, p_RQ, radii, p_RG, usual_heading_R, current_best, state, mu_goal=None,
          mu_obstacle_narrow=None):
    if not passage.applies(params):  # the reference's first answer: nothing to compute
        return passage.AlignmentDecision(None, passage.AlignmentState(), math.nan, 0.0, math.inf)
    t, p = params.translational, params.passage
    g_x, g_y = float(p_RG[0]), float(p_RG[1])
    result = _core.align(
        params.num_directions, _shape(params.capsule), p_RQ, radii, g_x, g_y,
        math.hypot(g_x, g_y), usual_heading_R, current_best, bool(state.aligning), state.side,
        state.narrow_direction_R, state.travelled, mu_goal, mu_obstacle_narrow,
        t.safety_distance, t.sensing_range, t.epsilon, t.eta, p.enter_gain, p.margin,
        p.exit_margin, p.slack, p.min_travel, p.horizon, p.num_headings)
    if result is NotImplemented:
        return passage.align.reference(params, p_RQ, radii, p_RG, usual_heading_R,
                                       current_best, state, mu_goal, mu_obstacle_narrow)
    target, aligning, side, keeps_travelled, direction, grade, now = result
    following = passage.AlignmentState(aligning, side, direction,
                                       state.travelled if keeps_travelled else 0.0)
    return passage.AlignmentDecision(target, following, direction, grade, now)


def rotational_decision(params, ranges, p_RG, goal_heading_R, previous_target_R=None,
                        aligned_heading_R=None, turning=0.0):
    r, t = params.rotational, params.translational
    n = params.num_directions
    g_x, g_y = float(p_RG[0]), float(p_RG[1])
    result = _core.rotational_decision(
        n, ranges, capsule_contour_on_grid(params.capsule, n), g_x, g_y, math.hypot(g_x, g_y),
        goal_heading_R, _NAN if previous_target_R is None else previous_target_R,
        aligned_heading_R is not None,
        _NAN if aligned_heading_R is None else aligned_heading_R, turning,
        t.sensing_range, params.alpha, t.epsilon, t.eta, r.enabled, r.front_back_symmetric,
        r.window_half_width, r.omega_max, r.omega_min, r.omega_gain, r.heading_deadband,
        r.hysteresis, r.goal_heading_radius, r.goal_snap_radius, params.control_period)
    if result is NotImplemented:
        return rotational.rotational_decision.reference(params, ranges, p_RG, goal_heading_R,
                                                        previous_target_R, aligned_heading_R,
                                                        turning)
    return rotational.RotationalDecision(*result)


def _grid_sized(ranges) -> bool:
    return MIN_DIRECTIONS <= len(ranges) <= MAX_DIRECTIONS


def sector_clearance(capsule, ranges, direction, half_width):
    if _grid_sized(ranges):
        result = _core.sector_clearance(ranges, capsule_contour_on_grid(capsule, len(ranges)),
                                        direction, half_width)
        if result is not NotImplemented:
            return result
    return safety.sector_clearance.reference(capsule, ranges, direction, half_width)


def scan_returns(capsule, ranges):
    if _grid_sized(ranges):
        result = _core.scan_returns(_shape(capsule), ranges, grid_unit_vectors(len(ranges)))
        if result is not NotImplemented:
            return safety.ScanReturns(*result)
    return safety.scan_returns.reference(capsule, ranges)


def motion_allowed(capsule, ranges, params, rotation=0.0, translation_R=(0.0, 0.0), returns=None):
    if rotation == 0.0 and translation_R[0] == 0.0 and translation_R[1] == 0.0:
        return True
    if returns is None:
        returns = safety.scan_returns(capsule, ranges)
    if not returns.seeing:
        return False  # nothing valid to judge by
    if len(returns.points) == 0:
        return True  # nothing within range
    result = _core.motion_allowed(_shape(capsule), returns.points, returns.clearance, len(ranges),
                                  rotation, translation_R[0], translation_R[1],
                                  params.stop_clearance)
    if result is NotImplemented:
        return safety.motion_allowed.reference(capsule, ranges, params, rotation, translation_R,
                                               returns)
    return result


def carrot(path, position_W, lookahead, clearance=None, grid=None, min_clearance=0.0):
    line = path if isinstance(path, path_following.Polyline) else path_following.Polyline.of(path)
    if len(line.points) == 1:  # the reference's first answer: nothing to compute
        return path_following.Carrot(line.points[0].copy(), 0.0, 0.0, 0)
    step = grid.resolution if grid is not None else max(float(np.median(line.safe)), 1e-3)
    sighted = (clearance is not None and grid is not None and isinstance(clearance, np.ndarray)
               and clearance.dtype == np.float64)
    result = NotImplemented
    if sighted or clearance is None or grid is None:
        origin, rows, columns = ((grid.origin, *grid.shape) if sighted else ((0.0, 0.0), 0, 0))
        result = _core.carrot(
            line.start, line.segment, line.length, line.safe, line.along,
            float(position_W[0]), float(position_W[1]), float(lookahead), float(step),
            clearance if sighted else None, float(origin[0]), float(origin[1]),
            float(grid.resolution) if sighted else 0.0, int(rows), int(columns),
            float(min_clearance))
    if result is NotImplemented:
        return path_following.carrot.reference(path, position_W, lookahead, clearance, grid,
                                               min_clearance)
    x, y, ahead_x, ahead_y, m, remaining, k = result
    if math.hypot(ahead_x, ahead_y) <= 1e-9:
        ahead_x, ahead_y = map(float, line.segment[m])
    return path_following.Carrot(np.array([x, y]), math.atan2(ahead_y, ahead_x), remaining, k)


def update_tracks(tracks, centres, radii, t, params, agent=None):
    centres = np.asarray(centres, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    agent = (np.zeros(len(centres), dtype=bool) if agent is None
             else np.asarray(agent, dtype=bool).reshape(-1))
    result = NotImplemented
    if (tracks.ids.dtype == tracks.hits.dtype == np.int64 and tracks.agent.dtype == np.bool_
            and len(radii) == len(centres) == len(agent)):
        result = _core.update_tracks(
            tracks.ids, tracks.position, tracks.velocity, tracks.radius, tracks.last_seen,
            tracks.hits, tracks.agent, tracks.next_id, tracks.stamp, centres, radii, agent,
            t, params.gate, params.max_speed, params.alpha, params.beta, params.forget_after)
    if result is NotImplemented:
        return tracking.update_tracks.reference(tracks, centres, radii, t, params, agent)
    return tracking.Tracks(*result, t)


_TRACKING_LAWS: dict = {}  # id(law) → (law, its packed arrays or None)


def _packed_law(law):
    """(indices, numbers, forward) of a TrackingLaw for the core, made once
    per law (it is frozen, and only tuples are taken for its rows and
    pairs); None where the reference must judge it: another type of law, an
    index that is not an integer, a number that is not a double (an int
    limit's −0 is +0 in Python), a row entry that is neither a double nor
    an int within ±2⁵³, a zero divisor (τ, the wheel radius) or a force
    limit that is not positive (Python raises where it divides by a zero
    norm), rows or pairs of other shapes or types."""
    entry = _TRACKING_LAWS.get(id(law))
    if entry is not None and entry[0] is law:
        return entry[1]
    if type(law) is not kinematics.TrackingLaw:
        return None
    numbers = (law.mass, law.inertia, law.time_constant, law.max_force, law.max_torque,
               law.wheel_gain, law.wheel_radius)
    packed = None
    try:
        rows, pairs = law.forward, law.wheel_indices
        if (type(rows) is tuple and all(type(row) is tuple for row in rows)
                and type(pairs) is tuple and all(type(p) is tuple and len(p) == 2 for p in pairs)
                and all(type(v) in _DOUBLES for v in numbers) and all(
                    _plain_number(v) for row in rows for v in row)
                and law.time_constant != 0 and law.wheel_radius != 0 and law.max_force > 0):
            indices = [operator.index(v) for v in (law.theta_index, law.velocity_index,
                                                    law.force_index, law.num_velocities)]
            indices += [operator.index(v) for pair in pairs for v in pair]
            packed = (np.array(indices, dtype=np.int64), np.array(numbers, dtype=float),
                      np.array(rows, dtype=float))
    except (TypeError, ValueError, OverflowError):
        pass
    if len(_TRACKING_LAWS) >= 64:
        _TRACKING_LAWS.clear()
    _TRACKING_LAWS[id(law)] = (law, packed)
    return packed


_DOUBLES = (float, np.float64)  # what Python computes with as the core does


def _plain_number(value) -> bool:
    """A double, or an int a double holds exactly (Python's arithmetic on it
    is then the core's)."""
    if type(value) is int:
        return abs(value) <= 2 ** 53
    return type(value) in _DOUBLES


def tracking_force(law, state, motor_speeds):
    packed = _packed_law(law)
    result = NotImplemented
    if packed is not None:
        # (As the reference converts them, with its errors.)
        state = np.asarray(state, dtype=float)
        motor_speeds = np.asarray(motor_speeds, dtype=float)
        result = _core.tracking_force(*packed, state, motor_speeds)
    if result is NotImplemented:
        return kinematics.tracking_force.reference(law, state, motor_speeds)
    return result


def update_evidence(evidence, grid, X_WR, ranges, directions_R, max_range, movers=None,
                    movable=None):
    result = NotImplemented
    # Scalars the reference computes with in double (a float32 cell size or
    # range keeps some of its arithmetic in float32), a shape of integers.
    if (isinstance(evidence, np.ndarray) and evidence.dtype == np.int16
            and all(type(v) in (int, np.int64) for v in grid.shape)
            and evidence.shape == tuple(grid.shape) and len(X_WR) >= 3
            and all(type(v) in (*_DOUBLES, int) for v in (grid.resolution, max_range))
            and (movers is None or not len(movers[0]))):
        x, y, theta = map(float, X_WR[:3])
        # (As the reference converts them, with its errors.)
        ranges = np.asarray(ranges, dtype=float)
        directions_R = np.asarray(directions_R, dtype=float)
        has_movable = movable is not None
        result = _core.update_evidence(
            evidence, float(grid.origin[0]), float(grid.origin[1]), float(grid.resolution),
            x, y, theta, ranges, directions_R, float(max_range),
            np.asarray(movable, dtype=bool) if has_movable else _NO_FLAGS, has_movable)
    if result is NotImplemented:
        return evidence_module.update_evidence.reference(evidence, grid, X_WR, ranges,
                                                         directions_R, max_range, movers, movable)
    return result


_NO_FLAGS = np.zeros(0, dtype=bool)


def range_scan(scene, X_WR, directions_R, max_range):
    directions_R = np.asarray(directions_R, dtype=float)
    result = NotImplemented
    if planar_scene._is_grid(directions_R):
        x, y, theta = map(float, X_WR)
        cos_R, sin_R = grid_cos_sin(len(directions_R))
        result = _core.range_scan(scene.circles, scene.boxes, scene.movable_boxes, x, y, theta,
                                  cos_R, sin_R, float(max_range))
    if result is NotImplemented:
        return planar_scene.range_scan.reference(scene, X_WR, directions_R, max_range)
    ranges, hit_box, hit_movable = result
    return planar_scene.RangeScan(ranges, hit_box, np.array([x, y, theta]),
                                  hit_movable=hit_movable)


def detect_obstacles(scene, X_WR, sensing_range, scan, directions_R):
    directions_R = np.asarray(directions_R)
    result = NotImplemented
    if planar_scene._is_grid(directions_R):
        x, y, theta = map(float, X_WR)
        cos_R, sin_R = grid_cos_sin(len(directions_R))
        result = _core.detect_obstacles(scene.circles, x, y, theta, float(sensing_range),
                                        scan.ranges, scan.hit_box, cos_R, sin_R)
    if result is NotImplemented:
        return planar_scene.detect_obstacles.reference(scene, X_WR, sensing_range, scan,
                                                       directions_R)
    p_RQ, radii, num_circles = result
    return planar_scene.DetectedObstacles(p_RQ, radii, int(num_circles), stamp=scan.stamp)


_STEPS = np.array(NEIGHBOURS, dtype=np.int64)


def grid_cost_to_go(cost, resolution, sources):
    cost = np.asarray(cost)
    result = NotImplemented
    if cost.ndim == 2 and cost.dtype == np.float64 and math.isfinite(resolution):
        # The reference's edge factors, in Python's arithmetic.
        half = np.array([0.5 * resolution * math.hypot(di, dj) for di, dj in NEIGHBOURS])
        result = _core.grid_cost_to_go(cost, _STEPS, half,
                                       np.asarray(sources, dtype=np.int64).reshape(-1))
    if result is NotImplemented:
        return route.grid_cost_to_go.reference(cost, resolution, sources)
    return result


def _fills(clearance, grid) -> bool:
    """``clearance`` is a float64 map of ``grid``'s shape (what the core reads)."""
    return clearance.dtype == np.float64 and clearance.shape == tuple(grid.shape)


def centred_pose_clearance(clearance, grid, poses_U, footprint):
    poses = np.asarray(poses_U, dtype=float).reshape(-1, 3)
    clearance = np.asarray(clearance)
    result = NotImplemented
    if _fills(clearance, grid):
        result = _core.centred_pose_clearance(clearance, int(grid.shape[0]), int(grid.shape[1]),
                                              poses, footprint.core, float(footprint.radius),
                                              float(grid.resolution))
    if result is NotImplemented:
        return validity.centred_pose_clearance.reference(clearance, grid, poses_U, footprint)
    return result


def first_blocked(path, clearance, grid, position, min_clearance):
    clearance = np.asarray(clearance)
    result = NotImplemented
    if _fills(clearance, grid):
        result = _core.first_blocked(
            path.points, path.start, path.segment, path.length, path.safe, path.along,
            clearance, int(grid.shape[0]), int(grid.shape[1]), float(grid.origin[0]),
            float(grid.origin[1]), float(grid.resolution), float(position[0]),
            float(position[1]), float(min_clearance), guidance_step.BLOCKED_CHECK_DISTANCE)
    if result is NotImplemented:
        return guidance_step.first_blocked.reference(path, clearance, grid, position,
                                                     min_clearance)
    return result


def poses_blocked(poses, path, clearance, grid, progress, footprint):
    clearance = np.asarray(clearance)
    result = NotImplemented
    if _fills(clearance, grid) and len(path.along) == len(poses.X_WR):
        result = _core.poses_blocked(
            path.along, poses.X_WR, poses.clearance, float(poses.kept_clearance),
            float(progress), guidance_step.BLOCKED_CHECK_DISTANCE, clearance,
            int(grid.shape[0]), int(grid.shape[1]), float(grid.origin[0]), float(grid.origin[1]),
            float(grid.resolution), footprint.core, float(footprint.radius))
    if result is NotImplemented:
        return guidance_step.poses_blocked.reference(poses, path, clearance, grid, progress,
                                                     footprint)
    return result


def follow_poses(poses, path, position, theta, lookahead, resolution, previous):
    result = _core.follow_poses(
        poses.X_WR, poses.constrained, poses.admissible, poses.leads_on, poses.bin_headings,
        poses.clearance, bool(poses.start_snapped), path.start, path.segment, path.length,
        path.safe, path.along, float(position[0]), float(position[1]), float(theta),
        float(lookahead), float(resolution), float(previous), guidance_step.HEADING_BINS,
        guidance_step.TURN_TOLERANCE)
    if result is NotImplemented:
        return guidance_step.follow_poses.reference(poses, path, position, theta, lookahead,
                                                    resolution, previous)
    progress, heading, table, carrot, held, clearance = result
    return guidance_step.PoseFollowing(
        progress, heading, guidance_step.ALL_ADMISSIBLE if table is None else table, carrot,
        bool(held), clearance)


_PRODUCT_PROBES = 64
_product_order_holds: dict = {}


def product_order_holds(num_wheels: int) -> bool:
    """Whether the core's wheel-speed sum (``_core.wheel_speeds``) gives numpy's
    ``twist @ J.T`` bit for bit for ``num_wheels`` wheels on this machine.

    numpy hands that product to its BLAS, whose summation order is the BLAS
    kernel's for the CPU (OpenBLAS picks one at load time). The core sums in
    the order the x86-64 AVX2 kernels use; on the first call for a wheel count
    this compares both on random Jacobians and twists (signed zeros, tiny and
    large magnitudes among them). Where they differ the wheel step runs its
    numpy reference."""
    holds = _product_order_holds.get(num_wheels)
    if holds is None:
        rng = np.random.default_rng(num_wheels)
        shape = (_PRODUCT_PROBES, num_wheels + 1, 3)
        values = rng.standard_normal(shape) * 10.0 ** rng.integers(-8, 9, size=shape)
        # Zeros of either sign in every fourth twist; every eighth one still.
        zero = (rng.random((_PRODUCT_PROBES, 3)) < np.where(
            np.arange(_PRODUCT_PROBES) % 8 == 0, 1.0, 0.5)[:, None])
        zero[np.arange(_PRODUCT_PROBES) % 4 != 0] = False
        values[:, -1][zero] = rng.choice([-0.0, 0.0], size=int(zero.sum()))
        holds = True
        for probe in values:
            jacobian, twist = np.ascontiguousarray(probe[:-1]), probe[-1].copy()
            compiled, numpy = _core.wheel_speeds(jacobian, twist), twist @ jacobian.T
            if not (compiled.view(np.uint64) == numpy.view(np.uint64)).all():
                holds = False
                break
        _product_order_holds[num_wheels] = holds
    return holds


def _int_sized(value) -> bool:
    """A finite number whose int() a C++ long holds (what the core takes)."""
    return math.isfinite(value) and abs(value) < 4e18


def wheel_step(jacobian, max_wheel_speed, control_period, motor_time_constant, now,
               failed_wheel, response, suspect_counts, last_measured, last_command,
               command_before_last, measured, twist_R, roller_move=False):
    result = NotImplemented
    jacobian = np.asarray(jacobian, dtype=float)
    if (jacobian.ndim == 2 and jacobian.flags.c_contiguous
            and _int_sized(failed_wheel) and _int_sized(response)
            and product_order_holds(len(jacobian))):
        result = _core.wheel_step(
            jacobian, max_wheel_speed, control_period, motor_time_constant, now,
            int(failed_wheel), int(response), suspect_counts, last_measured, last_command,
            command_before_last, measured, twist_R, bool(roller_move))
    if result is NotImplemented:
        return wheel_step_module.wheel_step.reference(
            jacobian, max_wheel_speed, control_period, motor_time_constant, now, failed_wheel,
            response, suspect_counts, last_measured, last_command, command_before_last,
            measured, twist_R, roller_move)
    twist, speeds, scale, failed, response, suspects = result
    return wheel_step_module.WheelStep(twist, speeds, scale, failed, response, suspects)


def control_step(params, wheels, memory, observation, motor_time_constant=0.0):
    tracks = observation.tracks
    jacobian = wheels.jacobian
    actuator = memory.actuator_status
    result = NotImplemented
    kept = [getattr(memory, name) is not None for name in step.PMF_OUTPUTS]
    pmfs = all(kept)
    if ((pmfs or not any(kept)) and MIN_DIRECTIONS <= params.num_directions <= MAX_DIRECTIONS
            and (tracks is None or not tracks.dynamic(params.tracking))
            and jacobian.dtype == np.float64 and jacobian.flags.c_contiguous
            and len(actuator) == 2 and _int_sized(actuator[0]) and _int_sized(actuator[1])
            and product_order_holds(len(jacobian))):
        t, r, a, s = params.translational, params.rotational, params.passage, params.safety
        n, c = params.num_directions, params.capsule
        numbers = np.array([
            n, c.radius, c.left, c.right,
            t.safety_distance, t.sensing_range, t.epsilon, t.eta, t.v_max, t.v_min,
            t.hysteresis, t.approach_radius, t.recede_speed, r.goal_snap_radius,
            t.approach_deceleration, params.control_period,
            t.travel, params.guidance.plan_clearance_margin, passage.applies(params),
            a.enter_gain, a.margin, a.exit_margin, a.slack, a.min_travel, a.horizon,
            a.num_headings,
            params.alpha, r.enabled, r.front_back_symmetric, r.window_half_width, r.omega_max,
            r.omega_min, r.omega_gain, r.heading_deadband, r.hysteresis, r.goal_heading_radius,
            s.enabled, s.stale_timeout, s.min_valid_fraction, s.sector_half_width,
            s.stop_clearance, s.slow_clearance,
            motor_time_constant, tracks is not None, wheels.max_wheel_speed], dtype=float)
        scan, obstacles = observation.scan, observation.obstacles
        planned = observation.planned_heading
        clearance = observation.planned_clearance
        result = _core.control_step(
            numbers, capsule_contour_on_grid(c, n), grid_unit_vectors(n), jacobian,
            observation.time, observation.robot_state, observation.goal, obstacles.p_RQ,
            obstacles.radii, scan.ranges, scan.stamp, scan.valid_fraction, scan.X_WR,
            observation.measured_wheel_speeds, planned is not None,
            _NAN if planned is None else planned, observation.admissible_headings,
            clearance is not None, _NAN if clearance is None else clearance,
            memory.translational_command, memory.rotational_command, memory.alignment,
            int(actuator[0]), int(actuator[1]), memory.suspect_counts, memory.last_command,
            memory.command_before_last, memory.last_measured, memory.last_sight,
            float(memory.stopped_steps[0]), pmfs)
    if result is NotImplemented:
        return step.control_step.reference(params, wheels, memory, observation,
                                           motor_time_constant)
    return step.ControllerMemory.from_vector(result, params.num_directions, pmfs, len(jacobian))
