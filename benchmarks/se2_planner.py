"""Replan time of the SE(2) pose planner (fpm_drake.fpm.se2, issue 30 target:
≤ 100 ms on a 20 m × 20 m map at the guidance's 0.1 m cells).

    nice -n 10 python benchmarks/se2_planner.py [--repeats N] [--json]

One replan is :func:`fpm_drake.fpm.se2.plan_pose_path` on a map whose
clearance (:func:`fpm_drake.fpm.planner.clearance_map`) is given — the
guidance's mapper keeps it. Worlds of 20 m × 20 m, built cell by cell, for
the shipped body (its 1.0 m × 0.4 m rectangle) and the capsule fitted to it,
d_s = 0.3 m: random boxes corner to corner, an office of rooms and doors, a
long 1.2 m corridor with a bend, a half turn for a goal at the end of a dead
end, a door with a sideways corridor right behind it, a 1.0 m bend where
d_s must be relaxed, and a wall whose gap nothing passes. Prints a table:
the median and largest wall time of the repeats (after one run to warm up)
and the median CPU time of the process (the planner is single-threaded: on
a shared machine the wall time grows with the load, the CPU time less);
plain numpy and SciPy: no Drake.
"""

import argparse
import json
import math
import os
import statistics
import time

import numpy as np

from fpm_drake.fpm.capsule import fit_capsule
from fpm_drake.fpm.parameters import GuidanceParams
from fpm_drake.fpm.planner import GridSpec, clearance_map
from fpm_drake.fpm.se2 import plan_pose_path

SIZE = 20.0
RESOLUTION = GuidanceParams().resolution
BODY = np.array([[0.2, 0.5], [-0.2, 0.5], [-0.2, -0.5], [0.2, -0.5]])
CAPSULE = fit_capsule(BODY)
SAFETY = 0.3


def grid(centred_cell: bool = True) -> GridSpec:
    """A 20 m grid centred on the origin, a cell centred there or four meeting there."""
    cells = int(round(SIZE / RESOLUTION)) + (1 if centred_cell else 0)
    low = -0.5 * (cells - 1) * RESOLUTION
    return GridSpec((low, low), RESOLUTION, (cells, cells))


def boxes(spec: GridSpec, rectangles, free: bool = False) -> np.ndarray:
    """The cells whose centres lie in one of the rectangles (x0, x1, y0, y1);
    with ``free``, every other cell."""
    xs, ys = spec.centres()
    mask = np.zeros(spec.shape, dtype=bool)
    for x0, x1, y0, y1 in rectangles:
        rows = (ys >= y0 - 1e-9) & (ys <= y1 + 1e-9)
        mask[np.ix_(rows, (xs >= x0 - 1e-9) & (xs <= x1 + 1e-9))] = True
    return ~mask if free else mask


def bordered(occupied: np.ndarray) -> np.ndarray:
    occupied = occupied.copy()
    occupied[[0, -1], :] = True
    occupied[:, [0, -1]] = True
    return occupied


def random_boxes():
    spec = grid()
    rng = np.random.default_rng(3)
    rectangles = []
    while len(rectangles) < 40:
        x, y = rng.uniform(-9.0, 9.0, 2)
        hx, hy = rng.uniform(0.1, 0.8, 2)
        if min(math.hypot(x + 8, y + 8), math.hypot(x - 8, y - 8)) > 2.0:
            rectangles.append((x - hx, x + hx, y - hy, y + hy))
    return spec, bordered(boxes(spec, rectangles)), (-8.0, -8.0, 0.0), (8.0, 8.0, math.pi / 2)


def office():
    """Three by two rooms behind 0.2 m walls, 1.0 m doors (their cells free)."""
    spec = grid()
    walls = [(-3.4, -3.3, -10, 10), (3.3, 3.4, -10, 10), (-10, 10, -0.05, 0.05)]
    doors = [(-3.5, -3.2, 4.0, 4.9), (3.2, 3.5, -5.5, -4.6), (-7.0, -6.1, -0.2, 0.2),
             (6.0, 6.9, -0.2, 0.2), (3.2, 3.5, 5.0, 5.9)]
    occupied = boxes(spec, walls) & ~boxes(spec, doors)
    return spec, bordered(occupied), (-8.0, -7.0, 0.0), (8.0, 7.0, math.pi)


def long_bend():
    """A 1.2 m corridor (free cells) 17 m along x, then 8 m along y."""
    spec = grid(centred_cell=False)
    occupied = boxes(spec, [(-9.0, 8.55, -0.55, 0.55), (7.45, 8.55, -0.55, 8.5)], free=True)
    return spec, occupied, (-8.0, 0.05, math.pi / 2), (8.05, 7.5, math.pi)


def dead_end():
    """A room, and off it a 1.2 m dead-end corridor: the robot in the corridor
    must reach its end facing the other way."""
    spec = grid()
    occupied = boxes(spec, [(-9.0, -3.0, -3.0, 3.0), (-3.0, 8.0, -0.5, 0.5)], free=True)
    return spec, occupied, (2.0, 0.0, math.pi / 2), (7.3, 0.0, -math.pi / 2)


def door_then_corridor():
    """A room, a 1.2 m door in its wall, and right behind it a 1.2 m corridor
    across the way."""
    spec = grid()
    occupied = boxes(spec, [(-9.0, -1.0, -6.0, 6.0), (-1.0, 0.0, -0.5, 0.5),
                            (0.0, 1.0, -8.0, 8.0)], free=True)
    return spec, occupied, (-6.0, 0.0, 0.0), (0.5, 7.0, 0.0)


def tight_bend():
    """A 1.0 m bend: no turn through it keeps d_s (a relaxed path)."""
    spec = grid(centred_cell=False)
    occupied = boxes(spec, [(-9.0, 0.45, -0.45, 0.45), (-0.45, 0.45, -0.45, 8.5)], free=True)
    return spec, occupied, (-8.0, 0.05, math.pi / 2), (0.05, 7.5, math.pi)


def no_passage():
    """A wall across the map with a 0.5 m gap."""
    spec = grid()
    occupied = bordered(boxes(spec, [(-0.1, 0.1, -10, -0.25), (-0.1, 0.1, 0.25, 10)]))
    return spec, occupied, (-8.0, 0.0, 0.0), (8.0, 0.0, 0.0)


WORLDS = {"random boxes": random_boxes, "office": office, "1.2 m bend, 25 m": long_bend,
          "dead end, half turn": dead_end, "door, sideways corridor": door_then_corridor,
          "1.0 m bend (relaxed)": tight_bend, "no passage": no_passage}


def measure(repeats: int) -> list[dict]:
    rows = []
    for name, make in WORLDS.items():
        spec, occupied, start, goal = make()
        clearance = clearance_map(occupied, spec.resolution)
        for shape_name, shape in (("rectangle", BODY), ("capsule", CAPSULE)):
            path = plan_pose_path(clearance, spec, start, goal, shape, SAFETY)
            times, cpu = [], []
            for _ in range(repeats):
                begin, begin_cpu = time.perf_counter(), time.process_time()
                path = plan_pose_path(clearance, spec, start, goal, shape, SAFETY)
                times.append(time.perf_counter() - begin)
                cpu.append(time.process_time() - begin_cpu)
            rows.append({
                "world": name, "footprint": shape_name,
                "map": f"{spec.shape[1]} x {spec.shape[0]}",
                "median_ms": 1e3 * statistics.median(times), "max_ms": 1e3 * max(times),
                "cpu_median_ms": 1e3 * statistics.median(cpu),
                "length_m": None if path is None else path.length,
                "min_clearance_m": None if path is None else float(np.min(path.clearance[1:])),
                "relaxed": None if path is None else path.relaxed,
                "nodes": None if path is None else path.nodes})
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    rows = measure(args.repeats)
    if args.json:
        print(json.dumps(rows, indent=1))
        return
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; "
          f"{args.repeats} repeats; d_s {SAFETY} m; cells {RESOLUTION} m")
    print(f"{'world':26} {'footprint':10} {'map':9} {'median':>8} {'max':>8} {'cpu':>8} "
          f"{'length':>8} {'min clear':>9} {'relaxed':>7} {'nodes':>6}")
    for r in rows:
        found = r["length_m"] is not None
        print(f"{r['world']:26} {r['footprint']:10} {r['map']:9} {r['median_ms']:6.1f}ms "
              f"{r['max_ms']:6.1f}ms {r['cpu_median_ms']:6.1f}ms "
              + (f"{r['length_m']:7.2f}m {r['min_clearance_m']:8.3f}m {str(r['relaxed']):>7} "
                 f"{r['nodes']:6d}" if found else f"{'no path':>8}"))


if __name__ == "__main__":
    main()
