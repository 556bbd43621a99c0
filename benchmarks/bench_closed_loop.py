"""Real-time factor of the paper's §4.2 gap run (Method II) in the closed loop.

    python benchmarks/bench_closed_loop.py [--repeats 3] [--json]

Plant mode (MultibodyPlant, 1e-2 s step) and kinematic mode (no dynamics, 5e-2 s
step), both with the 20 Hz Python FPM controllers, the sensors, the monitor
and the loggers (PMF logging off, as in batch runs). Each run builds a fresh
diagram; the best of the repeats after one warm-up run is reported.

Beside it, what ``fpm-drake simulate`` itself prints for the same run with its
default outputs on (PMF logging, the replay page, the run folder), each in a
fresh process, best of the repeats: issue 14 wants it within 15 % of the above.
"""

import argparse
import json
import subprocess
import sys
import tempfile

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


def measure_cli(mode: str, repeats: int) -> dict:
    """The real-time factor ``fpm-drake simulate --mode MODE`` reports (its
    default scenario and outputs), best of ``repeats`` fresh processes."""
    factors = []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as out:
            done = subprocess.run([sys.executable, "-m", "fpm_drake.cli", "simulate", "--mode",
                                   mode, "--json", "--out", out], capture_output=True, text=True,
                                  check=True)
        factors.append(json.loads(done.stdout)["real_time_factor"])
    return {"mode": mode, "real_time_factor": max(factors)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    rows = [measure(mode, args.repeats) for mode in ("plant", "kinematic")]
    cli = [measure_cli(mode, args.repeats) for mode in ("plant", "kinematic")]
    if args.json:
        print(json.dumps({"benchmark": rows, "cli": cli}, indent=2))
        return
    print("| mode | time step [s] | control period [s] | simulated [s] | wall [s] | "
          "real-time factor | outcome |")
    print("|---|---:|---:|---:|---:|---:|---|")
    for r in rows:
        print(f"| {r['mode']} | {r['time_step_s']} | {r['control_period_s']} | "
              f"{r['sim_time_s']:.2f} | {r['wall_time_s']:.3f} | {r['real_time_factor']:.0f}× | "
              f"{r['outcome']} |")
    for r, c in zip(rows, cli):
        print(f"fpm-drake simulate --mode {c['mode']}: {c['real_time_factor']:.0f}× "
              f"({c['real_time_factor'] / r['real_time_factor']:.2f} of the benchmark)")


if __name__ == "__main__":
    main()
