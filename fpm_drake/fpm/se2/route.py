"""The pose planner's 2-D stage: a route for the robot's centre and the
corridor of cells round it that the lattice search covers.

The centre can only stand where some heading keeps the clearance asked for:
at least the footprint's inner radius plus that clearance from every
obstacle (less a cell for the rounding of an outline's inner disc). Those
cells get the clearance-weighted cost of
:func:`fpm_drake.fpm.planner.traversal_cost`, preferring cells where the
footprint turns freely (its reach plus d_s). SciPy's compiled Dijkstra from
the goal gives every cell its cost to go; the route is walked from the start
to the neighbour of least edge cost plus cost to go, exact ties broken by a
fixed order of the moves mirrored with the world (:func:`chirality`), so
that a mirrored world gives the mirrored route.

The corridor is the cells within ``free`` of the route and within ``tight``
of its *constrained* cells (where some heading does not keep the clearance:
room to move the position to where a turn fits), among the cells joined to
the start.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage, sparse
from scipy.sparse.csgraph import dijkstra

from fpm_drake.fpm.backend import kernel
from fpm_drake.fpm.planner import NEIGHBOURS, CostModel, GridSpec, traversal_cost
from fpm_drake.fpm.se2.state_space import axis_cells, cell_coordinates
from fpm_drake.fpm.se2.validity import Footprint

SQRT2 = math.sqrt(2.0)


def chirality(start_U, goal_U, start_theta: float, goal_theta, clearance: np.ndarray) -> int:
    """+1 or −1, negated by the mirror y → −y: the side of the goal from the
    start (in y), else of the goal's heading, else of the start's, else of
    the map's obstacles about the start (all in centred cell units,
    :mod:`fpm_drake.fpm.se2.state_space`); +1 for a world that is its own
    mirror."""
    candidates = [goal_U[1] - start_U[1]]
    if goal_theta is not None:
        candidates.append(math.sin(goal_theta))
    candidates.append(math.sin(start_theta))
    rows = np.arange(clearance.shape[0]) - 0.5 * (clearance.shape[0] - 1)
    weight = 1.0 / (1.0 + np.minimum(clearance, 1e6))
    candidates.append(float(np.sum(weight.sum(axis=1) * (rows - start_U[1]))))
    for value in candidates:
        if value > 1e-12:
            return 1
        if value < -1e-12:
            return -1
    return 1


def step_priority(steps, sigma: int) -> np.ndarray:
    """(len(steps),) each step's rank (0 first) among exact ties: straight on
    in x, then in y toward the ``sigma`` side, the diagonals, the knight
    steps; the mirror (rows negated) of a step has the mirrored rank."""
    order = [(0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (-1, 1), (1, -1), (-1, -1),
             (1, 2), (-1, 2), (2, 1), (-2, 1), (1, -2), (-1, -2), (2, -1), (-2, -1)]
    ranked = [(sigma * di, dj) for di, dj in order]
    return np.array([ranked.index(tuple(step)) for step in steps])


def centre_threshold(footprint: Footprint, clearance: float, resolution: float) -> float:
    """[m] the least map clearance of a cell where the centre can stand with
    some heading keeping ``clearance``: the capsule's centre is a point of
    its core, an outline's centre has its inner disc round it (less a cell
    for the rounding)."""
    return clearance + footprint.radius + max(
        0.0, footprint.inner_radius - footprint.radius - resolution)


def route_cost(clearance: np.ndarray, footprint: Footprint, least: float, safety_distance: float,
               edge_band: float, edge_weight: float) -> np.ndarray:
    """Cost per metre of each cell for the centre (+inf where it cannot
    stand with ``least`` kept): :func:`fpm_drake.fpm.planner.traversal_cost`
    from the centre threshold up to the footprint's reach plus d_s."""
    model = CostModel(min_clearance=centre_threshold(footprint, least, 0.0),
                      preferred_clearance=footprint.reach + safety_distance,
                      clearance_weight=0.5, edge_band=edge_band, edge_weight=edge_weight)
    return traversal_cost(clearance, model)


@kernel
def grid_cost_to_go(cost: np.ndarray, resolution: float, sources) -> np.ndarray:
    """(cells,) the cheapest 8-connected route cost from each cell to the
    nearest of ``sources`` (flat indices) over the cells of finite ``cost``
    (an edge: its length times the mean of its two cells' costs); +inf where
    none joins. SciPy's compiled Dijkstra."""
    rows, columns = cost.shape
    padded = np.full((rows + 2, columns + 2), np.inf)
    padded[1:-1, 1:-1] = cost
    width = columns + 2
    nodes = np.flatnonzero(np.isfinite(padded))
    local = np.full(padded.size, -1, dtype=np.int64)
    local[nodes] = np.arange(len(nodes))
    flat = padded.ravel()
    here = flat[nodes]
    targets = np.stack([local[nodes + di * width + dj] for di, dj in NEIGHBOURS], axis=1)
    weights = np.stack([(0.5 * resolution * math.hypot(di, dj)) * (here + flat[nodes + di * width
                                                                               + dj])
                        for di, dj in NEIGHBOURS], axis=1)
    keep = targets >= 0
    graph = sparse.csr_matrix((weights[keep], targets[keep].astype(np.int32),
                               np.concatenate([[0], np.cumsum(keep.sum(axis=1))])),
                              shape=(len(nodes), len(nodes)))
    r, c = np.divmod(np.asarray(sources, dtype=np.int64), columns)
    source_nodes = local[(r + 1) * width + c + 1]
    result = np.full(rows * columns, np.inf)
    source_nodes = source_nodes[source_nodes >= 0]
    if len(source_nodes):
        distance = dijkstra(graph, directed=True, indices=source_nodes, min_only=True)
        pr, pc = np.divmod(nodes, width)
        result[(pr - 1) * columns + (pc - 1)] = distance
    return result


def nearest_cells(grid: GridSpec, point_U) -> list[int]:
    """Flat indices of the grid cells nearest a point in centred cell units
    (one, or two or four where it lies half way), inside the grid."""
    rows = sorted({int(v) for v in axis_cells(point_U[1], grid.shape[0])})
    columns = sorted({int(v) for v in axis_cells(point_U[0], grid.shape[1])})
    return [i * grid.shape[1] + j for i in rows for j in columns
            if 0 <= i < grid.shape[0] and 0 <= j < grid.shape[1]]


def snapped_cells(grid: GridSpec, passable: np.ndarray, point_U, radius: float) -> list[int]:
    """Flat indices of the passable cells nearest a point: its own nearest
    cells if passable, else the nearest within ``radius`` [m] (all as near)."""
    own = [c for c in nearest_cells(grid, point_U) if passable.ravel()[c]]
    if own:
        return own
    rows, columns = np.nonzero(passable)
    u = cell_coordinates(grid, rows, columns)
    d2 = (u[:, 0] - point_U[0]) ** 2 + (u[:, 1] - point_U[1]) ** 2
    near = d2 <= (radius / grid.resolution) ** 2
    if not near.any():
        return []
    pick = near & (d2 <= d2[near].min())
    return list(rows[pick] * grid.shape[1] + columns[pick])


def walk_route(cost: np.ndarray, resolution: float, to_go: np.ndarray, starts, sigma: int
               ) -> np.ndarray:
    """(m,) flat cells from the cheapest of ``starts`` down ``to_go`` to a cell
    of cost to go 0: each step to the neighbour of least edge cost plus cost
    to go, exact ties by :func:`step_priority`."""
    rows, columns = cost.shape
    order = np.argsort(step_priority(NEIGHBOURS, sigma), kind="stable")
    moves = [(NEIGHBOURS[m][0], NEIGHBOURS[m][1], 0.5 * resolution * math.hypot(*NEIGHBOURS[m]))
             for m in order]
    starts = np.asarray(starts, dtype=np.int64)
    values = to_go.ravel()[starts]
    r0, c0 = np.divmod(starts, columns)
    u = cell_coordinates(GridSpec((0.0, 0.0), 1.0, cost.shape), r0, c0)
    cell = int(starts[np.lexsort((-sigma * u[:, 1], u[:, 0], values))[0]])
    path = [cell]
    flat_cost, flat_to_go = cost.ravel(), to_go.ravel()
    while flat_to_go[cell] > 0.0 and len(path) <= cost.size:
        i, j = divmod(cell, columns)
        here = float(flat_cost[cell])
        best, best_value = -1, math.inf
        for di, dj, half_length in moves:  # the first of equal ones: the priority's
            if 0 <= i + di < rows and 0 <= j + dj < columns:
                other = (i + di) * columns + j + dj
                value = half_length * (here + float(flat_cost[other])) + float(flat_to_go[other])
                if value < best_value:
                    best, best_value = other, value
        if best < 0:
            break
        cell = best
        path.append(cell)
    return np.array(path, dtype=np.int64)


def dilated(mask: np.ndarray, cells: int) -> np.ndarray:
    """``mask`` grown by ``cells`` cells (a square: separable, symmetric)."""
    if cells <= 0:
        return mask.copy()
    return ndimage.maximum_filter(mask, size=2 * cells + 1, mode="constant", cval=False)


def corridor(route: np.ndarray, constrained: np.ndarray, reachable: np.ndarray,
             resolution: float, free: float, tight: float) -> np.ndarray:
    """The cells within ``free`` [m] of the ``route`` (a mask) and within
    ``tight`` [m] of its ``constrained`` cells, among the ``reachable``."""
    near = dilated(route, int(round(free / resolution)))
    tight_cells = route & constrained
    if tight_cells.any():
        near |= dilated(tight_cells, int(round(tight / resolution)))
    return near & reachable
