"""Closed-loop check of the compiled core: the same trajectories on both backends.

    python benchmarks/backend_equality.py [--duration 10] [--json]

Runs each scenario — the built-in ones (the paper's four, a doorway, a corridor
meeting) and generated ones (an office floor, clutter, movers, junctions) —
once per backend, each backend in its own process chosen by
``FPM_DRAKE_BACKEND``, and hashes every logged trajectory column (the pose,
the commands, the PMF decisions, the safety status; bytes of float64). The
compiled kernels equal their numpy references bit for bit
(tests/test_compiled.py), so every hash must match; the table says so per
scenario, with each backend's wall time. Exit status 1 if any differs.
"""

import argparse
import hashlib
import json
import os
import subprocess
import sys
import time

import numpy as np

BUILT_IN = ("paper_situation_1", "paper_situation_2", "paper_gap_method_1",
            "paper_gap_method_2", "doorway", "corridor_meeting")
"""The scenarios of fpm_drake/diagrams (the paper's four among them)."""
GENERATED = (("office_floor", {"seed": 1}), ("dense_clutter", {"seed": 0}),
             ("random_clutter", {"seed": 2, "density": 0.1}), ("moving_crossing", {"seed": 0}),
             ("mixed_world", {"seed": 0}), ("junction", {"seed": 0}), ("corridor", {"seed": 0}),
             ("four_column_gap", {"seed": 0, "spacing": 1.0}),
             ("gap", {"seed": 0, "width": 1.2, "kind": "walls"}))
"""(family, parameters) of fpm_drake.generators."""


def scenarios():
    """(label, scenario) of every scenario checked."""
    from fpm_drake.generators import generate
    from fpm_drake.scenario import load_named_scenario

    for name in BUILT_IN:
        yield name, load_named_scenario(name)
    for family, params in GENERATED:
        yield f"{family}:{params['seed']}", generate(family, **params)


def trajectory_hash(trajectory: dict) -> str:
    """sha256 over every column of a run's trajectory, in name order."""
    digest = hashlib.sha256()
    for name in sorted(trajectory):
        digest.update(name.encode())
        digest.update(np.ascontiguousarray(trajectory[name], dtype=np.float64).tobytes())
    return digest.hexdigest()


def run(scenario, duration: float) -> dict:
    """One run on this process's backend: its hash, outcome and wall time."""
    from fpm_drake.simulation import simulate

    start = time.perf_counter()
    result = simulate(scenario, duration=duration, log_pmfs=False)
    return {"hash": trajectory_hash(result.trajectory), "outcome": result.summary["outcome"],
            "backend": result.summary["backend"], "sim_time_s": result.summary["sim_time_s"],
            "wall_s": time.perf_counter() - start}


def _worker(duration: float) -> None:
    print(json.dumps({label: run(scenario, duration) for label, scenario in scenarios()}))


def on_backend(backend: str, duration: float) -> dict:
    """Every scenario's :func:`run` in a fresh process with FPM_DRAKE_BACKEND=backend."""
    env = dict(os.environ, FPM_DRAKE_BACKEND=backend)
    process = subprocess.run([sys.executable, __file__, "--worker", "--duration", str(duration)],
                             env=env, capture_output=True, text=True, check=True)
    return json.loads(process.stdout.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="each run's limit [s]")
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        _worker(args.duration)
        return 0
    runs = {backend: on_backend(backend, args.duration) for backend in ("numpy", "compiled")}
    numpy_runs, compiled_runs = runs["numpy"], runs["compiled"]
    same = {label: numpy_runs[label]["hash"] == compiled_runs[label]["hash"]
            for label in numpy_runs}
    if args.json:
        print(json.dumps({"duration_s": args.duration, "runs": runs, "same": same}, indent=2))
    else:
        print(f"| scenario | outcome ({args.duration:g} s limit) | sim [s] | trajectory sha256 "
              "(numpy) | compiled | numpy wall [s] | compiled wall [s] |")
        print("|---|---|---:|---|---|---:|---:|")
        for label, n in numpy_runs.items():
            c = compiled_runs[label]
            print(f"| {label} | {n['outcome']} | {n['sim_time_s']:.2f} | {n['hash'][:16]} | "
                  f"{'same' if same[label] else c['hash'][:16]} | {n['wall_s']:.2f} | "
                  f"{c['wall_s']:.2f} |")
        backends = {r["backend"] for r in numpy_runs.values()}, \
            {r["backend"] for r in compiled_runs.values()}
        print(f"\n{sum(same.values())} of {len(same)} scenarios hash the same; summaries "
              f"report backends {sorted(backends[0])} and {sorted(backends[1])}")
    return 0 if all(same.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
