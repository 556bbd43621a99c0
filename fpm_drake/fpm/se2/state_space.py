"""The discretised SE(2) state space of the pose planner: grid cells × heading
bins, the omnidirectional motion model and its costs, state ↔ index maps and
a lower bound of the cost between two states.

A state is a cell of the occupancy grid (:class:`fpm_drake.fpm.planner.GridSpec`)
and one of ``K`` heading bins. Bin ``k`` is the heading ``(k − K/2)·2π/K``
wrapped to (−π, π] — bin 0 is π and bin K/2 is 0, the convention of
:func:`fpm_drake.fpm.heading_plan.heading_bin` — written as an integer times a
constant, so that the mirror of bin ``k`` (y → −y) is bin ``(K − k) mod K``
bit for bit.

The base is omnidirectional. Its moves on the lattice are steps at a fixed
heading — the eight grid steps and, if asked for, the eight knight steps
(translation in sixteen directions) — and a turn in place by one bin;
turning while moving is the same cost as a staircase of the two (costs
add), and the path smoothing of :mod:`.search` merges them into a turn along
the way. A step costs its length, a turn
``turn_weight · reach · Δθ`` (the distance the footprint's farthest point
travels), both times the mean clearance factor of the two states it joins
(:func:`fpm_drake.fpm.se2.search.clearance_factor`).

Within a search, the states of a window of ``n`` cells (the corridor) are
numbered densely: state ``k·n + c`` is bin ``k`` at the window's cell ``c``.

Positions inside the planner are *centred cell units*: (x, y) relative to the
grid's centre, divided by the resolution. A mirror about the grid's centre
line negates them exactly, which keeps the planner's decisions mirrored bit
for bit (:func:`axis_cells`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fpm_drake.fpm.planner import GridSpec

GRID_STEPS = ((0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1))
"""The eight grid steps (rows, columns) at a fixed heading."""
KNIGHT_STEPS = ((1, 2), (2, 1), (2, -1), (1, -2), (-1, -2), (-2, -1), (-2, 1), (-1, 2))
"""The eight knight steps (rows, columns): directions of 26.6° and 63.4°
to the axes, which the grid steps cannot follow through a passage one cell
wide (a narrow gap in a wall at 30°)."""
KNIGHT_AXES = KNIGHT_STEPS[:4]
"""The knight steps toward +rows: each knight edge joins a cell to one of
these away (its middle is checked there, :mod:`.validity`)."""


def cos_sin(angles) -> tuple[np.ndarray, np.ndarray]:
    """(cos, sin) of ``angles`` [rad], exactly even and odd in floating
    point: the mirror of an angle gets the same cosine and the negated sine,
    bit for bit, and 0 is exact at multiples of π/2."""
    angles = np.asarray(angles, dtype=float)
    magnitude = np.abs(angles)
    cos, sin = np.cos(magnitude), np.sin(magnitude)
    sin = np.where(angles < 0.0, -sin, sin)
    # At multiples of π/2 one of them is 0 exactly (sin π is 1.2e-16 in
    # floating point, which would make bin π differ from its own mirror).
    cos = np.where(np.abs(cos) < 1e-12, 0.0, cos)
    sin = np.where(np.abs(sin) < 1e-12, 0.0, sin)
    return cos, sin


@dataclass(frozen=True)
class HeadingBins:
    """``count`` heading bins over the circle (an even number)."""

    count: int

    def __post_init__(self):
        if isinstance(self.count, bool) or not isinstance(self.count, (int, np.integer)) \
                or self.count < 4 or self.count % 2:
            raise ValueError(f"heading bins must be an even integer >= 4; got {self.count!r}")

    @property
    def step(self) -> float:
        """[rad] the angle between two neighbouring bins."""
        return 2.0 * math.pi / self.count

    def signed(self, k) -> np.ndarray:
        """The bins' signed indices in (−K/2, K/2] (bin k is signed(k)·step)."""
        s = np.asarray(k) - self.count // 2
        return np.where(s <= -(self.count // 2), s + self.count, s)

    def angles(self) -> np.ndarray:
        """(K,) [rad] each bin's heading, in (−π, π]."""
        return self.signed(np.arange(self.count)) * self.step

    def nearest(self, angle) -> np.ndarray:
        """The bin(s) nearest ``angle`` [rad]; of two as near, both: (2,)
        integers (equal unless the angle lies half way), so that a mirrored
        angle gets the mirrored bins."""
        x = float(angle) / self.step
        low, high = math.floor(x + 0.5), math.ceil(x - 0.5)
        return np.array(sorted({(low + self.count // 2) % self.count,
                                (high + self.count // 2) % self.count}))

    def mirror(self, k):
        """The bin of the mirrored heading (y → −y)."""
        return (-np.asarray(k)) % self.count

    def distance(self, a, b):
        """Bins between ``a`` and ``b`` round the shorter way."""
        d = np.abs(np.asarray(a) - np.asarray(b)) % self.count
        return np.minimum(d, self.count - d)


@dataclass(frozen=True)
class MotionModel:
    """The lattice's moves and their base costs.

    Attributes:
        turn_weight: a turn costs this times the distance the footprint's
            farthest point travels (its reach times the angle) [m/m].
        knight_steps: the knight steps besides the grid steps.
    """

    turn_weight: float = 1.0
    knight_steps: bool = True

    @property
    def steps(self) -> tuple:
        """The steps (rows, columns): GRID_STEPS, then KNIGHT_STEPS if used."""
        return GRID_STEPS + (KNIGHT_STEPS if self.knight_steps else ())

    def step_lengths(self, resolution: float) -> np.ndarray:
        """[m] the length of each of :attr:`steps`."""
        return np.array([resolution * math.hypot(di, dj) for di, dj in self.steps])

    def turn_cost(self, bins: HeadingBins, reach: float) -> float:
        """[m] the base cost of a turn by one bin for a footprint of ``reach``."""
        return self.turn_weight * reach * bins.step


def grid_centre(grid: GridSpec) -> tuple[float, float]:
    """(x, y) [m] the centre of the grid's cell centres."""
    return (grid.origin[0] + 0.5 * (grid.shape[1] - 1) * grid.resolution,
            grid.origin[1] + 0.5 * (grid.shape[0] - 1) * grid.resolution)


def centred(grid: GridSpec, points_W) -> np.ndarray:
    """World points (…, 2) [m] in centred cell units (module docstring)."""
    cx, cy = grid_centre(grid)
    points = np.asarray(points_W, dtype=float)
    return np.stack([(points[..., 0] - cx) / grid.resolution,
                     (points[..., 1] - cy) / grid.resolution], axis=-1)


def world(grid: GridSpec, points_U) -> np.ndarray:
    """Centred cell units (…, 2) back to world points [m]."""
    cx, cy = grid_centre(grid)
    points = np.asarray(points_U, dtype=float)
    return np.stack([cx + points[..., 0] * grid.resolution,
                     cy + points[..., 1] * grid.resolution], axis=-1)


def cell_coordinates(grid: GridSpec, rows, columns) -> np.ndarray:
    """(…, 2) the centred cell units (x, y) of cells (rows, columns)."""
    return np.stack([np.asarray(columns) - 0.5 * (grid.shape[1] - 1),
                     np.asarray(rows) - 0.5 * (grid.shape[0] - 1)], axis=-1)


def axis_cells(u, count: int) -> tuple[np.ndarray, np.ndarray]:
    """The two nearest cell indices (lower, upper) along an axis of ``count``
    cells for coordinates ``u`` in centred cell units; equal unless ``u``
    lies exactly half way between two cell centres, where both are nearest
    (rounding to one of them would break the mirror symmetry: the planner
    takes the worse of the two)."""
    u = np.asarray(u, dtype=float)
    half = 0.5 * (count - 1)
    if count % 2:  # cell centres at integers
        low, high = np.ceil(u - 0.5), np.floor(u + 0.5)
    else:  # at half-integers
        low, high = np.floor(u) + 0.5, np.ceil(u) - 0.5
        low, high = np.minimum(low, high), np.maximum(low, high)
    return (low + half).astype(np.int64), (high + half).astype(np.int64)


@dataclass(frozen=True)
class Lattice:
    """The states of a window of grid cells: ``cells`` (n,) flat indices
    (row-major, ascending) × the heading bins; state ``k·n + c``.

    Attributes:
        grid: the occupancy grid.
        bins: the heading bins.
        cells: (n,) the window's cells.
        local: (grid.size,) each grid cell's index in ``cells`` (−1 outside).
    """

    grid: GridSpec
    bins: HeadingBins
    cells: np.ndarray
    local: np.ndarray

    @staticmethod
    def of(grid: GridSpec, bins: HeadingBins, mask: np.ndarray) -> Lattice:
        """The lattice of the cells where ``mask`` (grid-shaped) is True."""
        cells = np.flatnonzero(mask).astype(np.int64)
        local = np.full(grid.size, -1, dtype=np.int64)
        local[cells] = np.arange(len(cells))
        return Lattice(grid, bins, cells, local)

    @property
    def size(self) -> int:
        """The number of states (cells × bins)."""
        return len(self.cells) * self.bins.count

    def state(self, k, c):
        """The state of bin ``k`` at window cell ``c``."""
        return np.asarray(k) * len(self.cells) + np.asarray(c)

    def split(self, s) -> tuple[np.ndarray, np.ndarray]:
        """(bin, window cell) of states ``s``."""
        return np.divmod(np.asarray(s), len(self.cells))

    def rows_columns(self, c) -> tuple[np.ndarray, np.ndarray]:
        """(rows, columns) of window cells ``c``."""
        return np.divmod(self.cells[np.asarray(c)], self.grid.shape[1])

    def neighbours(self, steps) -> np.ndarray:
        """(len(steps), n) the window cell each step (rows, columns) away from
        each (−1 outside)."""
        rows, columns = np.divmod(self.cells, self.grid.shape[1])
        table = np.full((len(steps), len(self.cells)), -1, dtype=np.int64)
        for m, (di, dj) in enumerate(steps):
            i, j = rows + di, columns + dj
            inside = (i >= 0) & (i < self.grid.shape[0]) & (j >= 0) & (j < self.grid.shape[1])
            table[m, inside] = self.local[i[inside] * self.grid.shape[1] + j[inside]]
        return table
