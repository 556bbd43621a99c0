"""Per-run metrics (added to summary.json) and the statistics of many runs.

Per run: outcome flags, time to goal, path length, minimum clearance, the share
of time closer than the safety distance d_s, smoothness (mean |jerk|, mean
|angular acceleration|), the controllers' compute time per step and a
BARN-style score ``success · OT / clip(AT, 2·OT, 8·OT)`` with the optimal time
``OT = shortest-path length / v_max`` and the actual time AT.
"""

from __future__ import annotations

import math

import numpy as np

from fpm_drake.fpm import planner
from fpm_drake.fpm.planar_scene import PlanarScene
from fpm_drake.fpm.safety import STOPPED_BLACKOUT, STOPPED_STALE

GRID_RESOLUTION = 0.1
"""[m] cell size of the shortest-path grid."""
GRID_MARGIN = 2.0
"""[m] the least margin of the grid around start and goal (half their
distance if that is more)."""
MAX_GRID_CELLS = 40_000


def shortest_path_length(scene: PlanarScene, start, goal, inflation: float,
                         resolution: float = GRID_RESOLUTION) -> tuple[float, bool]:
    """The shortest grid path from start to goal around the obstacles inflated
    by ``inflation`` (the planner's :func:`fpm_drake.fpm.planner.shortest_path_length`,
    the same Dijkstra the path guidance runs). (length [m], found)."""
    return planner.shortest_path_length(scene, start, goal, inflation, resolution,
                                        GRID_MARGIN, MAX_GRID_CELLS)


def barn_score(success: bool, optimal_time: float, actual_time: float | None) -> float:
    """``success · OT / clip(AT, 2·OT, 8·OT)`` (BARN-style; 0 without success)."""
    if not success or actual_time is None or optimal_time <= 0.0:
        return 0.0
    return optimal_time / min(max(actual_time, 2.0 * optimal_time), 8.0 * optimal_time)


def smoothness(trajectory) -> tuple[float, float]:
    """(mean |jerk| [m/s³], mean |angular acceleration| [rad/s²]) by finite
    differences of the logged world-frame velocities."""
    t = np.asarray(trajectory["t"])
    if len(t) < 4:
        return 0.0, 0.0
    dt = np.diff(t)
    dt[dt <= 0] = np.nan
    acceleration = np.stack([np.diff(trajectory["v_x"]), np.diff(trajectory["v_y"])]) / dt
    t_mid = 0.5 * (t[1:] + t[:-1])
    jerk = np.diff(acceleration, axis=1) / np.diff(t_mid)
    angular = np.diff(trajectory["omega"]) / dt
    return (float(np.nanmean(np.hypot(jerk[0], jerk[1]))), float(np.nanmean(np.abs(angular))))


def fastest_mover_speed(scenario) -> float:
    """[m/s] the highest speed of any moving cylinder (constant velocity or
    along waypoints) or other robot (its v_max, the scenario's controller)."""
    speeds = [float(np.hypot(*m.velocity)) if not m.waypoints else float(m.speed)
              for m in scenario.world.moving_cylinders]
    if scenario.other_robots:
        speeds.append(float(scenario.controller.translational.v_max))
    return max(speeds, default=0.0)


def run_metrics(summary: dict, trajectory: dict, scenario, step_durations, body_half_depth: float,
                other_durations=None) -> dict:
    """The metrics of one run (to merge into its summary). ``step_durations``
    are the FPM controller's updates [s], ``other_durations`` the rest of
    the robot's work at the same step — the tracker's update, the planner's
    and the map's made then — (None without any), one per control step each;
    the simulated sensors' scan and detection are in neither."""
    clearance = np.asarray(trajectory["clearance"])
    safety = scenario.controller.translational.safety_distance
    jerk, angular = smoothness(trajectory)
    durations = np.asarray(step_durations, dtype=float) * 1e3
    # A control step: the controller's update and the rest of the robot's work
    # at the same instant (all periodic at the control period, from t = 0).
    control = durations.copy()
    if other_durations is not None:
        common = min(len(control), len(other_durations))
        control = control[:common] + np.asarray(other_durations[:common], dtype=float) * 1e3
    shortest, found = shortest_path_length(scenario.world.planar_scene(0.0),
                                           scenario.robot.start.as_array(),
                                           scenario.goal.as_array(), body_half_depth)
    optimal_time = shortest / scenario.controller.translational.v_max
    fastest = fastest_mover_speed(scenario)
    return {
        # Reached, touched by nothing (a contact counts whoever moved), and
        # every other robot reached its goal too, untouched (two robots
        # meeting succeed together, or not at all).
        "success": bool(summary["reached_goal"] and summary["contacts"] == 0
                        and all(t is not None for t in
                                summary.get("other_robots_time_to_goal_s", {}).values())
                        and not any(summary.get("other_robots_contacts", {}).values())),
        # [m/s] the fastest moving obstacle or other robot (0 without), and
        # whether it outpaces the robot (such a mover can corner it: a
        # contact is then not the method's failure alone).
        "fastest_mover_mps": fastest,
        "movers_outpace_robot": bool(fastest > scenario.controller.translational.v_max + 1e-9),
        **fault_metrics(trajectory),
        "time_below_safety_distance_share": float(np.mean(clearance < safety))
        if len(clearance) else 0.0,
        "mean_abs_jerk": jerk,
        "mean_abs_angular_acceleration": angular,
        "controller_step_ms_median": float(np.median(durations)) if len(durations) else None,
        "controller_step_ms_max": float(np.max(durations)) if len(durations) else None,
        # [ms] the controller, the tracker and the path guidance (planner and map)
        # per control step, not the simulated sensors.
        "control_step_ms_median": float(np.median(control)) if len(control) else None,
        "control_step_ms_max": float(np.max(control)) if len(control) else None,
        "shortest_path_m": shortest,
        "shortest_path_found": found,
        "optimal_time_s": optimal_time,
        "barn_score": barn_score(summary["reached_goal"], optimal_time,
                                 summary["time_to_goal_s"]),
    }


def fault_metrics(trajectory) -> dict:
    """What the safety layer did: how long the governor held the robot still
    for a sensor fault, and whether (and when) a seized wheel stopped it."""

    t = np.asarray(trajectory["t"])
    dt = np.diff(t, append=t[-1]) if len(t) else t
    status = np.asarray(trajectory.get("translational_safety_status", np.zeros(len(t))))
    sensor_stop = np.isin(status, (STOPPED_STALE, STOPPED_BLACKOUT))
    failed = np.asarray(trajectory.get("actuator_failed_wheel", np.zeros(len(t))))
    seized = np.flatnonzero(failed > 0)
    return {
        "sensor_fault_stop_s": float(np.sum(dt[sensor_stop])),
        "seized_wheel": int(failed[seized[0]]) if len(seized) else None,
        "seized_wheel_detected_s": float(t[seized[0]]) if len(seized) else None,
    }


def wilson_interval(successes: int, trials: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a rate."""
    if trials == 0:
        return (math.nan, math.nan)
    p = successes / trials
    denominator = 1.0 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denominator
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denominator
    return (max(0.0, centre - half), min(1.0, centre + half))
