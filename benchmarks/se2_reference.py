"""Bound times for the SE(2) suite's worlds, from an SE(2) planner and the witness.

For each world the body — the true 0.4 × 1.0 m rectangle, not the capsule —
must keep d_s (0.3 m) from every obstacle. OMPL plans in SE(2) with exact
geometry: a state is valid when ``se2_feasibility.body_clearance`` (closed
form against the world's circles and rectangles) is at least d_s, and a
motion when ``path_clearance`` certifies d_s all along it (dense samples and
the clearance's Lipschitz bound). RRT-Connect finds a path, PRM* shortens it
for the rest of the budget, OMPL's simplifier shortcuts the best, and it is
certified again. The reference length is the shorter (x, y) length of that
path and of the generator's witness (both certified); the bound time is that
length / v_max (0.5 m/s): what a robot on the best known way would need at
top speed, turns in place not counted. A mirrored twin takes its original's
OMPL path, mirrored and certified again in the twin: the same bound.

OMPL is an optional benchmark dependency, never a runtime one. The worlds
come from the generators (Drake's environment); OMPL's planning needs only
numpy, SciPy, OMPL and ``fpm_drake.se2_feasibility``. Either install it
beside the project (``pip install -e '.[bench]'``, then every step runs in
one environment), or keep it in a venv of its own (ompl 2.0.x has wheels for
CPython 3.11)::

    python -m venv /work/venv-ompl
    /work/venv-ompl/bin/pip install ompl numpy scipy

and run the three steps from the repository's root:

    # 1. the suite's worlds, their witnesses and bounds boxes (the project's venv)
    python benchmarks/se2_reference.py worlds se2 --out out/se2/worlds.json
    # 2. OMPL's path per world -> bounds.csv (the OMPL venv, the checkout on the path)
    PYTHONPATH=. /work/venv-ompl/bin/python benchmarks/se2_reference.py \\
        bounds out/se2/worlds.json --out out/se2/bounds.csv
    # 3. a batch's runs beside the bounds (either venv)
    python benchmarks/se2_reference.py compare out/se2/batch/results.csv \\
        out/se2/bounds.csv --worlds out/se2/worlds.json

``bounds.csv`` has a row per world, keyed by ``world_id``: the scenario's
name, which is a batch's ``run_id`` without its ``__<method>`` suffix
(:func:`world_id`), so that it joins any batch's results.csv of the suite.
Without OMPL, ``bounds`` says so in one line and exits with status 2.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from fpm_drake.fpm.planar_scene import PlanarScene
from fpm_drake.se2_feasibility import (
    BODY_HALF_EXTENTS,
    body_clearance,
    body_reach,
    path_clearance,
)

BOUND_COLUMNS = ("world_id", "family", "seed", "parameters", "mirrored", "twin_of",
                 "witness_length_m", "witness_certified_m", "ompl_found", "ompl_length_m",
                 "ompl_certified_m", "ompl_planning_s", "reference_length_m",
                 "reference_source", "v_max_m_s", "bound_time_s")
"""The columns of bounds.csv (one row per world)."""
OMPL_MISSING = ("se2_reference bounds needs OMPL, an optional benchmark dependency: "
                "pip install ompl (or pip install -e '.[bench]')")
RRT_RANGE = 0.5
"""[m] RRT-Connect's longest extension (OMPL's default, a fifth of the space's
extent, rarely fits a narrow passage)."""
COARSE_STEP = 0.05
"""[m] the first, coarse pass of :func:`certified_motion`."""


def world_id(run_id: str) -> str:
    """The world of a batch run: its run id without the ``__<method>`` suffix."""
    return run_id.rsplit("__", 1)[0]


def xy_length(poses) -> float:
    """[m] the length of a pose path's (x, y) polyline."""
    poses = np.asarray(poses, dtype=float)
    return float(np.sum(np.hypot(*np.diff(poses[:, :2], axis=0).T))) if len(poses) > 1 else 0.0


def mirrored_poses(poses) -> np.ndarray:
    """Poses reflected in the x axis (y and θ negated), as a mirrored twin's."""
    return np.asarray(poses, dtype=float) * np.array([1.0, -1.0, -1.0])


def scene_of(world: dict) -> PlanarScene:
    """The static obstacles of a world record of worlds.json."""
    return PlanarScene(circles=world["circles"], boxes=world["boxes"])


# --- step 1: the worlds (Drake's environment) ---------------------------------


def world_records(suite_name: str) -> list[dict]:
    """One record per world of the suite (its methods share it): obstacles,
    start and goal poses, d_s, v_max and, for an SE(2) family, the witness."""
    try:
        from fpm_drake.batch import expand_suite, load_suite
        from fpm_drake.generators import SE2_BUILDERS, generate_with_witness
    except ImportError as error:
        sys.stderr.write(f"se2_reference worlds needs the project's environment (Drake): "
                         f"{error}\n")
        raise SystemExit(2) from None
    records, seen = [], set()
    for task in expand_suite(load_suite(suite_name), Path("out/se2_reference_unused")):
        name = world_id(task.run_id)
        if name in seen:
            continue
        seen.add(name)
        scenario = task.scenario()
        scene = scenario.world.planar_scene(0.0, moving=False)
        witness = None
        if task.family in SE2_BUILDERS:
            _, witness = generate_with_witness(task.family, seed=task.seed,
                                               mirror=task.mirrored, **task.parameters)
        translational = scenario.controller.translational
        records.append({
            "world_id": name, "family": task.family, "seed": task.seed,
            "parameters": task.parameters, "mirrored": task.mirrored,
            "twin_of": name.removesuffix("_mirror") if task.mirrored else None,
            "start": scenario.robot.start.as_array().tolist(),
            "goal": scenario.goal.as_array().tolist(),
            "safety_distance": translational.safety_distance, "v_max": translational.v_max,
            "circles": scene.circles.tolist(), "boxes": scene.boxes.tolist(),
            "witness": None if witness is None else witness.tolist()})
    return records


# --- step 2: OMPL's bounds (numpy, SciPy, OMPL) ---------------------------------


def _import_ompl():
    """OMPL's base, geometric and util modules; without OMPL, one line and exit 2."""
    try:
        from ompl import base, geometric, util
    except ImportError:
        sys.stderr.write(OMPL_MISSING + "\n")
        raise SystemExit(2) from None
    return base, geometric, util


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


def plan(scene: PlanarScene, start, goal, clearance: float, time_limit: float = 30.0,
         improve_time: float = 10.0, half_extents=BODY_HALF_EXTENTS, margin: float = 1.0):
    """OMPL's SE(2) path (k, 3) for the body from ``start`` to ``goal`` keeping
    ``clearance`` [m] from ``scene``, or None when RRT-Connect finds none in
    ``time_limit`` [s]; a path found is then improved by PRM* for
    ``improve_time`` [s] and the best is shortcut. Every motion of the path
    is certified (:func:`certified_motion`), and the whole path again."""
    base, geometric, util = _import_ompl()
    util.setLogLevel(util.LOG_ERROR)
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    points = np.vstack([scene.extent().reshape(-1, 2), start[None, :2], goal[None, :2]])
    low, high = points.min(axis=0) - margin, points.max(axis=0) + margin
    space = base.SE2StateSpace()
    bounds = base.RealVectorBounds(2)
    for axis in range(2):
        bounds.setLow(axis, float(low[axis]))
        bounds.setHigh(axis, float(high[axis]))
    space.setBounds(bounds)
    space.setSubspaceWeight(1, body_reach(half_extents))  # |dp| + rho |dtheta|
    setup = geometric.SimpleSetup(space)
    info = setup.getSpaceInformation()

    def pose(state):
        return (state.getX(), state.getY(), state.getYaw())

    def valid(state):
        return bool(body_clearance(scene, pose(state), half_extents) >= clearance)

    class CertifiedMotion(base.MotionValidator):
        """A motion is valid when path_clearance certifies the clearance along it."""

        def checkMotion(self, a, b, *last_valid):  # noqa: N802 — OMPL's name
            return certified_motion(scene, pose(a), pose(b), clearance, half_extents)

    setup.setStateValidityChecker(valid)
    info.setMotionValidator(CertifiedMotion(info))
    setup.setOptimizationObjective(base.PathLengthOptimizationObjective(info))

    def state(p):
        s = space.allocState()
        s.setX(float(p[0]))
        s.setY(float(p[1]))
        s.setYaw(float(math.remainder(p[2], 2.0 * math.pi)))
        return s

    start_state, goal_state = state(start), state(goal)
    if not (valid(start_state) and valid(goal_state)):
        return None
    setup.setStartAndGoalStates(start_state, goal_state, 1e-6)
    best = None

    def attempt(planner, budget):
        nonlocal best
        setup.clear()
        setup.setPlanner(planner)
        if not (setup.solve(float(budget)) and setup.haveExactSolutionPath()):
            return
        setup.simplifySolution(min(2.0, budget))
        poses = np.array([pose(s) for s in setup.getSolutionPath().getStates()])
        if path_clearance(scene, poses, half_extents, shortest_turn=True).certified < clearance:
            return  # not expected: every motion was certified
        if best is None or xy_length(poses) < xy_length(best):
            best = poses

    connect = geometric.RRTConnect(info)
    connect.setRange(RRT_RANGE)
    attempt(connect, time_limit)
    if best is not None and improve_time > 0.0:
        attempt(geometric.PRMstar(info), improve_time)
    return best


def bound_rows(worlds: list[dict], time_limit: float, improve_time: float,
               seed: int = 1) -> list[dict]:
    """A bounds.csv row per world: the witness's and OMPL's certified lengths,
    the reference (the shorter) and the bound time (reference / v_max)."""
    _, _, util = _import_ompl()
    util.RNG.setSeed(int(seed))  # once, before the first sample
    rows, paths = [], {}
    for world in worlds:
        scene = scene_of(world)
        clearance = world["safety_distance"]
        row = {key: world[key] for key in ("world_id", "family", "seed", "mirrored",
                                           "twin_of")}
        row["parameters"] = json.dumps(world["parameters"], sort_keys=True)
        row["v_max_m_s"] = world["v_max"]
        if world["witness"] is not None:
            row["witness_length_m"] = xy_length(world["witness"])
            row["witness_certified_m"] = path_clearance(scene, world["witness"]).certified
        original = paths.get(world["twin_of"]) if world["twin_of"] else None
        if original is not None:
            poses = None if original[0] is None else mirrored_poses(original[0])
            row["ompl_planning_s"] = original[1]
        else:
            began = time.perf_counter()
            poses = plan(scene, world["start"], world["goal"], clearance, time_limit,
                         improve_time)
            row["ompl_planning_s"] = time.perf_counter() - began
            paths[world["world_id"]] = (poses, row["ompl_planning_s"])
        row["ompl_found"] = poses is not None
        if poses is not None:
            row["ompl_length_m"] = xy_length(poses)
            row["ompl_certified_m"] = path_clearance(scene, poses, shortest_turn=True).certified
        candidates = [(row[key], source) for key, source in
                      (("ompl_length_m", "ompl"), ("witness_length_m", "witness"))
                      if row.get(key) is not None
                      and row[key.replace("length", "certified")] >= clearance]
        if candidates:
            row["reference_length_m"], row["reference_source"] = min(candidates)
            row["bound_time_s"] = row["reference_length_m"] / world["v_max"]
        rows.append(row)
        print(f"{row['world_id']}: OMPL {_number(row.get('ompl_length_m'))} m, witness "
              f"{_number(row.get('witness_length_m'))} m, bound "
              f"{_number(row.get('bound_time_s'))} s", flush=True)
    return rows


# --- step 3: runs beside their bounds --------------------------------------------


def read_csv(path) -> list[dict]:
    """The rows of a CSV file (text values)."""
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def write_csv(path: Path, rows, columns) -> None:
    """A CSV file with these columns (missing values empty), its folder made."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(columns), extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)


def _flag(value) -> bool:
    return value is True or value == "True"


def _float(value):
    return None if value in (None, "") else float(value)


def _number(value, digits: int = 2) -> str:
    return "–" if value is None or value == "" else f"{float(value):.{digits}f}"


def true_clearance(run_dir: Path, world: dict) -> float | None:
    """[m] the least exact clearance of the true body at the run's logged
    poses (trajectory.npz) to the world's obstacles; None without the file."""
    path = Path(run_dir) / "trajectory.npz"
    if not path.exists():
        return None
    with np.load(path) as npz:
        poses = np.column_stack([npz["x"], npz["y"], npz["theta"]])
    return float(body_clearance(scene_of(world), poses).min()) if len(poses) else None


def joined_rows(results_csv: Path, bounds_csv: Path, worlds_json: Path | None = None
                ) -> list[dict]:
    """Each run of a batch's results.csv with its world's bound: time / bound
    for a reached run and, given worlds.json, the least true clearance."""
    bounds = {r["world_id"]: r for r in read_csv(bounds_csv)}
    worlds = {}
    if worlds_json is not None:
        worlds = {w["world_id"]: w for w in json.loads(Path(worlds_json).read_text())}
    rows = []
    for run in read_csv(results_csv):
        name = world_id(run["run_id"])
        bound = bounds.get(name, {})
        row = {**run, "world_id": name, "bound_time_s": bound.get("bound_time_s"),
               "reference_source": bound.get("reference_source")}
        reached = _float(run.get("time_to_goal_s"))
        if _flag(run["success"]) and reached and _float(row["bound_time_s"]):
            row["time_over_bound"] = reached / float(row["bound_time_s"])
        if name in worlds:
            row["true_clearance_m"] = true_clearance(
                Path(results_csv).parent / "runs" / run["run_id"], worlds[name])
        rows.append(row)
    return rows


def summary_markdown(rows: list[dict]) -> str:
    """Per family: reached/total, median and largest time / bound, least true
    clearance (exact body, logged poses) and the simulator's least clearance;
    then each mirrored pair side by side; then every run."""
    lines = ["| family | reached | median time / bound | max time / bound | "
             "least true clearance [m] | least min_clearance_m [m] |",
             "|---|---:|---:|---:|---:|---:|"]
    for family in sorted({r["family"] for r in rows}) + ["all"]:
        members = [r for r in rows if family in ("all", r["family"])]
        reached = [r for r in members if _flag(r["success"])]
        ratios = [r["time_over_bound"] for r in reached if "time_over_bound" in r]
        true = [r["true_clearance_m"] for r in members if r.get("true_clearance_m") is not None]
        simulated = [float(r["min_clearance_m"]) for r in members if r.get("min_clearance_m")]
        lines.append(
            f"| {family} | {len(reached)}/{len(members)} | "
            f"{_number(statistics.median(ratios) if ratios else None)} | "
            f"{_number(max(ratios) if ratios else None)} | "
            f"{_number(min(true) if true else None, 3)} | "
            f"{_number(min(simulated) if simulated else None, 3)} |")
    by_world = {r["world_id"]: r for r in rows}
    pairs = ["", "| world | outcome | time [s] | mirrored outcome | mirrored time [s] | "
             "difference |", "|---|---|---:|---|---:|---:|"]
    for name, row in sorted(by_world.items()):
        twin = by_world.get(name + "_mirror")
        if twin is None:
            continue
        a, b = _float(row.get("time_to_goal_s")), _float(twin.get("time_to_goal_s"))
        difference = f"{100.0 * (b - a) / a:+.0f} %" if a and b else "–"
        pairs.append(f"| {name} | {row['outcome']} | {_number(a, 1)} | {twin['outcome']} | "
                     f"{_number(b, 1)} | {difference} |")
    worlds = ["", "| world | outcome | time to goal [s] | bound [s] (source) | time / bound | "
              "least true clearance [m] |", "|---|---|---:|---:|---:|---:|"]
    for row in rows:
        worlds.append(f"| {row['world_id']} | {row['outcome']} | "
                      f"{_number(row.get('time_to_goal_s'), 1)} | "
                      f"{_number(row.get('bound_time_s'), 1)} ({row.get('reference_source')}) | "
                      f"{_number(row.get('time_over_bound'))} | "
                      f"{_number(row.get('true_clearance_m'), 3)} |")
    return "\n".join(lines + pairs + worlds)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    make = commands.add_parser("worlds", help="the suite's worlds and witnesses (Drake)")
    make.add_argument("suite", help="suite file or built-in name (e.g. se2)")
    make.add_argument("--out", type=Path, default=Path("out/se2/worlds.json"))
    plan_ = commands.add_parser("bounds", help="OMPL's path and the bound time per world")
    plan_.add_argument("worlds", type=Path, help="worlds.json of the worlds step")
    plan_.add_argument("--out", type=Path, default=Path("out/se2/bounds.csv"))
    plan_.add_argument("--time-limit", type=float, default=30.0,
                       help="[s] RRT-Connect's budget per world to find a path")
    plan_.add_argument("--improve-time", type=float, default=10.0,
                       help="[s] PRM*'s budget per world to shorten it")
    plan_.add_argument("--seed", type=int, default=1, help="OMPL's random seed")
    join = commands.add_parser("compare", help="a batch's runs beside their bounds")
    join.add_argument("results", type=Path, help="a batch's results.csv")
    join.add_argument("bounds", type=Path, help="bounds.csv of the same suite")
    join.add_argument("--worlds", type=Path, help="worlds.json (for the true clearance)")
    join.add_argument("--out", type=Path, help="write the joined rows here (CSV)")
    args = parser.parse_args(argv)
    if args.command == "worlds":
        records = world_records(args.suite)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(records) + "\n")
        print(f"{len(records)} worlds written to {args.out}")
    elif args.command == "bounds":
        _import_ompl()  # before any work
        rows = bound_rows(json.loads(args.worlds.read_text()), args.time_limit,
                          args.improve_time, args.seed)
        write_csv(args.out, rows, BOUND_COLUMNS)
        found = sum(bool(r["ompl_found"]) for r in rows)
        print(f"OMPL found a path in {found} of {len(rows)} worlds; written {args.out}")
    else:
        rows = joined_rows(args.results, args.bounds, args.worlds)
        if args.out is not None:
            extra = ("world_id", "bound_time_s", "reference_source", "time_over_bound",
                     "true_clearance_m")
            write_csv(args.out, rows, list(read_csv(args.results)[0]) + list(extra))
        print(summary_markdown(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
