"""Cost of one guidance replan (issue 12 target: ≤ 20 ms on a 20 m × 20 m map at 5 cm).

    python benchmarks/bench_planner.py [--repeats N] [--json]

A replan in `fpm_drake.guidance.PathGuidance` after a map change is: the
clearance of every cell (SciPy's exact distance transform, `clearance_map`; the
mapper recomputes it only when a cell changed between free and occupied), the
traversal cost (`traversal_cost`) and the cheapest path (`plan_path`: above
20 000 cells coarse to fine — SciPy's compiled Dijkstra on a coarser grid, then
at full resolution in a corridor round that route — then the path walked back
from the start) — and with a capsule that has a narrow side the heading plan
along the new path (`fpm_drake.fpm.heading_plan.plan_headings`: its first 8 m).
Measured on a 400 × 400 grid with 60 random columns and 8 walls
(the shipped robot's capsule and d_s), from one corner to the other; medians;
also at the default 0.1 m (`guidance.resolution`).
Plain numpy and SciPy: no Drake.
"""

import argparse
import json
import statistics
import time

import numpy as np

from fpm_drake.fpm.capsule import Capsule
from fpm_drake.fpm.heading_plan import plan_headings
from fpm_drake.fpm.parameters import GuidanceParams
from fpm_drake.fpm.planar_scene import PlanarScene
from fpm_drake.fpm.planner import (
    GridSpec,
    Polyline,
    clearance_map,
    cost_model_for,
    plan_path,
    rasterize,
    traversal_cost,
)

SIZE = 20.0
"""[m] the side of the square map."""
RESOLUTION = 0.05
"""[m] the cell size."""
SAFETY_DISTANCE = 0.3
"""[m] d_s, the paper's value."""


def random_scene(seed: int = 0) -> PlanarScene:
    """60 columns (r 0.15–0.4 m) and 8 walls (2–5 m long, any yaw) over the map,
    the two corners kept free."""
    rng = np.random.default_rng(seed)
    circles = []
    while len(circles) < 60:
        x, y = rng.uniform(0.0, SIZE, 2)
        if min(np.hypot(x - 1, y - 1), np.hypot(x - SIZE + 1, y - SIZE + 1)) > 2.0:
            circles.append([x, y, rng.uniform(0.15, 0.4)])
    boxes = []
    while len(boxes) < 8:
        x, y = rng.uniform(2.0, SIZE - 2.0, 2)
        boxes.append([x, y, rng.uniform(-np.pi, np.pi), rng.uniform(2.0, 5.0), 0.1])
    return PlanarScene(circles=circles, boxes=boxes)


def _median_ms(function, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def replan_cost(repeats: int = 20, seed: int = 0, resolution: float = RESOLUTION) -> dict:
    capsule = Capsule(radius=0.208, left=0.444, right=0.444)  # the shipped robot's fit
    cells = int(round(SIZE / resolution))
    grid = GridSpec(origin=(0.0, 0.0), resolution=resolution, shape=(cells, cells))
    occupied = rasterize(random_scene(seed), grid)
    model = cost_model_for(capsule, SAFETY_DISTANCE, GuidanceParams(resolution=resolution))
    clearance = clearance_map(occupied, resolution)
    cost = traversal_cost(clearance, model)
    start, goal = (1.0, 1.0), (SIZE - 1.0, SIZE - 1.0)
    path = plan_path(cost, grid, start, goal)
    return {
        "resolution_m": resolution,
        "cells": grid.size,
        "path_found": path is not None,
        "clearance_ms": _median_ms(lambda: clearance_map(occupied, resolution), repeats),
        "cost_ms": _median_ms(lambda: traversal_cost(clearance, model), repeats),
        "path_ms": _median_ms(lambda: plan_path(cost, grid, start, goal), repeats),
        "heading_plan_ms": _median_ms(lambda: plan_headings(
            Polyline.of(path.points), clearance, grid, capsule, SAFETY_DISTANCE), repeats),
        "path_replan_ms": _median_ms(lambda: replan(occupied, grid, model, None, start, goal),
                                     repeats),
        "replan_ms": _median_ms(lambda: replan(occupied, grid, model, capsule, start, goal),
                                repeats),
    }


def replan(occupied, grid, model, capsule, start, goal):
    """What PathGuidance does on a replan after a map change; the heading plan
    only with a ``capsule``."""
    clearance = clearance_map(occupied, grid.resolution)
    path = plan_path(traversal_cost(clearance, model), grid, start, goal)
    if capsule is not None:
        plan_headings(Polyline.of(path.points), clearance, grid, capsule, SAFETY_DISTANCE)
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    results = [replan_cost(args.repeats, resolution=r) for r in (RESOLUTION, 0.1)]
    print(json.dumps(results) if args.json else
          "\n\n".join("\n".join(f"{key}: {value}" for key, value in result.items())
                      for result in results))


if __name__ == "__main__":
    main()
