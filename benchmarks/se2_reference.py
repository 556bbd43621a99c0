"""An SE(2) planner's reference path for a world, and the runs beside it.

For each world the body — the true 0.4 x 1.0 m rectangle, not the capsule —
must keep d_s (0.3 m) from every obstacle. OMPL plans in SE(2) with exact
geometry: a state is valid when ``se2_feasibility.body_clearance`` (closed
form against the PlanarScene's circles and rectangles) is at least d_s, and a
motion when ``path_clearance`` certifies d_s all along it (dense samples and
the clearance's Lipschitz bound; no resolution can step over an obstacle).
RRT-Connect finds a path (feasibility), PRM* then improves it for the rest of
the time budget, the best is shortcut (OMPL's PathSimplifier) and checked
again. The reference length is the shorter of that path's and the
generator's witness (both certified feasible); the reference time is that
length / v_max: what a robot on the best known way would need at top speed.

OMPL is optional (``pip install -e '.[bench]'``); without it ``bounds`` stops
with a message, ``compare`` still works from a bounds CSV.

    python benchmarks/se2_reference.py bounds se2 --out out/se2_bounds.csv
    python benchmarks/se2_reference.py compare out/batch/se2/results.csv out/se2_bounds.csv
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from fpm_drake.batch import expand_suite, load_suite, read_rows, write_rows
from fpm_drake.generators import MIRROR_SUFFIX, SE2_BUILDERS, generate_with_witness
from fpm_drake.se2_feasibility import (
    BODY_HALF_EXTENTS,
    body_clearance,
    body_reach,
    path_clearance,
)

BOUND_COLUMNS = ("scenario", "family", "seed", "parameters", "mirrored", "ompl_feasible",
                 "ompl_length_m", "ompl_certified_m", "ompl_planning_s", "witness_length_m",
                 "witness_certified_m", "reference_length_m", "reference_time_s",
                 "reference_source")


def xy_length(poses) -> float:
    """[m] the length of a pose path's (x, y) polyline."""
    poses = np.asarray(poses, dtype=float)
    return float(np.sum(np.hypot(*np.diff(poses[:, :2], axis=0).T))) if len(poses) > 1 else 0.0


COARSE_STEP = 0.05
"""[m] the first, coarse pass of :func:`certified_motion`."""


def certified_motion(scene, a, b, clearance: float, half_extents=BODY_HALF_EXTENTS) -> bool:
    """Does the straight motion from pose a to pose b (shortest turn) keep
    ``clearance`` all along? A coarse pass (samples COARSE_STEP apart) rejects
    at the first sample below it and accepts when its certified bound keeps
    it; only what it cannot decide gets path_clearance's fine pass."""
    coarse = path_clearance(scene, [a, b], half_extents, step=COARSE_STEP, shortest_turn=True)
    if coarse.least_sample < clearance:
        return False
    if coarse.certified >= clearance:
        return True
    return path_clearance(scene, [a, b], half_extents, shortest_turn=True).certified >= clearance


def _import_ompl():
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError:
        sys.exit("se2_reference needs OMPL: pip install -e '.[bench]' (the ompl package)")
    return ob, og, ou


_SEEDED = False
RRT_RANGE = 0.5
"""[m] RRT-Connect's longest extension (OMPL's default, a fifth of the space's
extent, rarely fits a narrow passage: for a 1.1 m door before a 1.1 m
corridor a path in 5.6 s, where the default had found none in 12 s)."""


def reference_bound(scenario, time_limit: float = 60.0, improve_time: float = 10.0,
                    clearance: float | None = None, seed: int = 1,
                    half_extents=BODY_HALF_EXTENTS, margin: float = 1.0):
    """(feasible, path_length [m], poses (n, 3)) of OMPL's SE(2) path for the
    body from the scenario's start to its goal pose keeping ``clearance``
    (default: the scenario's d_s) from its static obstacles; (False, None,
    None) when RRT-Connect finds no path within ``time_limit`` [s]; a path
    found is then improved by PRM* for ``improve_time`` [s], the best one
    shortcut. ``path_length`` is the (x, y) length of that path; every motion
    of it is certified by path_clearance. OMPL's random generator is seeded with ``seed``."""
    ob, og, ou = _import_ompl()
    ou.setLogLevel(ou.LOG_ERROR)
    global _SEEDED
    if not _SEEDED:  # OMPL takes a seed once per process, before its first sample
        ou.RNG.setSeed(int(seed))
        _SEEDED = True
    if clearance is None:
        clearance = scenario.controller.translational.safety_distance
    scene = scenario.world.planar_scene(0.0, moving=False)
    start, goal = scenario.robot.start.as_array(), scenario.goal.as_array()
    points = np.vstack([scene.extent().reshape(-1, 2), start[None, :2], goal[None, :2]])
    low, high = points.min(axis=0) - margin, points.max(axis=0) + margin

    space = ob.SE2StateSpace()
    bounds = ob.RealVectorBounds(2)
    for axis in range(2):
        bounds.setLow(axis, float(low[axis]))
        bounds.setHigh(axis, float(high[axis]))
    space.setBounds(bounds)
    # Distance = |dp| + rho |dtheta|: the most any body point moves.
    space.setSubspaceWeight(1, body_reach(half_extents))
    setup = og.SimpleSetup(space)
    info = setup.getSpaceInformation()

    def pose(state):
        return (state.getX(), state.getY(), state.getYaw())

    def valid(state):
        return bool(body_clearance(scene, pose(state), half_extents) >= clearance)

    class CertifiedMotion(ob.MotionValidator):
        """A motion is valid when path_clearance certifies the clearance along it."""

        def __init__(self, si):
            super().__init__(si)

        def checkMotion(self, a, b, *last_valid):  # noqa: N802 — OMPL's name
            return certified_motion(scene, pose(a), pose(b), clearance, half_extents)

    setup.setStateValidityChecker(valid)
    motion = CertifiedMotion(info)
    info.setMotionValidator(motion)
    objective = ob.PathLengthOptimizationObjective(info)
    setup.setOptimizationObjective(objective)

    def state(p):
        s = space.allocState()
        s.setX(float(p[0]))
        s.setY(float(p[1]))
        s.setYaw(float(math.remainder(p[2], 2.0 * math.pi)))
        return s

    start_state, goal_state = state(start), state(goal)
    setup.setStartAndGoalStates(start_state, goal_state, 1e-6)
    if not (valid(start_state) and valid(goal_state)):
        return False, None, None
    best = None

    def take(found_planner, budget):
        nonlocal best
        setup.clear()
        setup.setPlanner(found_planner)
        solved = setup.solve(float(budget))
        if not (solved and setup.haveExactSolutionPath()):
            return
        setup.simplifySolution(min(2.0, budget))
        path = setup.getSolutionPath()
        poses = np.array([pose(s) for s in path.getStates()])
        if path_clearance(scene, poses, half_extents, shortest_turn=True).certified < clearance:
            return  # not expected: every motion was certified
        if best is None or xy_length(poses) < xy_length(best):
            best = poses

    connect = og.RRTConnect(info)
    connect.setRange(RRT_RANGE)
    take(connect, time_limit)
    if best is not None and improve_time > 0.0:
        take(og.PRMstar(info), improve_time)
    if best is None:
        return False, None, None
    return True, xy_length(best), best


def _worlds(suite):
    """One (task, mirrored) per world of the suite (methods share a world)."""
    seen = {}
    for task in expand_suite(suite, "out/se2_reference_unused"):
        name = task.run_id.rsplit("__", 1)[0]
        seen.setdefault(name, task)
    return seen


def bounds(suite_name: str, out: Path, time_limit: float, improve_time: float,
           seed: int) -> list[dict]:
    """The bounds of every world of a suite (mirrored twins take their
    original's, mirrored), written to ``out``."""
    suite = load_suite(suite_name)
    rows, by_name = [], {}
    for name, task in _worlds(suite).items():
        scenario = task.scenario()
        original = name[:-len(MIRROR_SUFFIX)] if task.mirrored else name
        row = {"scenario": name, "family": task.family, "seed": task.seed,
               "parameters": json.dumps(task.parameters, sort_keys=True),
               "mirrored": task.mirrored}
        witness = None
        if task.family in SE2_BUILDERS:
            _, witness = generate_with_witness(task.family, seed=task.seed, **task.parameters)
            if task.mirrored:
                witness = witness * np.array([1.0, -1.0, -1.0])
        scene = scenario.world.planar_scene(0.0, moving=False)
        if witness is not None:
            row["witness_length_m"] = xy_length(witness)
            row["witness_certified_m"] = path_clearance(scene, witness).certified
        if task.mirrored and original in by_name:
            mirror = by_name[original]
            for key in ("ompl_feasible", "ompl_length_m", "ompl_planning_s"):
                row[key] = mirror.get(key)
            if mirror.get("ompl_poses") is not None:
                poses = mirror["ompl_poses"] * np.array([1.0, -1.0, -1.0])
                row["ompl_certified_m"] = path_clearance(scene, poses,
                                                         shortest_turn=True).certified
        else:
            began = time.perf_counter()
            feasible, length, poses = reference_bound(scenario, time_limit, improve_time,
                                                      seed=seed)
            row.update(ompl_feasible=feasible, ompl_length_m=length,
                       ompl_planning_s=time.perf_counter() - began, ompl_poses=poses)
            if poses is not None:
                row["ompl_certified_m"] = path_clearance(scene, poses,
                                                         shortest_turn=True).certified
        candidates = [(row.get("ompl_length_m"), "ompl"), (row.get("witness_length_m"),
                                                           "witness")]
        candidates = [(v, s) for v, s in candidates if v is not None]
        if candidates:
            length, source = min(candidates)
            row["reference_length_m"] = length
            row["reference_time_s"] = length / scenario.controller.translational.v_max
            row["reference_source"] = source
        by_name[name] = row
        rows.append(row)
        print(f"{name}: OMPL {'found' if row.get('ompl_feasible') else 'NOT found'} "
              f"{_number(row.get('ompl_length_m'))} m, witness "
              f"{_number(row.get('witness_length_m'))} m, reference "
              f"{_number(row.get('reference_time_s'))} s", flush=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_rows(out, rows, BOUND_COLUMNS)
    return rows


def _number(value, digits: int = 2) -> str:
    return "–" if value is None or value == "" else f"{float(value):.{digits}f}"


def _flag(value) -> bool:
    return value is True or value == "True"


def compare(results_csv: Path, bounds_csv: Path, out: Path | None = None) -> str:
    """Each run beside its world's reference (time / reference time), per
    family: reached, median time / reference, least true clearance, the
    share of reached runs keeping >= d_s/2; and the mirrored twins'
    differences. Returns the markdown; writes the joined rows to ``out``."""
    references = {r["scenario"]: r for r in read_rows(bounds_csv)}
    rows = []
    for run in read_rows(results_csv):
        name = run["run_id"].rsplit("__", 1)[0]
        reference = references.get(name, {})
        row = dict(run)
        row["scenario"] = name
        row["reference_time_s"] = reference.get("reference_time_s")
        row["ompl_feasible"] = reference.get("ompl_feasible")
        time_to_goal = run.get("time_to_goal_s")
        if _flag(run["success"]) and time_to_goal and row["reference_time_s"]:
            row["time_over_reference"] = float(time_to_goal) / float(row["reference_time_s"])
        rows.append(row)
    if out is not None:
        write_rows(out, rows, list(rows[0]) + [k for k in ("time_over_reference",)
                                               if k not in rows[0]])
    lines = ["| family | runs | reached | OMPL confirms | median time / reference | "
             "max time / reference | least clearance [m] | reached keeping ≥ 0.15 m |",
             "|---|---:|---:|---:|---:|---:|---:|---:|"]
    families = sorted({r["family"] for r in rows})
    for family in families + ["all"]:
        members = [r for r in rows if family in ("all", r["family"])]
        reached = [r for r in members if _flag(r["success"])]
        ratios = [r["time_over_reference"] for r in reached if "time_over_reference" in r]
        clearances = [float(r["min_clearance_m"]) for r in members if r["min_clearance_m"]]
        keeping = [r for r in reached if r["min_clearance_m"]
                   and float(r["min_clearance_m"]) >= 0.15]
        confirmed = sum(_flag(r["ompl_feasible"]) for r in members)
        lines.append(
            f"| {family} | {len(members)} | {len(reached)}/{len(members)} | "
            f"{confirmed}/{len(members)} | "
            f"{_number(statistics.median(ratios) if ratios else None)} | "
            f"{_number(max(ratios) if ratios else None)} | "
            f"{_number(min(clearances) if clearances else None, 3)} | "
            f"{len(keeping)}/{len(reached)} |")
    twins = {r["scenario"]: r for r in rows}
    pair_lines = ["", "| mirrored twin | outcome | time [s] | mirrored outcome | "
                  "mirrored time [s] | difference |", "|---|---|---:|---|---:|---:|"]
    for name, row in sorted(twins.items()):
        mirror = twins.get(name + MIRROR_SUFFIX)
        if mirror is None:
            continue
        a, b = row.get("time_to_goal_s"), mirror.get("time_to_goal_s")
        difference = "–"
        if a and b:
            difference = f"{100.0 * (float(b) - float(a)) / float(a):+.0f} %"
        pair_lines.append(f"| {name} | {row['outcome']} | {_number(a, 1)} | "
                          f"{mirror['outcome']} | {_number(b, 1)} | {difference} |")
    return "\n".join(lines + pair_lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    make = commands.add_parser("bounds", help="OMPL's reference for every world of a suite")
    make.add_argument("suite", help="suite file or built-in name (e.g. se2)")
    make.add_argument("--out", type=Path, default=Path("out/se2_bounds.csv"))
    make.add_argument("--time-limit", type=float, default=60.0,
                      help="[s] RRT-Connect's budget per world to find a path")
    make.add_argument("--improve-time", type=float, default=10.0,
                      help="[s] PRM*'s time per world to shorten it")
    make.add_argument("--seed", type=int, default=1, help="OMPL's random seed")
    join = commands.add_parser("compare", help="runs beside their references")
    join.add_argument("results", type=Path, help="a batch's results.csv")
    join.add_argument("bounds", type=Path, help="the bounds CSV of the same suite")
    join.add_argument("--out", type=Path, help="write the joined rows here (CSV)")
    args = parser.parse_args(argv)
    if args.command == "bounds":
        rows = bounds(args.suite, args.out, args.time_limit, args.improve_time, args.seed)
        confirmed = sum(_flag(r.get("ompl_feasible")) for r in rows)
        print(f"OMPL confirms {confirmed} of {len(rows)} worlds; written {args.out}")
    else:
        print(compare(args.results, args.bounds, args.out))


if __name__ == "__main__":
    main()
