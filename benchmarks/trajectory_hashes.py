"""Hashes of closed-loop trajectories: the check that a change moved code and
not behaviour.

Runs ten scenarios — the paper's four, a doorway, an office floor (whose
sensed map grows), dense clutter, crossing movers, two wide robots meeting in
a corridor and at a junction — and prints the SHA-256 of each trajectory (every logged
column, in order, as float64 bytes). Run it before and after a change and
compare: ``python benchmarks/trajectory_hashes.py > before.txt``.

    python benchmarks/trajectory_hashes.py [--duration S] [--only NAME ...]
"""

from __future__ import annotations

import argparse
import hashlib

import numpy as np

from fpm_drake.generators import generate
from fpm_drake.scenario import load_named_scenario
from fpm_drake.simulation import scenario_for, simulate


def scenarios(duration: float) -> dict:
    """Name → scenario, kinematic mode (plant mode for the §4.2 pair, as shipped)."""
    made = {name: load_named_scenario(name) for name in (
        "paper_situation_1", "paper_situation_2", "paper_gap_method_1", "paper_gap_method_2",
        "doorway", "corridor_meeting")}
    made["office_floor"] = generate("office_floor", seed=102)
    made["dense_clutter"] = generate("dense_clutter", seed=0)
    made["moving_crossing"] = generate("moving_crossing", count=3, seed=0)
    made["junction_meeting"] = generate("junction", width=1.6, seed=1)
    return {name: scenario_for(s, duration=min(duration, s.simulation.duration))
            for name, s in made.items()}


def trajectory_hash(trajectory: dict) -> str:
    digest = hashlib.sha256()
    for column in trajectory:
        digest.update(column.encode())
        digest.update(np.ascontiguousarray(trajectory[column], dtype=float).tobytes())
    return digest.hexdigest()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0,
                        help="simulated seconds at most per scenario (default 30)")
    parser.add_argument("--only", nargs="*", help="run only these")
    args = parser.parse_args()
    for name, scenario in scenarios(args.duration).items():
        if args.only and name not in args.only:
            continue
        result = simulate(scenario, log_pmfs=False)
        print(f"{name:22s} {result.summary['outcome']:12s} "
              f"{trajectory_hash(result.trajectory)}", flush=True)


if __name__ == "__main__":
    main()
