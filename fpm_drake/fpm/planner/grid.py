"""Occupancy grids: their geometry, a scene rasterised onto one, the clearance
map (SciPy's distance transform) and the traversal cost made from it."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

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
    ``max_cells`` cells.

    The cells are centred on the middle of the points' bounding box, so a
    mirrored set of points (y -> -y, x -> -x) gets the mirrored cell centres and
    a mirrored world is rasterised the same way, cell for cell."""
    points = np.asarray(points_W, dtype=float).reshape(-1, 2)
    lower = points.min(axis=0) - margin
    upper = points.max(axis=0) + margin
    extent = upper - lower
    resolution = max(float(resolution), math.sqrt(float(np.prod(extent)) / max_cells))
    shape = tuple(int(math.ceil(e / resolution)) + 1 for e in extent[::-1])
    centre = 0.5 * (lower + upper)
    spans = (np.array(shape[::-1]) - 1) * resolution
    origin = centre - 0.5 * spans
    return GridSpec((float(origin[0]), float(origin[1])), resolution, shape)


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
