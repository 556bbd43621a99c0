"""Real-time factor of the paper's §4.2 gap run (Method II) in the closed loop.

    python benchmarks/bench_closed_loop.py [--repeats 3] [--json]

Plant mode (MultibodyPlant, 1e-2 s step) and kinematic mode (no dynamics, 5e-2 s
step), both with the 20 Hz Python FPM controllers, the sensors, the monitor
and the loggers (PMF logging off, as in batch runs). Each run builds a fresh
diagram; the best of the repeats after one warm-up run is reported.
"""

import argparse
import json

from fpm_drake.scenario import load_named_scenario
from fpm_drake.simulation import simulate


def measure(mode: str, repeats: int) -> dict:
    scenario = load_named_scenario("paper_gap_method_2")
    simulate(scenario, mode=mode, log_pmfs=False)  # warm-up: imports, caches
    runs = [simulate(scenario, mode=mode, log_pmfs=False).summary for _ in range(repeats)]
    best = max(runs, key=lambda s: s["real_time_factor"])
    return {"mode": mode, "time_step_s": best["time_step_s"],
            "control_period_s": best["control_period_s"], "sim_time_s": best["sim_time_s"],
            "wall_time_s": best["wall_time_s"], "real_time_factor": best["real_time_factor"],
            "outcome": best["outcome"]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    rows = [measure(mode, args.repeats) for mode in ("plant", "kinematic")]
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    print("| mode | time step [s] | control period [s] | simulated [s] | wall [s] | "
          "real-time factor | outcome |")
    print("|---|---:|---:|---:|---:|---:|---|")
    for r in rows:
        print(f"| {r['mode']} | {r['time_step_s']} | {r['control_period_s']} | "
              f"{r['sim_time_s']:.2f} | {r['wall_time_s']:.3f} | {r['real_time_factor']:.0f}× | "
              f"{r['outcome']} |")


if __name__ == "__main__":
    main()
