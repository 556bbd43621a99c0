"""Path guidance math (ours, not the paper's): an occupancy grid of what the
robot knows, its clearance, a shortest path that prefers wide passages, and a
carrot point on it for the FPM.

The FPM is a local method: between a wall and a doorway it sees only the
obstacles in range, and with the goal behind a long wall it can slide along
the wall for ever. The planner gives it the topology. Its grid is inflated by
the robot's *narrowest* half-extent plus d_s (the capsule's ``Ca + d_s``):
any gap that the turned capsule fits through is open, the rotation that makes
it passable is the FPM's job (:mod:`fpm_drake.fpm.passage`). A clearance cost
makes the path prefer passages wide enough to take without turning when the
detour is short.

Grid work is SciPy's: ``scipy.ndimage.distance_transform_edt`` for the
clearance and ``scipy.sparse.csgraph.dijkstra`` (compiled) for the
cost-to-go, on an 8-connected grid graph whose structure is built once per
grid shape.

Grid convention: cell (i, j) (row i along y, column j along x) has its centre
at ``origin + (j, i)·resolution`` in the world frame W.
"""

from __future__ import annotations

import bisect
import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage, sparse
from scipy.sparse.csgraph import dijkstra

from fpm_drake.fpm.planar_scene import PlanarScene, world_to_robot

SQRT2 = math.sqrt(2.0)


@dataclass(frozen=True)
class GridSpec:
    """The geometry of a grid: cell (0, 0)'s centre ``origin`` = (x, y) [m],
    the cell size ``resolution`` [m] and ``shape`` = (rows along y, columns
    along x)."""

    origin: tuple
    resolution: float
    shape: tuple

    @property
    def size(self) -> int:
        return self.shape[0] * self.shape[1]

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """(x of each column, y of each row) [m]."""
        return (self.origin[0] + self.resolution * np.arange(self.shape[1]),
                self.origin[1] + self.resolution * np.arange(self.shape[0]))

    def cell(self, point_W) -> tuple[int, int]:
        """The (row, column) holding ``point_W``, clamped into the grid."""
        j = int(round((float(point_W[0]) - self.origin[0]) / self.resolution))
        i = int(round((float(point_W[1]) - self.origin[1]) / self.resolution))
        return (min(max(i, 0), self.shape[0] - 1), min(max(j, 0), self.shape[1] - 1))

    def cells(self, points_W) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(rows, columns, inside) of points (…, 2); outside points are clamped."""
        i, j, inside = self._unclamped_cells(points_W)
        return (*self._clamped(i, j), inside)

    def sample(self, values: np.ndarray, points_W, outside: float = math.inf) -> np.ndarray:
        """``values`` (a grid-shaped array) at the cells holding ``points_W``
        (…, 2); ``outside`` for points outside the grid."""
        points = np.asarray(points_W, dtype=float)
        return self.sample_xy(values, points[..., 0], points[..., 1], outside)

    def sample_xy(self, values: np.ndarray, x, y, outside: float = math.inf) -> np.ndarray:
        """:meth:`sample` with the points' x and y [m] given apart (arrays of
        one shape: no (…, 2) array to build)."""
        # When all are inside, read through one flat index made in floats
        # (exact for these integers; a heading plan reads ~10⁵ cells: 2.7 →
        # 1.9 ms).
        i, j = self._rounded_xy(x, y)
        if values.ndim == 2 and (np.size(i) == 0 or np.size(j) == 0 or (
                i.min() >= 0.0 and j.min() >= 0.0
                and i.max() < self.shape[0] and j.max() < self.shape[1])):
            return values.ravel()[(i * self.shape[1] + j).astype(np.intp)]
        i, j, inside = self._indexed(i, j)
        return np.where(inside, values[self._clamped(i, j)], outside)

    def _unclamped_cells(self, points_W) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(rows, columns, inside) of points (…, 2), rows and columns not clamped."""
        points = np.asarray(points_W, dtype=float)
        return self._unclamped_cells_xy(points[..., 0], points[..., 1])

    def _unclamped_cells_xy(self, x, y) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self._indexed(*self._rounded_xy(x, y))

    def _rounded_xy(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """(rows, columns) of the points with x and y [m], unclamped, as
        (integer-valued) floats."""
        return (np.rint((y - self.origin[1]) / self.resolution),
                np.rint((x - self.origin[0]) / self.resolution))

    def _indexed(self, i, j) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(rows, columns, inside) as integers from :meth:`_rounded_xy`."""
        i, j = i.astype(np.int64), j.astype(np.int64)
        inside = (i >= 0) & (i < self.shape[0]) & (j >= 0) & (j < self.shape[1])
        return i, j, inside

    def _clamped(self, i, j) -> tuple[np.ndarray, np.ndarray]:
        """Rows and columns clamped into the grid."""
        return (np.minimum(np.maximum(i, 0), self.shape[0] - 1),
                np.minimum(np.maximum(j, 0), self.shape[1] - 1))

    def flat_cells_xy(self, x, y) -> np.ndarray:
        """The flat indices (row-major) of the cells holding the points with
        x and y [m] (arrays of one shape) that lie inside the grid; the
        others are left out."""
        i, j, inside = self._unclamped_cells_xy(x, y)
        return (i * self.shape[1] + j)[inside]

    def point(self, row: int, column: int) -> np.ndarray:
        """The world position of a cell's centre."""
        return np.array([self.origin[0] + column * self.resolution,
                         self.origin[1] + row * self.resolution])


def grid_around(points_W, margin: float, resolution: float, max_cells: int) -> GridSpec:
    """A grid covering ``points_W`` (e.g. start, goal, waypoints) with ``margin``
    all round, at ``resolution`` or coarser so that it has at most
    ``max_cells`` cells."""
    points = np.asarray(points_W, dtype=float).reshape(-1, 2)
    lower = points.min(axis=0) - margin
    upper = points.max(axis=0) + margin
    extent = upper - lower
    resolution = max(float(resolution), math.sqrt(float(np.prod(extent)) / max_cells))
    shape = tuple(int(math.ceil(e / resolution)) + 1 for e in extent[::-1])
    return GridSpec((float(lower[0]), float(lower[1])), resolution, shape)


def grid_covering(grid: GridSpec, lower, upper, max_cells: int):
    """``grid`` grown by whole cells (the same resolution and cell centres) so
    that it covers the box from ``lower`` to ``upper`` ((x, y) [m]), and the
    (rows, columns) by which its cells moved in it; None if it covers the box
    already or the grown grid would have more than ``max_cells`` cells."""
    res = grid.resolution
    rows, columns = grid.shape
    # How many cells to add below and above, along x (columns) and y (rows).
    left = max(0, math.ceil((grid.origin[0] - lower[0]) / res))
    bottom = max(0, math.ceil((grid.origin[1] - lower[1]) / res))
    right = max(0, math.ceil((upper[0] - grid.origin[0]) / res) - (columns - 1))
    top = max(0, math.ceil((upper[1] - grid.origin[1]) / res) - (rows - 1))
    if left == bottom == right == top == 0:
        return None
    shape = (rows + bottom + top, columns + left + right)
    if shape[0] * shape[1] > max_cells:
        return None
    origin = (grid.origin[0] - left * res, grid.origin[1] - bottom * res)
    return GridSpec(origin, res, shape), (bottom, left)


def embedded(values: np.ndarray, shape: tuple, offset: tuple, fill) -> np.ndarray:
    """A ``shape`` array of ``fill`` with ``values`` at rows and columns from
    ``offset`` on (a grid's values in the grid grown from it,
    :func:`grid_covering`)."""
    grown = np.full(shape, fill, dtype=values.dtype)
    grown[offset[0]:offset[0] + values.shape[0], offset[1]:offset[1] + values.shape[1]] = values
    return grown


def rasterize(scene: PlanarScene, grid: GridSpec) -> np.ndarray:
    """Occupied cells (rows × columns, bool): a cell is occupied when an obstacle
    (circle or rectangle of ``scene``) comes within half a cell diagonal of its
    centre, i.e. when the obstacle touches the cell. Each obstacle only visits
    the cells of its bounding box."""
    occupied = np.zeros(grid.shape, dtype=bool)
    xs, ys = grid.centres()
    pad = 0.5 * SQRT2 * grid.resolution
    for shape_kind, rows in (("circle", scene.circles), ("box", scene.boxes)):
        for row in rows:
            if shape_kind == "circle":
                cx, cy, reach = row[0], row[1], row[2]
            else:
                cx, cy, reach = row[0], row[1], math.hypot(row[3], row[4])
            j0, j1 = np.searchsorted(xs, [cx - reach - pad, cx + reach + pad])
            i0, i1 = np.searchsorted(ys, [cy - reach - pad, cy + reach + pad])
            if j0 >= j1 or i0 >= i1:
                continue
            gx, gy = np.meshgrid(xs[j0:j1], ys[i0:i1])
            if shape_kind == "circle":
                inside = np.hypot(gx - cx, gy - cy) <= row[2] + pad
            else:
                local = world_to_robot(np.stack([gx, gy], axis=-1), row[:3])
                outside = np.maximum(np.abs(local) - row[3:5], 0.0)
                inside = np.hypot(outside[..., 0], outside[..., 1]) <= pad
            occupied[i0:i1, j0:j1] |= inside
    return occupied


def clearance_map(occupied: np.ndarray, resolution: float) -> np.ndarray:
    """[m] for every cell, the distance from its centre to the nearest occupied
    cell's centre (SciPy's exact Euclidean distance transform); 0 on occupied
    cells, +inf everywhere if nothing is occupied."""
    if not occupied.any():
        return np.full(occupied.shape, np.inf)
    # SciPy's feature transform (each cell's nearest occupied cell), then the
    # distance to it with the arithmetic of ``distance_transform_edt`` — each
    # offset times the cell size, squared, summed, square root: the same bits —
    # without its full-size index and offset arrays (9.6 → 7.7 ms at 400 × 400).
    nearest = ndimage.distance_transform_edt(~occupied, sampling=resolution,
                                             return_distances=False, return_indices=True)
    rows, columns = occupied.shape
    squared = np.subtract(nearest[0], np.arange(rows, dtype=np.int32)[:, None], dtype=float)
    squared *= resolution
    squared *= squared
    across = np.subtract(nearest[1], np.arange(columns, dtype=np.int32), dtype=float)
    across *= resolution
    across *= across
    squared += across
    return np.sqrt(squared, out=squared)


@dataclass(frozen=True)
class CostModel:
    """How a cell's clearance becomes its traversal cost.

    Attributes:
        min_clearance: [m] cells with less clearance are impassable (the
            robot's narrowest half-extent plus d_s, less half a cell diagonal
            of slack for the discretisation).
        sight_clearance: [m] the clearance a straight line to the carrot keeps
            (:func:`carrot`): the narrowest half-extent plus d_s in full, with a
            little to spare, since the FPM keeps d_s exactly.
        preferred_clearance: [m] from this clearance on a cell costs its
            length only (wide enough to pass without turning).
        clearance_weight: a cell at ``min_clearance`` costs
            (1 + clearance_weight) times its length; linear in between.
        edge_band: [m] within this of ``min_clearance`` a cell costs
            ``edge_weight`` times more again, growing quadratically toward the
            minimum: the path keeps to the middle of a narrow passage and
            meets it square, which is how a wide body must enter it.
        edge_weight: see ``edge_band``.
    """

    min_clearance: float
    preferred_clearance: float
    clearance_weight: float = 0.5
    sight_clearance: float = 0.0
    edge_band: float = 0.15
    edge_weight: float = 4.0


SIGHT_MARGIN = 0.05
"""[m] what the straight line to the carrot keeps beyond Ca + d_s."""


def cost_model_for(capsule, safety_distance: float, guidance) -> CostModel:
    """The planner's cost model for a robot with ``capsule``: passable down to
    the narrowest half-extent plus d_s (Ca + d_s, less half a cell diagonal for
    the grid's discretisation), comfortable from the widest (max(CL, CR) + Ca
    + d_s: wide enough not to turn); the line to the carrot keeps Ca + d_s
    + SIGHT_MARGIN where the path does."""
    slack = 0.5 * math.sqrt(2.0) * guidance.resolution
    narrowest = capsule.radius + safety_distance
    widest = capsule.reach + safety_distance
    return CostModel(min_clearance=max(narrowest - slack, 0.0), preferred_clearance=widest,
                     clearance_weight=guidance.clearance_weight,
                     sight_clearance=narrowest + SIGHT_MARGIN)


def traversal_cost(clearance: np.ndarray, model: CostModel) -> np.ndarray:
    """Cost per unit length of each cell (+inf where impassable)."""
    span = max(model.preferred_clearance - model.min_clearance, 1e-9)
    narrowness = np.clip((model.preferred_clearance - clearance) / span, 0.0, 1.0)
    edge = np.clip((model.min_clearance + model.edge_band - clearance)
                   / max(model.edge_band, 1e-9), 0.0, 1.0)
    cost = 1.0 + model.clearance_weight * narrowness + model.edge_weight * edge * edge
    return np.where(clearance >= model.min_clearance, cost, np.inf)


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


@dataclass
class Carrot:
    """A point on the path for the FPM to head for.

    Attributes:
        point: (x, y) [m], world frame.
        heading: the path's direction there [rad].
        remaining: the path length from the robot's nearest path point to the
            end [m].
        index: the path segment of that nearest point.
    """

    point: np.ndarray
    heading: float
    remaining: float
    index: int


MIN_CARROT_DISTANCE = 0.5
"""[m] a carrot in strict sight nearer than this is not worth heading for:
the robot is at the mouth of a narrow passage (see :func:`carrot`)."""
LINE_OF_SIGHT_SKIP = 0.5
"""[m] the first stretch of the robot → carrot segment is not checked: the
robot itself may stand closer to something than the planner's minimum."""


@dataclass(frozen=True)
class Polyline:
    """A path's points and the per-segment geometry that every carrot needs,
    computed once per path (a path is planned a few times a second, the
    carrot moves at the control rate).

    Attributes:
        points: (M, 2) world points [m].
        start: (M − 1, 2) the first point of each segment; ``segment`` its
            vector, ``length`` its length, ``safe`` the length kept above 0
            (1e-12) for dividing by it.
        along: (M,) the path length up to each point [m].
    """

    points: np.ndarray
    start: np.ndarray
    segment: np.ndarray
    length: np.ndarray
    safe: np.ndarray
    along: np.ndarray

    @staticmethod
    def of(points) -> Polyline:
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        segment = np.diff(points, axis=0)
        length = np.hypot(segment[:, 0], segment[:, 1])
        safe = np.maximum(length, 1e-12)
        along = np.concatenate([[0.0], np.cumsum(length)])
        for array in (points, segment, length, safe, along):
            array.setflags(write=False)
        return Polyline(points, points[:-1], segment, length, safe, along)

    @property
    def total_length(self) -> float:
        return float(self.along[-1])

    def nearest(self, position) -> tuple[int, float]:
        """(k, s): the segment holding the path point nearest ``position`` and
        the path length up to that point [m]."""
        if len(self.segment) == 0:
            return 0, 0.0
        a_x, a_y = self.start[:, 0], self.start[:, 1]
        s_x, s_y = self.segment[:, 0], self.segment[:, 1]
        t = np.minimum(np.maximum(((position[0] - a_x) * s_x + (position[1] - a_y) * s_y)
                                  / (self.safe * self.safe), 0.0), 1.0)
        k = int(np.argmin(np.hypot(a_x + t * s_x - position[0], a_y + t * s_y - position[1])))
        return k, float(self.along[k] + t[k] * self.length[k])

    def point_at(self, s_value: float) -> tuple[float, float]:
        """(x, y) at path length ``s_value`` (clamped): :meth:`at` for one
        value, in plain floats."""
        m = min(max(bisect.bisect_right(self.along, s_value) - 1, 0), len(self.segment) - 1)
        u = min(max((s_value - float(self.along[m])) / float(self.safe[m]), 0.0), 1.0)
        return (float(self.start[m, 0]) + u * float(self.segment[m, 0]),
                float(self.start[m, 1]) + u * float(self.segment[m, 1]))

    def at(self, s_values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(points (n, 2), segments (n,)) at path lengths ``s_values`` (clamped)."""
        m = np.minimum(np.maximum(np.searchsorted(self.along, s_values, side="right") - 1, 0),
                       len(self.segment) - 1)
        u = np.minimum(np.maximum((s_values - self.along[m]) / self.safe[m], 0.0), 1.0)
        return self.start[m] + u[:, None] * self.segment[m], m


def carrot(path, position_W, lookahead: float, clearance: np.ndarray | None = None,
           grid: GridSpec | None = None, min_clearance: float = 0.0) -> Carrot:
    """The carrot on ``path`` (a :class:`Polyline` or its (M, 2) points): the
    point ``lookahead`` [m] further along the path than the
    path point nearest to ``position_W`` — or, with a clearance map, the
    farthest point up to there that the robot sees in a straight line keeping
    ``min_clearance`` all along (the carrot does not cut a corner into a wall,
    and stops before a narrow passage, so the robot reaches its mouth first);
    if that is nearer than MIN_CARROT_DISTANCE, the farthest it sees keeping
    as much clearance as the path itself keeps up there (straight into the
    passage); the nearest point ahead if none is in sight."""
    line = path if isinstance(path, Polyline) else Polyline.of(path)
    position = np.array([float(position_W[0]), float(position_W[1])])
    if len(line.points) == 1:
        return Carrot(line.points[0].copy(), 0.0, 0.0, 0)
    k, s_here = line.nearest(position)
    end = line.total_length
    remaining = end - s_here
    if grid is not None:
        step = grid.resolution
    else:
        step = max(float(np.median(line.safe)), 1e-3)
    arc = np.minimum(s_here + np.arange(1, max(1, int(math.ceil(lookahead / step))) + 1) * step,
                     end)
    arc[-1] = min(s_here + lookahead, end)
    candidates, segments = line.at(arc)
    choice = len(arc) - 1
    if clearance is not None and grid is not None:
        offsets = candidates - position
        distance = np.hypot(offsets[:, 0], offsets[:, 1])
        count = int(math.ceil(lookahead / grid.resolution)) + 1
        fractions = np.arange(1, count + 1) / count
        seen = grid.sample_xy(clearance, position[0] + fractions[None, :] * offsets[:, 0, None],
                              position[1] + fractions[None, :] * offsets[:, 1, None])
        checked = fractions[None, :] * distance[:, None] > LINE_OF_SIGHT_SKIP
        # Sight with min_clearance all along: a carrot before a narrow passage,
        # so that the robot reaches its mouth first ...
        in_sight = np.flatnonzero(((seen >= min_clearance) | ~checked).all(axis=1))
        if len(in_sight) and distance[in_sight[-1]] >= MIN_CARROT_DISTANCE:
            choice = int(in_sight[-1])
        else:
            # ... and at the mouth, as much clearance as the path keeps up to
            # the candidate: straight on into the passage.
            along_path = np.minimum.accumulate(grid.sample(clearance, candidates))
            relaxed = np.flatnonzero(((seen >= along_path[:, None] - 1e-9) | ~checked).all(axis=1))
            choice = int(relaxed[-1]) if len(relaxed) else 0
    target, m = candidates[choice], int(segments[choice])
    # The direction over the next stretch (a single cell step is too jagged).
    ahead_x, ahead_y = line.point_at(min(float(arc[choice]) + lookahead, end))
    heading_x, heading_y = ahead_x - float(target[0]), ahead_y - float(target[1])
    if math.hypot(heading_x, heading_y) <= 1e-9:
        heading_x, heading_y = (float(v) for v in line.segment[m])
    return Carrot(target, math.atan2(heading_y, heading_x), remaining, k)


EVIDENCE_HIT = 3
EVIDENCE_MISS = 1
EVIDENCE_LIMIT = 12
"""The sensed map's per-cell evidence: +HIT where a beam ended, −MISS on the
cells a beam crossed, kept within ±LIMIT; a cell is occupied while its
evidence is positive. A static obstacle, hit in every scan, stays occupied; a
moving one is cleared after a few scans see through where it was."""


def update_evidence(evidence: np.ndarray, grid: GridSpec, X_WR, ranges, directions_R,
                    max_range: float, movers=None) -> np.ndarray:
    """The evidence grid after one range scan from pose ``X_WR``: the end cell
    of every valid beam that hit something (a range short of max_range by
    more than half a cell: a beam that returned nothing reads max_range)
    gains EVIDENCE_HIT; every cell a valid beam crossed before its end loses
    EVIDENCE_MISS. Invalid beams (NaN, negative) change nothing. Hits on
    ``movers`` — (centres (m, 2), reach (m,)), e.g. the tracked moving
    obstacles grown by a margin — mark nothing, and what the movers left
    before they were tracked is cleared: the map is of what stays."""
    ranges = np.asarray(ranges, dtype=float)
    valid = np.isfinite(ranges) & (ranges >= 0.0)
    ranges = np.where(valid, np.minimum(ranges, max_range), 0.0)
    x, y, theta = (float(v) for v in X_WR[:3])
    angles = theta + np.asarray(directions_R, dtype=float)
    u_x, u_y = np.cos(angles), np.sin(angles)
    step = grid.resolution
    samples = np.arange(0.5 * step, max_range, step)
    # Free space: points along each beam short of its end (by a cell).
    before = valid[:, None] & (samples[None, :] < ranges[:, None] - step)
    fx = x + u_x[:, None] * samples[None, :]
    fy = y + u_y[:, None] * samples[None, :]
    free = grid.flat_cells_xy(fx[before], fy[before])
    new = evidence.astype(np.int16, order="C", copy=True)  # (ravel below is a view)
    hit = valid & (ranges < max_range - 0.5 * step)
    hx, hy = x + u_x[hit] * ranges[hit], y + u_y[hit] * ranges[hit]
    if movers is not None and len(movers[0]):
        centres, reach = np.asarray(movers[0], float), np.asarray(movers[1], float)
    else:
        centres, reach = np.zeros((0, 2)), np.zeros(0)
    if len(centres):
        on_mover = np.any(np.hypot(hx[:, None] - centres[None, :, 0],
                                   hy[:, None] - centres[None, :, 1]) <= reach[None], axis=1)
        hx, hy = hx[~on_mover], hy[~on_mover]
    occupied = grid.flat_cells_xy(hx, hy)
    # Only the cells the scan touched change (the others are within the
    # limits already). A cell indexed twice in ``a[index] -= 1`` changes once:
    # each free cell loses MISS once, each hit cell gains HIT once.
    hit_cells = np.zeros(grid.size, dtype=bool)
    hit_cells[occupied] = True
    free = free[~hit_cells[free]]
    flat = new.ravel()
    flat[free] -= EVIDENCE_MISS
    flat[occupied] += EVIDENCE_HIT
    for cells in (free, occupied):
        flat[cells] = np.minimum(np.maximum(flat[cells], -EVIDENCE_LIMIT), EVIDENCE_LIMIT)
    if len(centres):
        # What a mover left behind before it was known to move is cleared.
        xs, ys = grid.centres()
        for (cx, cy), r in zip(centres, reach):
            j0, j1 = np.searchsorted(xs, [cx - r, cx + r])
            i0, i1 = np.searchsorted(ys, [cy - r, cy + r])
            if j0 < j1 and i0 < i1:
                gx, gy = np.meshgrid(xs[j0:j1], ys[i0:i1])
                block = new[i0:i1, j0:j1]
                inside = np.hypot(gx - cx, gy - cy) <= r
                block[inside] = np.minimum(block[inside], 0)
    return new
