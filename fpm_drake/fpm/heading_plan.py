"""Heading plan along the path (ours): the headings at which the capsule can
follow the planned path, and the least-turning way through them.

Why. Passage alignment (:mod:`fpm_drake.fpm.passage`) turns the capsule for a
*straight* passage seen in the scan. A corner of two corridors barely wider
than the capsule is no straight passage: the body must turn *with* its
position, and the turn must start before the corner (a 1.6 m T corner:
docs/design.md §8.10). The path guidance knows the corner from its map. Here,
for each point of the path ahead (every PLAN_STEP or grid cell) and each of
HEADING_BINS headings, the clearance of the capsule standing there is read
from the map's distance transform (the least along the segment P_R P_L, less
Ca); a heading keeps d_s when that clearance is at least d_s less half a
cell's diagonal (the planner's own slack for the grid, so that every path
point keeps it for the narrowest outline). A dynamic programme over path
points × headings (a Viterbi recursion, backwards from the end of the plan)
gives each (point, heading) its least cost to go: the turning [rad] plus
NARROW_WEIGHT per metre of path at little clearance (graded linearly from
d_s + COMFORT_MARGIN down to the least that keeps d_s), where from one point
to the next the robot
may turn in place through headings that keep d_s there, then move on at the
new heading; the plan ends before the first point at which no heading keeps
d_s on the map. At each control step the robot follows that policy from where
it is and its current heading for LEAD metres; the heading reached there is
its target — where the map constrains the heading at all within the window
ahead, and only then — and the headings it could turn to from where it is
and still go on are *admissible*: passage alignment, exact but blind to what
follows a straight passage, keeps its own target where that is admissible
(:class:`fpm_drake.controllers.FpmController`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fpm_drake.fpm.capsule import Capsule
from fpm_drake.fpm.directions import wrap_angle
from fpm_drake.fpm.values import SharedArrays

HEADING_BINS = 72
"""Headings over the circle (every 5°)."""
COMFORT_MARGIN = 0.2
"""[m] beyond d_s a heading's clearance costs nothing."""
NARROW_WEIGHT = 1.0
"""Cost per metre of path at the least clearance (linear up to COMFORT_MARGIN
beyond d_s), against 1 per radian turned."""
LEAD = 0.4
"""[m] how far along the path the policy is followed for the target heading:
the turn starts this much before the place that needs it."""
PLAN_LENGTH = 8.0
"""[m] the stretch of the path planned (the path is replanned every second
or so; the map beyond is what the sensor saw from afar)."""
PLAN_STEP = 0.1
"""[m] the least path length between two points of the plan (a grid cell's
length if larger)."""
SAMPLE_SPACING = 0.05
"""[m] the segment P_R P_L is sampled at least this far apart (on a finer
grid, every cell or so: the distance transform changes by at most the
spacing between samples)."""
HEADING_TOLERANCE = 2
"""Bins: the robot's heading may lie this far off the nearest heading that
keeps d_s (the map's resolution) and still be followed from there."""
REJOIN_BINS = 9
"""Bins (45°): a robot whose heading is further off the plan than
HEADING_TOLERANCE, but at most this, is advised the nearest heading that can
go on (:func:`planned_heading`); further off, the plan gives no advice."""


def plans_headings(params) -> bool:
    """A heading plan can help (:class:`fpm_drake.fpm.parameters.FpmParams`):
    the rotation is controlled and the capsule has a narrow side (a circle has
    none). Independent of passage alignment (``passage.enabled``)."""
    return params.rotational.enabled and params.capsule.left + params.capsule.right > 0.0


@dataclass(frozen=True)
class HeadingPlan(SharedArrays):
    """The headings along a path and their cost to go.

    Attributes:
        step: [m] the path length between two points of the plan (point 0 is
            the path's start).
        headings: (m,) the heading bins [rad], world frame.
        feasible: (n, m) the capsule keeps d_s at point i with heading j.
        run: (n, m) per point, the label of the arc of feasible headings each
            bin lies in (−1 where not feasible); the robot turns in place only
            within one arc.
        position: (n, m) a bin's place along its arc (in bins), for the
            turning between two bins of one arc.
        full: (n,) every heading keeps d_s at the point (one arc, the circle).
        cost_to_go: (n, m) the least cost from (i, j) to the plan's end.
        next_bin: (n, m) the policy: the heading bin to turn to at point i
            from bin j before moving on to point i + 1 (−1 at the last point,
            and where nothing can go on).
    """

    step: float
    headings: np.ndarray
    feasible: np.ndarray
    run: np.ndarray
    position: np.ndarray
    full: np.ndarray
    cost_to_go: np.ndarray
    next_bin: np.ndarray


def capsule_clearance_on_map(clearance: np.ndarray, grid, points_W, headings_W,
                             capsule: Capsule) -> np.ndarray:
    """(n, m) [m]: for the robot centre at each of ``points_W`` (n, 2) with each
    of ``headings_W`` (m,), the map's clearance of the capsule — the least
    distance transform (:func:`fpm_drake.fpm.planner.clearance_map`) over the
    segment P_R P_L, sampled every half cell or SAMPLE_SPACING if more, less
    Ca."""
    points = np.asarray(points_W, dtype=float).reshape(-1, 2)
    headings = np.asarray(headings_W, dtype=float).reshape(-1)
    length = capsule.left + capsule.right
    spacing = max(0.5 * grid.resolution, SAMPLE_SPACING)
    count = max(2, int(math.ceil(length / spacing)) + 1)
    along = np.linspace(-capsule.right, capsule.left, count)
    # Along the robot's +y axis (toward P_L) for each heading; x and y apart.
    along = along[None, None, :]
    x = points[:, 0, None, None] + along * -np.sin(headings)[None, :, None]
    y = points[:, 1, None, None] + along * np.cos(headings)[None, :, None]
    return grid.sample_xy(clearance, x, y, outside=0.0).min(axis=-1) - capsule.radius


def _feasible_arcs(feasible: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(run, position, full) of a (n, m) mask over the circle: per row, the
    label of the arc of consecutive feasible bins each bin lies in (−1 where
    not feasible; an arc may wrap round from the last bin to the first), the
    bin's place along its arc, and whether the row is feasible all round."""
    n, m = feasible.shape
    full = feasible.all(axis=1)
    # Start each row at a bin that is not feasible: then no arc wraps round.
    shift = np.where(full, 0, np.argmin(feasible, axis=1))
    index = (np.arange(m)[None, :] + shift[:, None]) % m
    rows = np.arange(n)[:, None]
    rolled = feasible[rows, index]
    starts = rolled & ~np.concatenate([np.zeros((n, 1), bool), rolled[:, :-1]], axis=1)
    labels = np.where(rolled, np.cumsum(starts, axis=1) - 1, -1)
    labels[full] = 0
    run = np.empty_like(labels)
    position = np.empty((n, m))
    run[rows, index] = labels
    position[rows, index] = np.broadcast_to(np.arange(m, dtype=float), (n, m))
    return run, position, full


def _turning(run: np.ndarray, position: np.ndarray, full: np.ndarray) -> np.ndarray:
    """(n, m, m) [bins]: at each point, the turning in place from each bin to
    each other through feasible headings only (+inf where it cannot: another
    arc, or a heading that does not keep d_s)."""
    m = run.shape[1]
    along = np.abs(position[:, :, None] - position[:, None, :])
    same = (run[:, :, None] == run[:, None, :]) & (run[:, :, None] >= 0)
    turning = np.where(same, along, np.inf)
    if full.any():
        d = np.abs(np.arange(m)[:, None] - np.arange(m)[None, :]).astype(float)
        turning[full] = np.minimum(d, m - d)
    return turning


def _no_plan(step: float, headings: np.ndarray) -> HeadingPlan:
    """A plan of no points (:func:`planned_heading` gives no advice)."""
    empty = np.zeros((0, len(headings)))
    return HeadingPlan(step, headings, empty.astype(bool), empty.astype(int), empty,
                       np.zeros(0, bool), empty, empty.astype(int))


def plan_headings(path, clearance: np.ndarray, grid, capsule: Capsule,
                  safety_distance: float) -> HeadingPlan:
    """The :class:`HeadingPlan` of a path (:class:`fpm_drake.fpm.planner.Polyline`)
    on the map ``clearance`` of ``grid`` (module docstring)."""
    step = max(grid.resolution, PLAN_STEP)
    length = min(path.total_length, PLAN_LENGTH)
    s = np.arange(0.0, length + 0.5 * step, step)
    points, _ = path.at(s)
    headings = wrap_angle(np.arange(HEADING_BINS) * (2.0 * math.pi / HEADING_BINS) - math.pi)
    capsule_clearance = capsule_clearance_on_map(clearance, grid, points, headings, capsule)
    slack = 0.5 * math.sqrt(2.0) * grid.resolution
    needed = safety_distance - slack
    feasible = capsule_clearance >= needed
    # The plan ends before the first point where no heading keeps d_s on the
    # map (it says nothing fits there: what follows is passage alignment's and
    # the FPM's); otherwise every point before it would have no way on.
    stops = np.flatnonzero(~feasible.any(axis=1))
    if len(stops):
        s, capsule_clearance, feasible = (s[:stops[0]], capsule_clearance[:stops[0]],
                                          feasible[:stops[0]])
    if len(s) < 2:
        return _no_plan(step, headings)
    narrowness = np.clip((safety_distance + COMFORT_MARGIN - capsule_clearance)
                         / (COMFORT_MARGIN + slack), 0.0, 1.0)
    node = np.where(feasible, NARROW_WEIGHT * step * narrowness, np.inf)
    run, position, full = _feasible_arcs(feasible)
    # Along a corridor most points have the same feasible headings: the
    # turning between them is worked out once per distinct set.
    # (Rows packed to bytes: np.unique over rows of bools is ten times slower.)
    packed = np.packbits(feasible, axis=1)
    keys = np.ascontiguousarray(packed).view(np.dtype((np.void, packed.shape[1]))).ravel()
    _, first, which = np.unique(keys, return_index=True, return_inverse=True)
    turning = (_turning(run[first], position[first], full[first])
               * (2.0 * math.pi / HEADING_BINS))
    cost_to_go = np.empty_like(node)
    next_bin = np.full(node.shape, -1)
    cost_to_go[-1] = node[-1]
    bins = np.arange(HEADING_BINS)
    for i in range(len(s) - 2, -1, -1):
        # Turn in place at point i to a heading that keeps d_s at point i + 1.
        options = turning[which[i]] + cost_to_go[i + 1][None, :]
        best = options.argmin(axis=1)
        least = options[bins, best]
        cost_to_go[i] = node[i] + least
        next_bin[i] = np.where(np.isfinite(least), best, -1)
    for array in (headings, feasible, run, position, full, cost_to_go, next_bin):
        array.setflags(write=False)
    return HeadingPlan(step, headings, feasible, run, position, full, cost_to_go, next_bin)


@dataclass(frozen=True)
class HeadingAdvice:
    """What the heading plan says at the robot's place on the path.

    Attributes:
        heading: [rad, world] the heading to turn to (the policy followed for
            the lead).
        admissible: (m,) the heading bins (:func:`heading_bin`) the robot can
            turn to from its own here, through headings that keep d_s, and go
            on from along the path.
    """

    heading: float
    admissible: np.ndarray


def heading_bin(angle: float, bins: int = HEADING_BINS) -> int:
    """The index of the heading bin nearest ``angle`` [rad] (bin 0 is −π)."""
    return int(round((float(angle) + math.pi) * bins / (2.0 * math.pi))) % bins


def planned_heading(plan: HeadingPlan, s_here: float, theta: float, window: float,
                    lead: float = LEAD) -> HeadingAdvice | None:
    """The plan's advice for the robot at path length ``s_here`` with heading
    ``theta``: the heading the policy turns it to over ``lead`` metres, and
    the headings admissible now — or None where the map leaves the heading
    free over the next ``window`` metres (every heading keeps d_s there),
    where the robot's heading is more than REJOIN_BINS off any that can go
    on, or past the plan. Between HEADING_TOLERANCE and REJOIN_BINS off, the
    advice is the nearest heading that can go on (back onto the plan)."""
    n, m = plan.feasible.shape
    i = int(round(s_here / plan.step))
    if i >= n - 1:
        return None
    ahead = min(n, i + 1 + int(math.ceil(window / plan.step)))
    if plan.full[i:ahead].all():
        return None
    # (Scalar Python over the few bins near the heading: a numpy call costs
    # more than this whole search.)
    nearest, row, j, least = heading_bin(theta, m), plan.cost_to_go[i], -1, math.inf
    for offset in range(-HEADING_TOLERANCE, HEADING_TOLERANCE + 1):
        cost = float(row[(nearest + offset) % m]) + abs(offset) * (2.0 * math.pi / m)
        if cost < least:
            j, least = (nearest + offset) % m, cost
    rejoin = j < 0
    if rejoin:
        # Off the plan (nearer something than the map allows at this heading,
        # e.g. at a replan from inside a corner): turned back to the nearest
        # heading that can go on, if within REJOIN_BINS; no advice would leave
        # the turn to the usual rotational FPM, which swung a capsule round a
        # 1.4 m corridor's corner broadside into it.
        finite = np.flatnonzero(np.isfinite(row))
        if len(finite) == 0:
            return None
        off = np.abs((finite - nearest + m // 2) % m - m // 2)
        # The nearest (of two as near, the lower bin: the cheaper to go on was
        # tried, docs/design.md §8.8).
        k = int(np.argmin(off))
        if off[k] > REJOIN_BINS:
            return None
        j = int(finite[k])
    admissible = np.isfinite(row) & (plan.full[i] | (plan.run[i] == plan.run[i, j]))
    if rejoin:
        return HeadingAdvice(float(plan.headings[j]), admissible)
    for k in range(i, min(n - 1, i + int(round(lead / plan.step)))):
        j = int(plan.next_bin[k, j])
        if j < 0:
            return None
    return HeadingAdvice(float(plan.headings[j]), admissible)
