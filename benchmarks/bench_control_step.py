"""Cost of one control step in closed loop (issue 12 target: median ≤ 1 ms,
guidance included).

    python benchmarks/bench_control_step.py [--repeats 3] [--json]

A control step is the robot's work at one instant: the FPM controller's
periodic update, the tracker's, and the path guidance's (the carrot, a replan
when one is due, and the mapper's update when it falls on that step), not the
simulated sensors' scan and detection (each system evaluates them before its
clock starts): the ``control_step_ms_median`` of every run's metrics
(``controller_step_ms_median`` is the controller alone). Beside it, each
run's real-time factor (the whole closed loop: sensors, replans and Drake's
stepping included; the best of the repeats).
Each scenario is a generated one with the full default capability (sensed
guidance, passage alignment, tracking), kinematic mode, no PMF logging; each
is run ``repeats`` times one after the other and the least median is kept
(wall-clock noise on a shared machine only ever adds).
"""

import argparse
import json

from fpm_drake.generators import generate
from fpm_drake.simulation import make_closed_loop, run_closed_loop

SCENARIOS = (("doorway", 0), ("office_floor", 1), ("dense_clutter", 0), ("random_clutter", 2))
"""(family, seed): a doorway, rooms joined by doors, dense clutter, clutter."""
FAMILY_PARAMS = {"random_clutter": {"density": 0.1}}


def measure(family: str, seed: int, repeats: int) -> dict:
    best = {"family": family, "seed": seed}
    for _ in range(repeats):
        scenario = generate(family, seed=seed, **FAMILY_PARAMS.get(family, {}))
        summary = run_closed_loop(make_closed_loop(scenario, log_pmfs=False)).summary
        best["outcome"] = summary["outcome"]
        for key in ("controller_step_ms_median", "control_step_ms_median",
                    "control_step_ms_max"):
            best[key] = min(best.get(key, float("inf")), summary[key])
        best["real_time_factor"] = max(best.get("real_time_factor", 0.0),
                                       summary["real_time_factor"])
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error("--repeats: must be >= 1")
    rows = [measure(family, seed, args.repeats) for family, seed in SCENARIOS]
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    for row in rows:
        print(f"{row['family']} seed {row['seed']} ({row['outcome']}): control step "
              f"{row['control_step_ms_median']:.2f} ms (controller "
              f"{row['controller_step_ms_median']:.2f} ms), max {row['control_step_ms_max']:.1f}"
              f" ms, {row['real_time_factor']:.0f}x real time")


if __name__ == "__main__":
    main()
