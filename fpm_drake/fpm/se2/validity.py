"""The footprint check of the pose planner: the map clearance of the robot's
own outline at (x, y, θ), and of the sweep of a turn between two heading
bins, against the map's distance transform.

A footprint is a *core* — sample points in the robot frame — grown by a
radius: the capsule is its segment P_R P_L grown by Ca (the distance to the
capsule is the distance to the segment less Ca, exactly); a convex outline
(e.g. the true rectangle) is its boundary grown by 0, and its inside as deep
as the clearance asked for needs (an obstacle nearer the boundary than that
is found from the boundary; none for d_s less the slack on the shipped
body, whose inradius is 0.2 m). The map clearance of a pose is the least
distance transform (:func:`fpm_drake.fpm.planner.clearance_map`) over the
cells of the core's points, less the radius. The points lie at most
half a cell apart, so every cell the core crosses is read.

Per heading bin the cells of the core are a fixed set of offsets from the
robot's cell, so over a window of cells the clearance of bin ``k`` is the
least of the distance transform shifted by each offset (one gather per
offset). A turn in place from bin ``k`` to ``k + 1`` sweeps the core through
the angles between: its offsets are those of the core at angles no more than
half a cell of arc apart, both bins included, so a turn is checked over all
it sweeps, not at its two ends only (at 5° bins the ends of the shipped
capsule move 3.9 cm between bins, at 10° 7.7 cm). A step between two cells at
one heading is checked at its two ends, a knight step (two cells one way, one
the other) at its middle too: the core in between lies within half a grid
step (5 and 7 cm at 0.1 m cells), a quarter of a knight step (5.6 cm), of a
checked pose — the 2-D planner's discretisation.

The distance transform is 1-Lipschitz over the cell centres, so a cell whose
own clearance exceeds the largest offset by more than ``cap`` has a
footprint clearance of at least ``cap`` at every heading: only the cells
nearer than that to an obstacle (the *band*) are gathered; the others read
``cap``, which is chosen where neither validity nor cost changes any more.

A sample that lies exactly half way between two cells reads the worse of
both (:func:`fpm_drake.fpm.se2.state_space.axis_cells`): the mirror of every
pose then reads the mirror of its cells.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fpm_drake.fpm.backend import kernel
from fpm_drake.fpm.capsule import Capsule
from fpm_drake.fpm.planner import GridSpec
from fpm_drake.fpm.se2.state_space import (
    KNIGHT_AXES,
    HeadingBins,
    Lattice,
    axis_cells,
    centred,
    cos_sin,
)


@dataclass(frozen=True)
class Footprint:
    """The robot's outline for the map check.

    Attributes:
        core: (m, 2) sample points in the robot frame [m], at most
            ``spacing`` apart.
        radius: [m] the outline is the core grown by this.
        inner_radius: [m] the largest disc about the robot centre inside the
            outline (a cell nearer an obstacle than this plus the clearance
            needed has no valid heading).
        reach: [m] the farthest point of the outline from the centre.
        spacing: [m] the core's sample spacing.
    """

    core: np.ndarray
    radius: float
    inner_radius: float
    reach: float
    spacing: float

    @staticmethod
    def of_capsule(capsule: Capsule, spacing: float) -> Footprint:
        """The capsule as its segment P_R P_L (sampled ``spacing`` apart, both
        ends and the centre included; symmetric about the centre when
        CL = CR) grown by Ca."""
        h = float(spacing)
        inner = np.arange(-math.floor(capsule.right / h), math.floor(capsule.left / h) + 1) * h
        along = np.unique(np.concatenate([[-capsule.right], inner, [capsule.left]]))
        along = along[(along >= -capsule.right) & (along <= capsule.left)]
        core = np.column_stack([np.zeros_like(along), along])
        core.setflags(write=False)
        return Footprint(core, float(capsule.radius), float(capsule.radius),
                         float(capsule.reach), h)

    @staticmethod
    def of_polygon(vertices_R, spacing: float, depth: float | None = None) -> Footprint:
        """A convex outline (vertices (M, 2) in the robot frame, any order;
        their convex hull is taken) as its boundary sampled every
        ``spacing`` and, unless ``depth`` is None, the points of a square
        lattice of that spacing inside it at least ``depth`` from its
        boundary (0: all of them). An obstacle inside the outline nearer
        its boundary than the clearance asked for is found from the
        boundary: inside points are needed only that far in."""
        hull = _convex_hull(np.asarray(vertices_R, dtype=float).reshape(-1, 2))
        h = float(spacing)
        pieces = []
        for p, q in zip(hull, np.roll(hull, -1, axis=0)):
            count = max(1, int(math.ceil(math.hypot(*(q - p)) / h)))
            pieces.append(p + np.arange(count)[:, None] / count * (q - p))
        edges = np.roll(hull, -1, axis=0) - hull
        # The outward normals and each vertex's offset along its edge's one.
        normal = np.column_stack([edges[:, 1], -edges[:, 0]]) / np.hypot(*edges.T)[:, None]
        offset = np.sum(normal * hull, axis=1)
        if depth is not None:
            low, high = hull.min(axis=0), hull.max(axis=0)
            gx, gy = np.meshgrid(
                np.arange(math.ceil(low[0] / h), math.floor(high[0] / h) + 1) * h,
                np.arange(math.ceil(low[1] / h), math.floor(high[1] / h) + 1) * h)
            lattice = np.column_stack([gx.ravel(), gy.ravel()])
            inside = np.min(offset[None, :] - lattice @ normal.T, axis=1)
            pieces.append(lattice[inside >= max(float(depth), 0.0) - 1e-12])
        core = np.vstack(pieces)
        core.setflags(write=False)
        inner = float(max(0.0, np.min(offset)))
        return Footprint(core, 0.0, inner, float(np.max(np.hypot(*hull.T))), h)

    @property
    def core_reach(self) -> float:
        """[m] the farthest core point from the centre."""
        return float(np.max(np.hypot(self.core[:, 0], self.core[:, 1])))


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """The convex hull (CCW) of points (Andrew's monotone chain)."""
    order = np.lexsort((points[:, 1], points[:, 0]))
    pts = [tuple(p) for p in points[order]]

    def half(sequence):
        chain = []
        for p in sequence:
            while len(chain) >= 2 and ((chain[-1][0] - chain[-2][0]) * (p[1] - chain[-2][1])
                                       - (chain[-1][1] - chain[-2][1]) * (p[0] - chain[-2][0])
                                       ) <= 0.0:
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(pts), half(reversed(pts))
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def footprint_for(shape, resolution: float, least: float = 0.0) -> Footprint:
    """The :class:`Footprint` of a :class:`~fpm_drake.fpm.capsule.Capsule`, of
    convex outline vertices (M, 2), or a Footprint itself, sampled every half
    cell of a grid of ``resolution``, for clearances of at least ``least``
    [m] (an outline's inside sampled from ``least`` less a sample spacing
    deep on)."""
    if isinstance(shape, Footprint):
        return shape
    spacing = 0.5 * resolution
    if isinstance(shape, Capsule):
        return Footprint.of_capsule(shape, spacing)
    outline = Footprint.of_polygon(shape, spacing)
    depth = least - spacing
    return outline if depth > outline.inner_radius else Footprint.of_polygon(
        shape, spacing, depth=max(0.0, depth))


def canonical_clearance(clearance: np.ndarray, resolution: float) -> np.ndarray:
    """A distance transform's values as ``resolution · sqrt(n)`` for the
    integer ``n`` of squared cells nearest each (+inf kept): two cells the
    same distance from an obstacle then read the same bits, whichever
    nearest cell the transform found (the offsets (3, 4) and (5, 0) give 0.5
    m and 0.5000000000000001 m at 0.1 m cells), so the planner's decisions
    do not depend on that choice."""
    squared = np.rint(np.square(np.asarray(clearance, dtype=float) / resolution))
    return resolution * np.sqrt(squared)


def rounded_offsets(points_U) -> np.ndarray:
    """(q, 2) the distinct (row, column) offsets of the cells nearest points
    (…, 2) given in cell units (x, y) relative to a cell centre; a point half
    way between cells adds both."""
    points = np.asarray(points_U, dtype=float).reshape(-1, 2)
    columns = [np.ceil(points[:, 0] - 0.5), np.floor(points[:, 0] + 0.5)]
    rows = [np.ceil(points[:, 1] - 0.5), np.floor(points[:, 1] + 0.5)]
    pairs = np.concatenate([np.column_stack([r, c]) for r in rows for c in columns])
    return np.unique(pairs.astype(np.int64), axis=0)


def rotated(core: np.ndarray, cos, sin) -> np.ndarray:
    """(a, m, 2) the core's points (m, 2) turned by each of the angles with
    cosines ``cos`` and sines ``sin`` (a,)."""
    cos, sin = np.asarray(cos, float)[:, None], np.asarray(sin, float)[:, None]
    x, y = core[None, :, 0], core[None, :, 1]
    return np.stack([x * cos - y * sin, x * sin + y * cos], axis=-1)


_OFFSETS: dict = {}
"""Offsets already worked out, by footprint, bins and resolution (a planner
replans with the same ones)."""


def _cached(kind, footprint: Footprint, bins: HeadingBins, resolution: float, make) -> list:
    key = (kind, footprint.core.tobytes(), footprint.core.shape, bins.count, float(resolution))
    if key not in _OFFSETS:
        if len(_OFFSETS) > 32:
            _OFFSETS.clear()
        _OFFSETS[key] = make(footprint, bins, resolution)
    return _OFFSETS[key]


def bin_offsets(footprint: Footprint, bins: HeadingBins, resolution: float) -> list:
    """Per heading bin, the (q, 2) cell offsets (rows, columns) of the core
    (worked out once per footprint, bins and resolution; not to be modified)."""
    return _cached("bins", footprint, bins, resolution, _bin_offsets)


def turn_offsets(footprint: Footprint, bins: HeadingBins, resolution: float) -> list:
    """Per bin ``k``, the (q, 2) cell offsets of the core swept by the turn
    from bin ``k`` to bin ``k + 1``: at angles at most half a cell of arc
    apart for the farthest core point (both bins included), placed
    symmetrically about the middle of the turn (worked out once per
    footprint, bins and resolution; not to be modified)."""
    return _cached("turns", footprint, bins, resolution, _turn_offsets)


def midpoint_offsets(footprint: Footprint, bins: HeadingBins, resolution: float) -> list:
    """Per knight axis (:data:`~fpm_drake.fpm.se2.state_space.KNIGHT_AXES`) a
    list per bin of the (q, 2) cell offsets of the core at the middle of
    that knight step (worked out once per footprint, bins and resolution;
    not to be modified)."""
    return _cached("knights", footprint, bins, resolution, _midpoint_offsets)


def _midpoint_offsets(footprint: Footprint, bins: HeadingBins, resolution: float) -> list:
    cos, sin = cos_sin(bins.angles())
    turned = rotated(footprint.core, cos, sin) / resolution
    result = []
    for di, dj in KNIGHT_AXES:
        shift = np.array([0.5 * dj, 0.5 * di])  # (x, y) in cells
        per_bin = [rounded_offsets(turned[k] + shift) for k in range(bins.count)]
        for offsets in per_bin:
            offsets.setflags(write=False)
        result.append(per_bin)
    return result


def _bin_offsets(footprint: Footprint, bins: HeadingBins, resolution: float) -> list:
    cos, sin = cos_sin(bins.angles())
    turned = rotated(footprint.core, cos, sin) / resolution
    result = [rounded_offsets(turned[k]) for k in range(bins.count)]
    for offsets in result:
        offsets.setflags(write=False)
    return result


def _turn_offsets(footprint: Footprint, bins: HeadingBins, resolution: float) -> list:
    reach = footprint.core_reach
    steps = max(1, int(math.ceil(reach * bins.step / (0.5 * resolution))))
    if steps % 2:
        steps += 1  # an even count: the middle angle is one of them
    fractions = (np.arange(steps + 1) - steps // 2) / steps  # −½ … ½
    result = []
    for k in range(bins.count):
        middle = (k - bins.count // 2 + 0.5) * bins.step  # in (−π, π)
        cos, sin = cos_sin(middle + fractions * bins.step)
        offsets = rounded_offsets(rotated(footprint.core, cos, sin) / resolution)
        offsets.setflags(write=False)
        result.append(offsets)
    return result


def _padded(clearance: np.ndarray, pad: int) -> np.ndarray:
    """The clearance with ``pad`` cells of 0 all round (outside the map counts
    as occupied)."""
    return np.pad(clearance, pad, mode="constant", constant_values=0.0)


def _offset_fields(padded_flat: np.ndarray, anchors: np.ndarray, width: int,
                   offsets: list) -> np.ndarray:
    """(len(offsets), n) the least of ``padded_flat`` over each offset set from
    each anchor (flat indices into the padded grid of ``width`` columns);
    identical offset sets are gathered once."""
    result = np.empty((len(offsets), len(anchors)))
    seen = {}
    for k, offset in enumerate(offsets):
        key = offset.tobytes()
        if key in seen:
            result[k] = result[seen[key]]
            continue
        seen[key] = k
        flat = offset[:, 0] * width + offset[:, 1]
        result[k] = padded_flat[anchors[None, :] + flat[:, None]].min(axis=0)
    return result


@dataclass(frozen=True)
class FootprintFields:
    """The footprint's map clearance over a lattice.

    Attributes:
        clearance: (K, n) [m] at each state (bin, window cell), at most ``cap``.
        turning: (K, n) [m] over the turn in place from bin k to bin k + 1,
            at most ``cap``.
        midpoints: (4, K, n) [m] at the middle of the knight step along each
            of KNIGHT_AXES from each state, at most ``cap`` (None without
            knight steps).
        cap: [m] the clearance above which the fields are not resolved.
        band: (n,) the window cells whose fields were gathered (the others
            read ``cap`` at every heading).
    """

    clearance: np.ndarray
    turning: np.ndarray
    midpoints: np.ndarray | None
    cap: float
    band: np.ndarray


def _reach(offset_sets) -> tuple[int, float]:
    """(the largest |row| or |column|, the largest length [cells]) over offset sets."""
    extent = max(int(np.abs(o).max()) for o in offset_sets)
    farthest = max(float(np.max(o[:, 0] ** 2 + o[:, 1] ** 2)) for o in offset_sets)
    return extent, math.sqrt(farthest)


def footprint_fields(clearance: np.ndarray, lattice: Lattice, footprint: Footprint,
                     cap: float, knights: bool = True) -> FootprintFields:
    """The :class:`FootprintFields` of ``footprint`` over ``lattice`` on the map
    ``clearance`` (canonical, :func:`canonical_clearance`; outside the grid
    counts as occupied), with the knight steps' middles if ``knights``."""
    grid, bins = lattice.grid, lattice.bins
    states = bin_offsets(footprint, bins, grid.resolution)
    turns = turn_offsets(footprint, bins, grid.resolution)
    middles = midpoint_offsets(footprint, bins, grid.resolution) if knights else []
    key = ("reach", footprint.core.tobytes(), bins.count, float(grid.resolution), knights)
    if key not in _OFFSETS:
        _OFFSETS[key] = _reach(states + turns + [o for axis in middles for o in axis])
    extent, farthest = _OFFSETS[key]
    n = len(lattice.cells)
    own = clearance.ravel()[lattice.cells]
    band = own - grid.resolution * farthest - footprint.radius < cap
    fields = np.full((bins.count, n), cap)
    turning = np.full((bins.count, n), cap)
    midpoints = np.full((len(middles), bins.count, n), cap) if knights else None
    if band.any():
        pad = extent + 1
        padded = _padded(clearance, pad)
        width = padded.shape[1]
        rows, columns = np.divmod(lattice.cells[band], grid.shape[1])
        anchors = (rows + pad) * width + columns + pad
        flat = padded.ravel()
        fields[:, band] = np.minimum(_offset_fields(flat, anchors, width, states)
                                     - footprint.radius, cap)
        turning[:, band] = np.minimum(_offset_fields(flat, anchors, width, turns)
                                      - footprint.radius, cap)
        for axis, offsets in enumerate(middles):
            midpoints[axis][:, band] = np.minimum(
                _offset_fields(flat, anchors, width, offsets) - footprint.radius, cap)
    # A turn is no better than either of its ends.
    turning = np.minimum(turning, np.minimum(fields, np.roll(fields, -1, axis=0)))
    for array in (fields, turning, band) + ((midpoints,) if knights else ()):
        array.setflags(write=False)
    return FootprintFields(fields, turning, midpoints, float(cap), band)


def pose_clearance(clearance: np.ndarray, grid: GridSpec, poses_W, footprint: Footprint
                   ) -> np.ndarray:
    """(n,) [m] the map clearance of the footprint at world poses (n, 3)
    (x, y, θ): the least of ``clearance`` over the cells nearest the core's
    points (both where a point lies half way), less the radius; cells
    outside the grid read 0."""
    poses = np.asarray(poses_W, dtype=float).reshape(-1, 3)
    return centred_pose_clearance(clearance, grid, np.column_stack(
        [centred(grid, poses[:, :2]), poses[:, 2]]), footprint)


@kernel
def centred_pose_clearance(clearance: np.ndarray, grid: GridSpec, poses_U,
                           footprint: Footprint) -> np.ndarray:
    """:func:`pose_clearance` of poses (n, 3) whose positions are in centred
    cell units (:mod:`fpm_drake.fpm.se2.state_space`): exact for the
    lattice's cell centres and mirrored bit for bit."""
    poses = np.asarray(poses_U, dtype=float).reshape(-1, 3)
    cos, sin = cos_sin(poses[:, 2])
    u = poses[:, None, :2] + rotated(footprint.core, cos, sin) / grid.resolution
    rows_low, rows_high = axis_cells(u[..., 1], grid.shape[0])
    columns_low, columns_high = axis_cells(u[..., 0], grid.shape[1])
    least = _read(clearance, grid, rows_low, columns_low)
    # Points half way between cells (few) read the other nearest cells too.
    tie = (rows_low != rows_high) | (columns_low != columns_high)
    if tie.any():
        for rows, columns in ((rows_low, columns_high), (rows_high, columns_low),
                              (rows_high, columns_high)):
            least[tie] = np.minimum(least[tie], _read(clearance, grid, rows[tie], columns[tie]))
    return least.min(axis=1) - footprint.radius


def _read(clearance: np.ndarray, grid: GridSpec, rows, columns) -> np.ndarray:
    """``clearance`` at cells (rows, columns); 0 outside the grid."""
    inside = (rows >= 0) & (rows < grid.shape[0]) & (columns >= 0) & (columns < grid.shape[1])
    flat = np.where(inside, rows * grid.shape[1] + columns, 0)
    return np.where(inside, clearance.ravel()[flat], 0.0)
