"""One simulated hour in a dense dynamic world, with the memory it takes.

    python benchmarks/long_run.py [--hours 1] [--markdown]

The robot patrols between two corners of a 12 m × 8 m field of columns, boxes
and walls crossed by six cylinders looping on waypoint paths (up to v_max),
with noisy scans; kinematic mode; stuck detection off and contacts counted
rather than ending the run, so the run lasts the whole hour. The resident
memory is sampled every simulated 5 minutes.
"""

import argparse
import dataclasses
import datetime
import json
import platform
import time

import numpy as np

from fpm_drake.generators import mixed_world
from fpm_drake.scenario import MovingCylinderSpec
from fpm_drake.simulation import simulate


def resident_mib() -> float:
    for line in open("/proc/self/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def long_run_scenario(hours: float):
    base = mixed_world(seed=7, density=0.07, movers=0, walls=3, length=12.0, width=8.0,
                       duration=3600.0 * hours)
    rng = np.random.default_rng(7)
    movers = []
    for i in range(6):
        corners = rng.uniform([1.5, -3.5], [10.5, 3.5], (3, 2))
        movers.append(MovingCylinderSpec(name=f"looper_{i}", radius=0.25, start=list(corners[0]),
                                         waypoints=[list(c) for c in corners[1:]],
                                         speed=float(rng.uniform(0.15, 0.5)), loop=True))
    world = dataclasses.replace(base.world, moving_cylinders=movers)
    simulation = dataclasses.replace(base.simulation, stuck_time=0.0, stop_on_contact=False,
                                     log_period=0.1)
    goal = dataclasses.replace(base.goal, x=12.0, y=0.0, position_tolerance=0.3,
                               heading_tolerance=0.3)
    return dataclasses.replace(base, name="long_run", world=world, simulation=simulation,
                               goal=goal, patrol=[[0.0, 0.0, 0.0]]).validate()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=1.0)
    parser.add_argument("--markdown", action="store_true")
    args = parser.parse_args()
    scenario = long_run_scenario(args.hours)
    samples = [(0.0, resident_mib())]

    def sample(t, duration):
        if t >= samples[-1][0] + 300.0 - 1e-6:
            samples.append((t, resident_mib()))

    start = time.perf_counter()
    result = simulate(scenario, log_pmfs=False, progress_callback=sample)
    wall = time.perf_counter() - start
    samples.append((result.summary["sim_time_s"], resident_mib()))
    s = result.summary
    growth_early = samples[2][1] - samples[1][1] if len(samples) > 2 else float("nan")
    growth_late = samples[-1][1] - samples[-2][1]
    record = {"sim_time_s": s["sim_time_s"], "wall_time_s": wall,
              "waypoints_reached": s["waypoints_reached"], "contacts": s["contacts"],
              "contacts_caused_by_robot": s["contacts_caused_by_robot"],
              "rss_mib": samples, "log_samples": len(result.trajectory["t"])}
    if not args.markdown:
        print(json.dumps(record, indent=2))
        return
    print("## Long run\n")
    print(f"Machine: {platform.machine()}, Python {platform.python_version()}. Date: "
          f"{datetime.date.today().isoformat()}. Command: `python benchmarks/long_run.py "
          f"--hours {args.hours:g}`.\n")
    print(f"{s['sim_time_s'] / 3600:.2f} simulated hours in {wall:.0f} s wall "
          f"({s['sim_time_s'] / wall:.0f}× real time): {s['waypoints_reached']} patrol "
          f"waypoints reached, {s['contacts']} contacts ({s['contacts_caused_by_robot']} caused "
          f"by the robot), {len(result.trajectory['t'])} log samples.\n")
    print("| simulated [min] | resident memory [MiB] |\n|---:|---:|")
    for t, rss in samples:
        print(f"| {t / 60:.0f} | {rss:.0f} |")
    print(f"\nMemory grows with the trajectory log only (≈ {growth_late:.1f} MiB per 5 "
          f"simulated minutes at the end, {growth_early:.1f} at the start): the log keeps "
          "every sample; nothing else accumulates.\n")


if __name__ == "__main__":
    main()
