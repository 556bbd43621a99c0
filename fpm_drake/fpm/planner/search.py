"""The cheapest route on a cost grid: SciPy's compiled Dijkstra, coarse to fine
on large grids, from the robot's cell to the goal's."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage, sparse
from scipy.sparse.csgraph import dijkstra

from fpm_drake.fpm.planar_scene import PlanarScene
from fpm_drake.fpm.planner.grid import GridSpec, clearance_map, grid_around, rasterize

NEIGHBOURS = ((0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1))
"""The 8-connected grid's steps (rows, columns)."""


COARSE_CELLS = 10_000
"""A grid of more than twice this many cells is searched coarse to fine
(:func:`plan_path`): first on a grid coarser by an integer factor, with at
most about this many cells, then at full resolution in a corridor round the
coarse path."""


CORRIDOR_HALF_WIDTH = 0.5
"""[m] the fine search's corridor: the cells within this of the coarse path."""


def cheapest_route(cost: np.ndarray, resolution: float, start_cell, goal_cell,
                   allowed: np.ndarray | None = None) -> tuple[float, np.ndarray] | None:
    """The cheapest 8-connected route from ``start_cell`` to ``goal_cell``
    over the passable cells (finite cost; with ``allowed``, only those where
    it is True): (its cost [m-equivalent], the flat indices of its cells,
    start first), or None (also for a cell outside the grid). An edge costs
    its length times the mean of its two cells' costs. SciPy's compiled
    Dijkstra from the goal, on the graph of the passable cells alone (8 edge
    slots per cell; a missing neighbour is a self-loop of infinite weight)."""
    if not all(0 <= cell[0] < cost.shape[0] and 0 <= cell[1] < cost.shape[1]
               for cell in (start_cell, goal_cell)):
        return None
    passable = np.isfinite(cost)
    if allowed is not None:
        passable &= allowed
    if not (passable[tuple(start_cell)] and passable[tuple(goal_cell)]):
        return None
    # Only the bounding box of the passable cells matters (a corridor's is
    # often much smaller than the grid): the cells keep their row-major order
    # in it, so the graph and the route are the same as on the whole grid.
    used_rows = np.flatnonzero(passable.any(axis=1))
    used_columns = np.flatnonzero(passable.any(axis=0))
    r0, c0 = int(used_rows[0]), int(used_columns[0])
    window = (slice(r0, int(used_rows[-1]) + 1), slice(c0, int(used_columns[-1]) + 1))
    # On the window padded by one impassable cell all round, a neighbour's
    # index is the cell's plus a fixed offset.
    inner = cost[window]
    padded = np.full((inner.shape[0] + 2, inner.shape[1] + 2), np.inf)
    padded[1:-1, 1:-1] = inner
    open_cells = np.zeros(padded.shape, dtype=bool)
    open_cells[1:-1, 1:-1] = passable[window]
    width = padded.shape[1]
    start = (start_cell[0] - r0 + 1) * width + start_cell[1] - c0 + 1
    goal = (goal_cell[0] - r0 + 1) * width + goal_cell[1] - c0 + 1
    flat, passable = padded.ravel(), open_cells.ravel()
    nodes = np.flatnonzero(passable)
    count = len(nodes)
    local = np.full(padded.size, -1, dtype=np.int32)
    local[nodes] = np.arange(count, dtype=np.int32)
    own = np.arange(count, dtype=np.int32)
    targets = np.empty((count, len(NEIGHBOURS)), dtype=np.int32)
    weights = np.empty((count, len(NEIGHBOURS)))
    here = flat[nodes]
    for k, (di, dj) in enumerate(NEIGHBOURS):
        neighbour = nodes + (di * width + dj)
        target = local[neighbour]
        linked = target >= 0
        targets[:, k] = np.where(linked, target, own)
        weights[:, k] = np.where(linked, (0.5 * resolution * math.hypot(di, dj))
                                 * (here + flat[neighbour]), np.inf)
    graph = sparse.csr_matrix((weights.ravel(), targets.ravel(),
                               np.arange(0, targets.size + 1, len(NEIGHBOURS))),
                              shape=(count, count))
    distance, predecessors = dijkstra(graph, directed=True, indices=int(local[goal]),
                                      return_predecessors=True)
    node, goal_node = int(local[start]), int(local[goal])
    if not np.isfinite(distance[node]):
        return None
    route = [node]
    while node != goal_node:
        node = int(predecessors[node])
        route.append(node)
    rows, columns = np.divmod(nodes[np.asarray(route)], width)
    return float(distance[local[start]]), (rows + r0 - 1) * cost.shape[1] + columns + c0 - 1


def connected(cost: np.ndarray, start_cell, goal_cell) -> bool:
    """Whether the passable cells join ``start_cell`` to ``goal_cell``
    (8-connected; SciPy's connected-component labelling)."""
    labels, _ = ndimage.label(np.isfinite(cost), structure=np.ones((3, 3), bool))
    return bool(labels[tuple(start_cell)] and labels[tuple(start_cell)] == labels[tuple(goal_cell)])


def coarse_factor(shape) -> int:
    """The integer factor by which :func:`plan_path` coarsens a grid first (1:
    it is searched at full resolution only)."""
    size = shape[0] * shape[1]
    return 1 if size <= 2 * COARSE_CELLS else int(math.ceil(math.sqrt(size / COARSE_CELLS)))


def coarse_corridor(cost: np.ndarray, resolution: float, start_cell, goal_cell, factor: int,
                    half_width: float = CORRIDOR_HALF_WIDTH) -> np.ndarray | None:
    """The cells within ``half_width`` [m] (at least a coarse cell) of the
    cheapest route on the grid coarser by ``factor``, or None if that has no
    route. A coarse cell costs the least of its fine cells (optimistic: a
    passage open at full resolution stays open, the fine search decides)."""
    ny, nx = cost.shape
    padded = (cost if ny % factor == 0 and nx % factor == 0 else
              np.pad(cost, ((0, -ny % factor), (0, -nx % factor)), constant_values=np.inf))
    coarse = functools.reduce(np.minimum, (padded[a::factor, b::factor]
                                           for a in range(factor) for b in range(factor)))
    route = cheapest_route(coarse, resolution * factor,
                           (start_cell[0] // factor, start_cell[1] // factor),
                           (goal_cell[0] // factor, goal_cell[1] // factor))
    if route is None:
        return None
    on_route = np.zeros(coarse.shape, dtype=bool)
    on_route.ravel()[route[1]] = True
    reach = max(1, int(math.ceil(half_width / (resolution * factor))))
    # The cells within ``reach`` coarse cells (Chebyshev) of the route: a
    # separable maximum filter, the same as ``reach`` 3 × 3 dilations.
    near = ndimage.maximum_filter(on_route, size=2 * reach + 1, mode="constant", cval=False)
    return np.repeat(np.repeat(near, factor, axis=0), factor, axis=1)[:ny, :nx]


def nearest_passable_cell(cost: np.ndarray, cell, grid: GridSpec, radius: float):
    """The passable cell nearest to ``cell`` within ``radius`` [m] (itself if
    passable), or None."""
    if np.isfinite(cost[cell]):
        return tuple(cell)
    reach = int(math.ceil(radius / grid.resolution))
    i0, j0 = max(cell[0] - reach, 0), max(cell[1] - reach, 0)
    window = np.isfinite(cost[i0:cell[0] + reach + 1, j0:cell[1] + reach + 1])
    if not window.any():
        return None
    rows, columns = np.nonzero(window)
    d2 = (rows + i0 - cell[0]) ** 2 + (columns + j0 - cell[1]) ** 2
    k = int(np.argmin(d2))
    if d2[k] * grid.resolution ** 2 > radius ** 2:
        return None
    return (int(rows[k] + i0), int(columns[k] + j0))


@dataclass
class PlannedPath:
    """A path on the grid from the start to the goal.

    Attributes:
        points: (M, 2) world points: the start, the cell centres, the goal.
        cost: its cost (length weighted by the clearance cost) [m].
        length: its geometric length [m].
    """

    points: np.ndarray
    cost: float
    length: float


def plan_path(cost: np.ndarray, grid: GridSpec, start_W, goal_W,
              snap_radius: float = 1.0) -> PlannedPath | None:
    """The cheapest 8-connected path from ``start_W`` to ``goal_W`` over the
    cost grid, or None if there is none. A start or goal in an impassable cell
    (the robot next to a wall) is snapped to the nearest passable cell within
    ``snap_radius``.

    A large grid (:func:`coarse_factor`) is searched coarse to fine: the
    cheapest route on the coarser grid, then the cheapest at full resolution
    within CORRIDOR_HALF_WIDTH of it (:func:`coarse_corridor`); over the whole
    grid if the corridor has none and start and goal are connected. The
    result may cost a little more than the whole grid's cheapest (a route the
    corridor leaves out), never passes a cell the whole grid would not."""
    start = nearest_passable_cell(cost, grid.cell(start_W), grid, snap_radius)
    goal = nearest_passable_cell(cost, grid.cell(goal_W), grid, snap_radius)
    if start is None or goal is None:
        return None
    route = None
    factor = coarse_factor(cost.shape)
    if factor > 1:
        corridor = coarse_corridor(cost, grid.resolution, start, goal, factor)
        if corridor is None:
            return None  # the coarse grid is optimistic: no route there, none here
        route = cheapest_route(cost, grid.resolution, start, goal, corridor)
        if route is None and not connected(cost, start, goal):
            return None  # the coarse grid saw through a thin wall round the goal
    if route is None:
        route = cheapest_route(cost, grid.resolution, start, goal)
    if route is None:
        return None
    rows, columns = np.unravel_index(route[1], cost.shape)
    centres = np.column_stack([grid.origin[0] + columns * grid.resolution,
                               grid.origin[1] + rows * grid.resolution])
    points = np.vstack([np.asarray(start_W[:2], float), centres, np.asarray(goal_W[:2], float)])
    return PlannedPath(points, route[0], polyline_length(points))


def polyline_length(points) -> float:
    points = np.asarray(points, dtype=float)
    return float(np.sum(np.hypot(*np.diff(points, axis=0).T))) if len(points) > 1 else 0.0


def shortest_path(scene: PlanarScene, start_W, goal_W, inflation: float,
                  resolution: float = 0.1, margin: float = 2.0,
                  max_cells: int = 40_000) -> PlannedPath | None:
    """The shortest grid path from start to goal around the obstacles inflated
    by ``inflation`` [m], in a region around start and goal (``margin``, or
    half their distance if more), or None. This is :func:`plan_path` without a
    clearance preference."""
    start = np.asarray(start_W[:2], dtype=float)
    goal = np.asarray(goal_W[:2], dtype=float)
    straight = float(np.hypot(*(goal - start)))
    grid = grid_around([start, goal], max(margin, 0.5 * straight), resolution, max_cells)
    clearance = clearance_map(rasterize(scene, grid), grid.resolution)
    cost = np.where(clearance > inflation, 1.0, np.inf)
    return plan_path(cost, grid, start, goal, snap_radius=0.0)


def shortest_path_length(scene: PlanarScene, start_W, goal_W, inflation: float,
                         resolution: float = 0.1, margin: float = 2.0,
                         max_cells: int = 40_000) -> tuple[float, bool]:
    """(length, found) of :func:`shortest_path`; if none is found, the
    straight-line distance and False."""
    path = shortest_path(scene, start_W, goal_W, inflation, resolution, margin, max_cells)
    straight = math.dist(start_W[:2], goal_W[:2])
    return (straight, False) if path is None else (max(path.length, straight), True)
