"""Running a closed loop and collecting its results: the trajectory, the
metrics and the summary; :func:`simulate` does it all from a scenario."""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
from pydrake.systems.analysis import Simulator

from fpm_drake.export import RunResult, save_run, scenario_hash, scenario_yaml
from fpm_drake.fpm import backend
from fpm_drake.fpm.directions import wrap_angle
from fpm_drake.metrics import run_metrics
from fpm_drake.output.run_folder import RUN, check_file_target, check_target, is_own_replay
from fpm_drake.robot_model import body_half_depth
from fpm_drake.signals import (
    RobotState,
)
from fpm_drake.simulation.builder import (
    GUIDANCE_CHANNELS,
    LOG_CHANNELS,
    PMF_CHANNELS,
    ClosedLoop,
    log_columns,
    make_closed_loop,
    scenario_for,
)
from fpm_drake.simulation.monitor import RunMonitor
from fpm_drake.visualization import write_replay


def _collect(loop: ClosedLoop, root_context) -> tuple[dict, dict]:
    logs = {name: logger.FindLog(root_context) for name, logger in loop.loggers.items()}
    times = logs["robot_state"].sample_times()
    trajectory = {"t": times}
    controller = loop.controller
    held = logs["held"].data()
    for name in [*LOG_CHANNELS, *(c for c in GUIDANCE_CHANNELS if c in logs)]:
        # A channel without its own logger is a slice of the controller's.
        data = logs[name].data() if name in logs else held[controller.held_layout[name]]
        for row, column in enumerate(log_columns(name, num_wheels=data.shape[0])):
            trajectory[column] = data[row]
    for name in logs:
        if name.endswith("_state") and name != "robot_state":
            data = logs[name].data()
            robot = name.removesuffix("_state")
            for row, column in enumerate(("x", "y", "theta")):
                trajectory[f"{robot}_{column}"] = data[row]
    if "moving_obstacles" in logs:
        data = logs["moving_obstacles"].data()
        for i in range(data.shape[0] // 2):
            trajectory[f"moving_{i}_x"], trajectory[f"moving_{i}_y"] = data[2 * i], data[2 * i + 1]
    pmfs = {}
    if "held_pmfs" in logs:
        pmfs["pmf_t"] = logs["held_pmfs"].sample_times()
        for name in PMF_CHANNELS:
            pmfs[name] = logs["held_pmfs"].data()[controller.pmf_layout[name]].T
    return trajectory, pmfs


def goal_errors(robot_state, goal_spec) -> dict:
    """How far the final pose is from the goal: distance [m], heading error
    [rad] and whether the robot stands at the goal *position* (within its
    tolerance) — a run can end "stuck" there, held off the goal heading."""
    state = RobotState(robot_state)
    distance = math.hypot(goal_spec.x - state.x, goal_spec.y - state.y)
    return {"goal_distance_m": float(distance),
            "goal_heading_error_rad": float(wrap_angle(goal_spec.theta - float(state.theta))),
            "at_goal_position": bool(distance <= goal_spec.position_tolerance)}


def path_length(x, y) -> float:
    return float(np.sum(np.hypot(np.diff(x), np.diff(y))))


def run_closed_loop(loop: ClosedLoop, progress_callback=None) -> RunResult:
    """Simulates a built closed loop until the monitor stops it or time runs out.

    Args:
        loop: from :func:`make_closed_loop`.
        progress_callback: called as ``f(t, duration)`` about every simulated
            second (e.g. to drive a progress bar).
    """
    scenario = loop.scenario
    duration = scenario.simulation.duration
    simulator = Simulator(loop.diagram)
    monitor = RunMonitor(loop)
    simulator.set_monitor(monitor)
    start = time.perf_counter()
    simulator.Initialize()
    t = 0.0
    while t < duration and monitor.outcome == "timeout":
        t = min(duration, t + 1.0)
        status = simulator.AdvanceTo(t)
        if progress_callback is not None:
            progress_callback(simulator.get_context().get_time(), duration)
        if status.reason() == status.ReturnReason.kReachedTerminationCondition:
            break
    wall_time = time.perf_counter() - start
    root_context = simulator.get_context()
    # One last log sample at the final time, so the trajectory ends where the run did.
    loop.diagram.ForcedPublish(root_context)
    trajectory, pmfs = _collect(loop, root_context)
    sim_time = root_context.get_time()
    final = loop.diagram.GetOutputPort("robot_state").Eval(root_context)
    text = scenario_yaml(scenario)
    summary = {
        "scenario": scenario.name,
        "scenario_sha256": scenario_hash(scenario, text),
        "method": scenario.method,
        "mode": scenario.simulation.mode,
        # Which implementation ran the FPM's kernels: "numpy" or "compiled"
        # (fpm_drake.fpm.backend); the trajectory is the same either way.
        "backend": backend.backend(),
        "outcome": monitor.outcome,
        "reached_goal": monitor.outcome == "reached_goal",
        "collided": bool(monitor.contacts),
        "stuck": monitor.outcome == "stuck",
        "timeout": monitor.outcome == "timeout",
        "time_to_goal_s": monitor.time_to_goal,
        "sim_time_s": sim_time,
        "wall_time_s": wall_time,
        "real_time_factor": sim_time / wall_time if wall_time > 0 else None,
        "path_length_m": path_length(trajectory["x"], trajectory["y"]),
        "min_clearance_m": monitor.min_clearance,
        "final_pose": [float(final[0]), float(final[1]), float(final[2])],
        "goal": scenario.goal.as_array().tolist(),
        **goal_errors(final, scenario.goal),
        "time_step_s": scenario.time_step(),
        "control_period_s": scenario.controller.control_period,
        "capsule": dataclasses.asdict(loop.params.capsule),
        "contact": monitor.contact,
        "waypoints_reached": (int(loop.diagram.GetOutputPort("waypoints_reached").Eval(
            root_context)[0]) if loop.scenario.patrol else None),
        "contact_cause": None if monitor.contact is None else monitor.contact["cause"],
        "contacts": len(monitor.contacts),
        "contacts_caused_by_robot": sum(c["cause"] == "robot" for c in monitor.contacts),
        # [s] when each other robot reached its goal (null: it did not).
        "other_robots_time_to_goal_s": monitor.others_time_to_goal,
        # The other robots away from their goals when the run ended (the main
        # robot may have waited at its own: then time_to_goal_s is set while
        # the outcome is not reached_goal).
        "other_robots_not_at_goal": [name for name, at in monitor.others_at_end.items()
                                     if not at],
        # Contacts of each other robot (with anything), counted at the control rate.
        "other_robots_contacts": monitor.others_contacts,
    }
    summary.update(_metrics(loop, summary, trajectory, root_context))
    return RunResult(summary, trajectory, pmfs, scenario, text)


def updates_at_control_steps(controller, others, period: float):
    """Per update of the controller (a :class:`fpm_drake.timing.StepTiming`),
    the summed durations [s] of the ``others``' updates (StepTimings, None for
    a system not there) made at the same control step: the rest of the
    robot's work then (the tracker's, the planner's, the map's every
    map_period). Matched by time, and at one time in order: the
    initialization updates at t = 0 go with each other, the first periodic
    ones with each other. None if there are no others."""

    def steps(times):
        count = {}
        for t in times:
            k = int(round(t / period))
            count[k] = count.get(k, -1) + 1
            yield k, count[k]

    index = {step: i for i, step in enumerate(steps(controller.times))}
    rest = None
    for recorded in others:
        if recorded is None:
            continue
        rest = [0.0] * len(controller.durations) if rest is None else rest
        for step, duration in zip(steps(recorded.times), recorded.durations):
            if step in index:
                rest[index[step]] += duration
    return rest


def _metrics(loop: ClosedLoop, summary: dict, trajectory: dict, root_context) -> dict:

    def timing(system):
        return system.step_timing(system.GetMyContextFromRoot(root_context))

    controller = timing(loop.controller)
    others = updates_at_control_steps(
        controller, [None if system is None else timing(system)
                     for system in (loop.tracker, loop.guidance, loop.mapper)],
        loop.scenario.controller.control_period)
    half_depth = body_half_depth(loop.scenario.robot.arm, loop.scenario.robot.model)
    return run_metrics(summary, trajectory, loop.scenario, controller.durations, half_depth,
                       others)


def simulate(scenario, out_dir=None, method: str | None = None, mode: str | None = None,
             duration: float | None = None, log_pmfs: bool = True,
             progress_callback=None, meshcat=None, html_path=None) -> RunResult:
    """Builds and runs a scenario; writes the run to ``out_dir`` if given.

    Args:
        scenario: a :class:`fpm_drake.scenario.Scenario`.
        out_dir: folder for trajectory.csv, trajectory.npz, summary.json and
            scenario.yaml (:func:`fpm_drake.export.save_run`): new, empty or a
            run folder the tool wrote, checked before the run.
        method, mode, duration: override the scenario's.
        log_pmfs: log every PMF (for the decision figure).
        progress_callback: ``f(t, duration)``, about once per simulated second.
        meshcat: show the run live in this Meshcat.
        html_path: write the offline replay page there, built from the log
            after the run (:func:`fpm_drake.visualization.write_replay`).
    """
    if out_dir is not None:
        check_target(out_dir, RUN)
    if html_path is not None:
        check_file_target(html_path, "html_path", is_own_replay)
    loop = make_closed_loop(scenario_for(scenario, method=method, mode=mode, duration=duration),
                            log_pmfs=log_pmfs, meshcat=meshcat)
    result = run_closed_loop(loop, progress_callback=progress_callback)
    if out_dir is not None:
        save_run(result, out_dir)
    if html_path is not None:
        write_replay(result, html_path)
    return result
