"""The safety campaign: many seeded random worlds (columns, boxes, walls,
moving obstacles up to v_max, noisy scans with drop-outs), kinematic mode, and
a fault-injection share (frozen or blacked-out sensors, a free-rolling or
seized wheel). Counts collisions by cause.

``benchmarks/safety_campaign.py`` runs it from the command line; the tests run
it at CI size.
"""

import collections
import dataclasses
import datetime
import math
import multiprocessing
import platform
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from fpm_drake.generators import mixed_world
from fpm_drake.simulation import simulate

FAULTS = ("none", "none", "freeze", "blackout", "wheel_free", "wheel_seized")
"""Each run draws one of these from its seed (so two thirds of the runs have a fault)."""

STOPPING_FAULTS = ("freeze", "blackout", "wheel_seized")
"""Faults after which the robot is to stop where it is (the safety layer's job),
moving only to evade a mover."""

STOP_GRACE = 1.0
"""[s] after a stopping fault the robot has this long to notice it and come
to rest; a robot that goes less than AT_REST_PATH after that has stopped,
whether or not it noticed (a seized wheel is not noticed while nothing asks
it to turn)."""
AT_REST_PATH = 0.05
"""[m] see STOP_GRACE."""
AFTER_STOPPING_FAULT = 10.0
"""[s] a run with a stopping fault ends this long after it: the robot is at
rest by then (a fault stop takes well under a second), so nothing after it can
be robot-caused, and simulating on to the timeout only costs time."""


def fault_time(seed: int) -> float:
    """[s] when the fault of ``seed`` is injected: between 3 and 13 s."""
    return 3.0 + (seed * 7919 % 100) / 10.0


def campaign_scenario(seed: int):
    scenario = mixed_world(seed=seed)
    fault = FAULTS[seed % len(FAULTS)]
    at = fault_time(seed)
    if fault in ("freeze", "blackout"):
        sensors = dataclasses.replace(scenario.sensors, **{f"{fault}_at": at})
        scenario = dataclasses.replace(scenario, sensors=sensors)
    elif fault.startswith("wheel"):
        drive = dataclasses.replace(scenario.robot.drive, failed_wheel=1 + seed % 4,
                                    failure_time=at,
                                    failure_mode="free" if fault == "wheel_free" else "locked")
        scenario = dataclasses.replace(scenario,
                                       robot=dataclasses.replace(scenario.robot, drive=drive))
    if fault in STOPPING_FAULTS:
        simulation = dataclasses.replace(
            scenario.simulation,
            duration=min(scenario.simulation.duration, at + AFTER_STOPPING_FAULT))
        scenario = dataclasses.replace(scenario, simulation=simulation)
    return scenario.validate(), fault


def run_seed(seed: int) -> dict:

    scenario, fault = campaign_scenario(seed)
    result = simulate(scenario, log_pmfs=False)
    summary = result.summary
    moved = None
    if fault != "none":
        trajectory = result.trajectory
        later = trajectory["t"] >= fault_time(seed) + STOP_GRACE
        moved = float(np.sum(np.hypot(np.diff(trajectory["x"][later]),
                                      np.diff(trajectory["y"][later]))))
    return {"seed": seed, "fault": fault, "outcome": summary["outcome"],
            "contact_cause": summary["contact_cause"], "contacts": summary["contacts"],
            "movers_outpace_robot": summary["movers_outpace_robot"],
            "min_clearance_m": summary["min_clearance_m"],
            "sensor_fault_stop_s": summary["sensor_fault_stop_s"],
            "seized_wheel_detected_s": summary["seized_wheel_detected_s"],
            "fault_at_s": fault_time(seed) if fault != "none" else None,
            "sim_time_s": summary["sim_time_s"],
            # [m] the path the robot went from STOP_GRACE after the fault on.
            "moved_after_fault_m": moved}


def run_campaign(seeds, workers: int) -> list[dict]:
    if workers <= 1:
        return [run_seed(s) for s in seeds]

    with ProcessPoolExecutor(max_workers=workers,
                             mp_context=multiprocessing.get_context("spawn")) as pool:
        return list(pool.map(run_seed, seeds, chunksize=4))


def tally(rows) -> dict:
    outcomes = collections.Counter(r["outcome"] for r in rows)
    causes = collections.Counter(r["contact_cause"] for r in rows if r["contact_cause"])
    faults = collections.Counter(r["fault"] for r in rows)
    survived = sum(1 for r in rows if r["fault"] != "none" and r["contact_cause"] != "robot")
    stopping = [r for r in rows if r["fault"] in STOPPING_FAULTS]
    # A run that ended (reached the goal, or a contact) before its fault had
    # nothing to stop for.
    faulted = [r for r in stopping
               if r.get("sim_time_s", math.inf) > (r.get("fault_at_s") or 0.0)]
    def stopped_after(r) -> bool:
        noticed = ((r["sensor_fault_stop_s"] or 0.0) > 0.0
                   or r["seized_wheel_detected_s"] is not None)
        at_rest = (r.get("moved_after_fault_m") is not None
                   and r["moved_after_fault_m"] <= AT_REST_PATH)
        return noticed or at_rest

    not_stopped = [r["seed"] for r in faulted if not stopped_after(r)]
    stopped = len(faulted) - len(not_stopped)
    touched = [r for r in rows if r.get("contacts", 0) > 0]
    going = [r for r in rows if r["fault"] not in STOPPING_FAULTS]
    return {"runs": len(rows), "outcomes": dict(outcomes), "collisions_by_cause": dict(causes),
            # The runs in which the robot can still move (no fault, or a free
            # wheel): how many reach the goal, how many are touched.
            "moving_runs": len(going),
            "moving_runs_reached": sum(1 for r in going if r["outcome"] == "reached_goal"),
            "moving_runs_with_contact": sum(1 for r in going if r.get("contacts", 0) > 0),
            # A robot stopped by its fault: blind or frozen, it evades only
            # the movers it tracked before; seized, it can only evade along
            # the seized wheel's rollers. What strikes it then, by fault kind.
            "stopped_runs_with_contact": dict(collections.Counter(
                r["fault"] for r in stopping if r.get("contacts", 0) > 0)),
            "runs_with_contact": len(touched),
            "runs_with_contact_share": len(touched) / len(rows) if rows else 0.0,
            "runs_with_contact_movers_outpacing": sum(1 for r in touched
                                                      if r.get("movers_outpace_robot")),
            "robot_caused_seeds": [r["seed"] for r in rows if r["contact_cause"] == "robot"],
            "faults_injected": dict(faults), "faults_survived": survived,
            "faulted_runs": sum(v for k, v in faults.items() if k != "none"),
            "stopping_fault_runs": len(stopping), "reached_stopping_fault": len(faulted),
            "stopped_after_fault": stopped,
            "not_stopped_seeds": not_stopped}


def _share(part: int, whole: int) -> str:
    return f"{part / whole:.1%}" if whole else "–"


def markdown(result: dict, runs: int, wall: float) -> str:
    t = result
    lines = [
        "## Safety campaign", "",
        f"Machine: {multiprocessing.cpu_count()} cores, {platform.machine()}, Python "
        f"{platform.python_version()}. Date: {datetime.date.today().isoformat()}. Command: "
        f"`python benchmarks/safety_campaign.py --runs {runs}` ({wall:.0f} s wall).", "",
        "Seeded mixed worlds (`fpm_drake.generators.mixed_world`: clutter, walls, movers up to "
        "v_max, scan noise σ = 0.02 m with 2 % drop-outs), kinematic mode, Method II; two thirds "
        "of the runs with an injected fault.", "",
        "| runs | reached goal | stuck | timeout | collisions caused by the robot | "
        "struck at rest | struck moving away | faults injected | faults survived |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
        f"| {t['runs']} | {t['outcomes'].get('reached_goal', 0)} | "
        f"{t['outcomes'].get('stuck', 0)} | {t['outcomes'].get('timeout', 0)} | "
        f"{t['collisions_by_cause'].get('robot', 0)} | "
        f"{t['collisions_by_cause'].get('struck_at_rest', 0)} | "
        f"{t['collisions_by_cause'].get('struck_moving_away', 0)} | {t['faulted_runs']} | "
        f"{t['faults_survived']} |", "",
        "Faults by kind: " + ", ".join(f"{k}: {v}" for k, v in sorted(
            t["faults_injected"].items())) + ". A fault is survived when the run ends without "
        "a collision caused by the robot (a frozen or blind sensor, or a seized wheel, stops "
        "the robot; a free-rolling wheel changes nothing).",
        f"Robot-caused collision seeds: {t['robot_caused_seeds'] or 'none'}.", "",
        f"Contacts of any cause: {t['runs_with_contact']} runs "
        f"({t['runs_with_contact_share']:.1%}; {t['runs_with_contact_movers_outpacing']} with a "
        "mover faster than the robot). Runs in which the robot can move (no fault or a free "
        f"wheel): {t['moving_runs']}, of which {t['moving_runs_reached']} reached the goal "
        f"({_share(t['moving_runs_reached'], t['moving_runs'])}) and "
        f"{t['moving_runs_with_contact']} were touched "
        f"({_share(t['moving_runs_with_contact'], t['moving_runs'])}). Runs with a stopping "
        f"fault: {t['stopping_fault_runs']} ({t['reached_stopping_fault']} still running when "
        "the fault came), every robot stopped (moving only to evade): "
        f"{'yes' if t['stopped_after_fault'] == t['reached_stopping_fault'] else 'NO'} "
        f"({t['stopped_after_fault']}"
        + (f"; not stopped: seeds {t['not_stopped_seeds']}" if t.get("not_stopped_seeds") else "")
        + "); struck while stopped, by fault: "
        + (", ".join(f"{k}: {v}" for k, v in sorted(t["stopped_runs_with_contact"].items()))
           or "none") + " (a robot stopped by a seized wheel still evades along that wheel's "
        "rollers; a blind or frozen one evades the movers it tracked before, on its last scan; "
        "each such run ends 10 s after "
        "its fault).", ""]
    return "\n".join(lines)
