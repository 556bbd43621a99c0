"""Timing of one full FPM decision (translation + rotation), no Drake.

    python benchmarks/bench_decision.py [--repeats 2000] [--json]

For N directions and n obstacles (random circles around the robot, a random
range profile), it reports the median wall time of `fpm_drake.fpm.decision.decide`
over many runs, and a least-squares fit t ≈ c0 + c1·N + c2·n·N that shows the
cost is linear in obstacles × directions.
"""

import argparse
import json
import platform
import statistics
import time

import numpy as np

from fpm_drake.fpm.decision import decide
from fpm_drake.fpm.parameters import FpmParams
from fpm_drake.fpm.planar_scene import DetectedObstacles


def median_decision_time(num_directions: int, num_obstacles: int, repeats: int,
                         seed: int = 0) -> float:
    rng = np.random.default_rng(seed)
    params = FpmParams(num_directions=num_directions)
    distance = rng.uniform(1.0, 4.5, num_obstacles)
    bearing = rng.uniform(-np.pi, np.pi, num_obstacles)
    obstacles = DetectedObstacles(
        p_RQ=np.column_stack([distance * np.cos(bearing), distance * np.sin(bearing)]),
        radii=rng.uniform(0.0, 0.4, num_obstacles), num_circles=num_obstacles)
    ranges = rng.uniform(0.5, 4.0, num_directions)
    goal = np.array([6.0, 1.0])
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        decide(params, obstacles, ranges, goal, 0.0, previous_target_R=0.1)
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=2000)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()

    rows = []
    for n_dir in (90, 180, 360, 720):
        for n_obs in (1, 10, 100):
            seconds = median_decision_time(n_dir, n_obs, args.repeats)
            rows.append({"directions": n_dir, "obstacles": n_obs, "median_us": seconds * 1e6})
    design = np.array([[1.0, r["directions"], r["directions"] * r["obstacles"]] for r in rows])
    times = np.array([r["median_us"] for r in rows])
    coefficients, *_ = np.linalg.lstsq(design, times, rcond=None)
    predicted = design @ coefficients
    fit = {"c0_us": coefficients[0], "c1_us_per_direction": coefficients[1],
           "c2_us_per_obstacle_direction": coefficients[2],
           "max_relative_residual": float(np.max(np.abs(predicted - times) / times))}
    result = {"machine": f"{platform.machine()} {platform.processor() or ''}".strip(),
              "python": platform.python_version(), "repeats": args.repeats,
              "rows": rows, "fit": fit}
    if args.json:
        print(json.dumps(result, indent=2))
        return
    print(f"one decision (translation + rotation), median of {args.repeats} runs")
    print("| N directions | obstacles | median [µs] |")
    print("|---:|---:|---:|")
    for r in rows:
        print(f"| {r['directions']} | {r['obstacles']} | {r['median_us']:.1f} |")
    print(f"fit: t = {fit['c0_us']:.1f} µs + {fit['c1_us_per_direction']:.4f} µs·N "
          f"+ {fit['c2_us_per_obstacle_direction']:.5f} µs·n·N "
          f"(max relative residual {fit['max_relative_residual']:.0%})")


if __name__ == "__main__":
    main()
