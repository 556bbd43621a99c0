"""Following a planned path: the path as a polyline with its arc length, and
the carrot point the FPM heads for."""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

from fpm_drake.fpm.backend import kernel
from fpm_drake.fpm.planner.grid import GridSpec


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


@kernel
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
        heading_x, heading_y = map(float, line.segment[m])
    return Carrot(target, math.atan2(heading_y, heading_x), remaining, k)
