"""Translational PMFs and their defuzzification (paper §3.2–3.3, eqs. 4–15).

All functions are vectorised over the direction grid and over obstacles; all
directions are robot-frame, CCW from the front (rad).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from fpm_drake.fpm.backend import kernel
from fpm_drake.fpm.capsule import (
    Capsule,
    capsule_signed_distance,
    narrow_outline,
    swept_clearance,
)
from fpm_drake.fpm.directions import (
    direction_grid,
    grid_index,
    neighbourhood_indices,
    wrap_angle,
)
from fpm_drake.fpm.parameters import FpmParams

TIE_TOLERANCE = 1e-12
"""Grades within this of the maximum count as tied (see :func:`defuzzify`)."""


def obstacle_blocked_arcs(capsule: Capsule, p_RQ, obstacle_radii, safety_distance: float):
    """The arc of directions each obstacle blocks, eqs. (4)–(7) and (9)–(10).

    For each end-circle centre P ∈ {P_L, P_R}, moving in a direction within
    ``bearing(P→Q_O) ± φ'_P`` brings that circle within D = Ca + r_o + d_s of
    the obstacle centre Q_O (eq. 9), with (eqs. 6–7)

        φ'_P = arcsin(D/‖PQ_O‖)                         if D < ‖PQ_O‖
        φ'_P = π − arcsin((‖PQ_O‖ − d_s)/(D − d_s))     otherwise.

    φ_L and φ_R of eqs. (4)–(5) are the angles between ``bearing(P_O→Q_O)``
    (eq. 10) and ``bearing(P_L→Q_O)``, ``bearing(P_R→Q_O)``; we use them signed.
    The blocked set is the hull of the two intervals, returned relative to
    ``bearing(P_O→Q_O)``.

    Args:
        capsule: the capsule case.
        p_RQ: (n, 2) obstacle centres in the robot frame [m].
        obstacle_radii: (n,) r_o [m] (0 for scan points).
        safety_distance: d_s [m].

    Returns:
        (bearing, low, high): (n,) arrays [rad]; obstacle j blocks the
        directions ψ with ``low_j ≤ wrap(ψ − bearing_j) ≤ high_j``. If
        ``high − low ≥ 2π`` it blocks every direction.
    """
    p_RQ = np.asarray(p_RQ, dtype=float).reshape(-1, 2)
    radii = np.asarray(obstacle_radii, dtype=float).reshape(-1)
    x, y = p_RQ[:, 0], p_RQ[:, 1]
    bearing, low, high = _blocked_arcs((capsule,), x, y, x * x + y * y,
                                       (radii + (capsule.radius + safety_distance))[None],
                                       safety_distance)
    return bearing, low[0], high[0]


def _blocked_arcs(capsules, x, y, r_squared, D, safety_distance: float,
                  travel: float = math.inf):
    """:func:`obstacle_blocked_arcs` on coordinate arrays (the hot path), for
    several capsules at once: ``D`` is (K, n) for K capsules; returns the
    bearings (n,) and the arcs' ends (K, n).

    With a finite ``travel`` L [m] (ours), a direction is blocked only where
    the capsule's segment P_R P_L moving L along it comes within D of the
    obstacle. For an end circle whose tangent point lies beyond the move
    (‖PQ_O‖² > L² + D²) the half-width is that of the circle of radius D
    about the end of the move, arccos((‖PQ_O‖² + L² − D²) / (2 L ‖PQ_O‖)),
    and one farther than L + D blocks nothing; where a notch is cut so, the
    flat front between the end circles adds its own directions
    (:func:`_flat_front_arcs`). An obstacle no move comes near has an empty
    arc (low > high); one within D of the segment keeps eqs. (6)–(7)."""
    # Rows: each capsule's end-circle centres P_L = (0, CL) and P_R = (0, −CR).
    c = np.array([[[capsule.left], [-capsule.right]] for capsule in capsules])
    D = D[:, None, :]
    c_y = c * y
    dot = r_squared - c_y  # (P_O→Q_O)·(P→Q_O)
    dist = np.sqrt(np.maximum(dot - c_y + c * c, 0.0))  # ‖P→Q_O‖
    # Signed angle from bearing(P_O→Q_O) to bearing(P→Q_O): φ_L, φ_R (eqs. 4–5),
    # from the cross product (−c·x) and the dot product; already in (−π, π].
    offset = np.arctan2(-c * x, dot)
    far = D < dist
    # D − d_s = Ca + r_o > 0 (Ca > 0), so the near branch never divides by 0;
    # the far branch only uses dist > D > 0.
    argument = np.where(far, D / np.maximum(dist, D),
                        np.minimum(np.maximum((dist - safety_distance) / (D - safety_distance),
                                              -1.0), 1.0))
    half_width = np.arcsin(argument)
    half_width = np.where(far, half_width, np.pi - half_width)  # eqs. (6)–(7)
    bearing = np.arctan2(y, x)  # eq. (10)
    if math.isinf(travel):
        return bearing, (offset - half_width).min(axis=1), (offset + half_width).max(axis=1)
    # Only the end circles whose tangent point lies beyond the move (few, on a
    # cluttered scan) get the half-width of the circle about the move's end;
    # not where the segment P_R P_L is within D of the obstacle already (its
    # end circles far, eq. 6's notches toward it stand).
    left, right = c[:, 0], -c[:, 1]
    front = y - np.minimum(np.maximum(y, -right), left)  # y beyond the segment's ends
    segment_squared = x * x + front * front
    beyond = far & (dist * dist - D * D > travel * travel) & \
        (segment_squared >= D[:, 0] * D[:, 0])[:, None]
    k, e, j = np.nonzero(beyond)
    if len(j):
        rho, reach, move = dist[k, e, j], D[k, 0, j], travel
        half_width = half_width.copy()
        with np.errstate(divide="ignore"):  # a move of 0 (at the goal): arccos(1)
            half_width[k, e, j] = np.arccos(np.minimum(np.maximum(
                (rho * rho + (move * move - reach * reach)) / (2.0 * move * rho), -1.0), 1.0))
        gone = rho >= move + reach
        if gone.any():
            empty = np.zeros(dist.shape, dtype=bool)
            empty[k[gone], e[gone], j[gone]] = True
            low = np.where(empty, np.inf, offset - half_width).min(axis=1)
            high = np.where(empty, -np.inf, offset + half_width).max(axis=1)
        else:
            low, high = (offset - half_width).min(axis=1), (offset + half_width).max(axis=1)
        # The move cuts these end circles' notches short, and the flat front
        # between them may still come within D (without a cut the hull of the
        # end circles' notches holds the front's).
        rows, cols, front_low, front_high = _flat_front_arcs(
            left, right, D[:, 0], x, y, front, travel, beyond[:, 0] | beyond[:, 1])
        if len(cols):
            flat = rows * low.shape[1] + cols  # low, high: fresh (K, n) arrays
            np.minimum.at(low.reshape(-1), flat, front_low)
            np.maximum.at(high.reshape(-1), flat, front_high)
        return bearing, low, high
    return bearing, (offset - half_width).min(axis=1), (offset + half_width).max(axis=1)


_BELOW_AND_ABOVE = np.array([[-1.0], [1.0]])


def _flat_front_arcs(left, right, D, x, y, front, travel: float, cut):
    """The directions in which moving a capsule's segment P_R P_L by
    ``travel`` L brings it within D of Q_O = (x, y), beyond those of its end
    circles (ours, beside :func:`_blocked_arcs`): ``left``, ``right`` (K, 1)
    are K capsules' C_L, C_R, ``D`` is (K, m) for m obstacles, ``front``
    (K, m) is y beyond the segment's ends (0 between them), and ``cut`` (K, m)
    says where the move cuts an end circle's notch short (elsewhere the hull
    of the end circles' notches holds the front's) and Q_O lies farther than
    D from the segment.

    Such a move brings Q_O (relatively) into the rectangle [−D, D] × [−C_R,
    C_L] between the end circles' disks: the directions are those from the
    rectangle's points within L of Q_O toward Q_O. That set is convex, so its
    extremes seen from Q_O lie at the rectangle's corners or where the circle
    of radius L about Q_O crosses an edge. The corners and the ends y = C_L,
    −C_R lie in the end circles' disks (their directions are the end
    circles'), which leaves the crossings of the sides x = ±D, and there are
    some only where Q_O lies within L of a side. A crossing beyond the span
    is taken at the span's end, a corner: on the nearer side that corner is
    within L of Q_O, on the farther one it may not be, but the way from Q_O
    toward it enters the end circle's disk within L either way, so its
    direction is blocked (the end circle's). The farther side is within L
    only for L > D.

    Returns (rows, cols, low, high): the (capsule, obstacle) pairs that have
    such directions and their arcs relative to bearing(P_O→Q_O)."""
    aside = np.abs(x) - D  # from the nearer side, < 0 between the sides
    rows, cols = np.nonzero((aside * aside + front * front < travel * travel) & cut)
    x, y, D = x[cols], y[cols], D[rows, cols]
    low_y, high_y = -right[rows, 0], left[rows, 0]
    nearer = np.copysign(D, x)
    offsets = []
    for side in (nearer, -nearer) if len(D) and travel > D.min() else (nearer,):
        across = x - side  # Q_O's x from the side
        half_squared = travel * travel - across * across
        crossing_y = np.minimum(np.maximum(
            y + _BELOW_AND_ABOVE * np.sqrt(np.maximum(half_squared, 0.0)), low_y), high_y)
        v_y = y - crossing_y  # from the crossing to Q_O: (across, v_y)
        offset = np.arctan2(x * v_y - y * across, x * across + y * v_y)  # from bearing(P_O→Q_O)
        if side is not nearer:  # only where the circle reaches the farther side
            offset = np.where(half_squared >= 0.0, offset, np.nan)
        offsets.append(offset)
    offset = offsets[0] if len(offsets) == 1 else np.concatenate(offsets)
    return rows, cols, np.fmin.reduce(offset, axis=0), np.fmax.reduce(offset, axis=0)


def obstacle_depth(p_RQ, obstacle_radii, capsule: Capsule, safety_distance: float,
                   sensing_range: float) -> np.ndarray:
    """Depth of each obstacle's notch, eq. (8) (reading, docs/design.md §3.2).

    ``depth = clip((a − ‖r_ro‖)/(a − D), 0, 1)`` for ‖r_ro‖ < a, else 0. If
    D ≥ a, any obstacle in range has full depth.
    """
    p_RQ = np.asarray(p_RQ, dtype=float).reshape(-1, 2)
    D = np.asarray(obstacle_radii, dtype=float).reshape(-1) + (capsule.radius + safety_distance)
    return _depth(np.hypot(p_RQ[:, 0], p_RQ[:, 1]), D, sensing_range)


def _depth(distance, D, sensing_range: float):
    # With a − D ≤ 0 the tiny span makes any obstacle in range fully deep; at
    # or beyond the range, a − ‖r‖ ≤ 0 gives depth 0 (no PMF).
    depth = (sensing_range - distance) / np.maximum(sensing_range - D, 1e-12)
    return np.minimum(np.maximum(depth, 0.0), 1.0)


@functools.lru_cache(maxsize=32)
def _indices(num_directions: int, dtype=np.int64) -> np.ndarray:
    indices = np.arange(num_directions, dtype=dtype)
    indices.setflags(write=False)
    return indices


DENSE_ARC_LIMIT = 7200
"""Up to this many (arc, direction) pairs (20 arcs at N = 360, the measured
crossover), :func:`max_over_arcs` uses a dense mask."""


def max_over_arcs(num_directions: int, starts, lengths, values) -> np.ndarray:
    """For each grid index, the largest value among the circular arcs covering it.

    Arc j covers indices ``starts[j], …, starts[j] + lengths[j] − 1`` (mod N),
    with 0 ≤ starts < N and lengths ≤ N (≤ 0: empty). Uncovered indices get 0.
    With (K, n) arrays, K independent sets of arcs: a (K, N) result.

    A sparse table run backwards: each arc is two (overlapping) blocks of
    length 2^k, written at level k; levels are then pushed down to single
    indices. The cost is O(N log N + n) for n arcs, so the PMF of many
    obstacles costs little more than that of one. The circle is unrolled onto
    2N cells and folded back at the end (the K sets side by side). For few
    arcs a dense (n, N) mask is used instead (same result, lower fixed cost).
    """
    starts = np.asarray(starts, dtype=np.int64)
    lengths = np.asarray(lengths, dtype=np.int64)
    values = np.asarray(values, dtype=float)
    sets = starts.shape[0] if starts.ndim == 2 else None
    if sets is None:
        starts, lengths, values = starts[None], lengths[None], values[None]
    count = starts.shape[1]
    if count * num_directions <= DENSE_ARC_LIMIT:
        # Few arcs: an (n, N) mask is cheaper than the table's fixed cost.
        # With d = k − start ∈ (−N, N), index k is covered iff
        # (k − start) mod N < length, i.e. d < length and (d ≥ 0 or d < length − N).
        dtype = np.int16 if num_directions < 2**14 else np.int64
        d = _indices(num_directions, dtype) - starts.astype(dtype)[..., None]
        length = lengths.astype(dtype)[..., None]
        covered = (d < length) & ((d >= 0) | (d < length - num_directions))
        if count == 0:
            result = np.zeros((starts.shape[0], num_directions))
        else:
            result = np.where(covered, values[..., None], 0.0).max(axis=1)
        return result if sets is not None else result[0]
    # An empty arc (length ≤ 0: a very narrow arc between two grid
    # directions) covers nothing: one cell of value 0.
    empty = lengths < 1
    if empty.any():
        values = np.where(empty, 0.0, values)
        lengths = np.where(empty, 1, lengths)
    levels = np.frexp(lengths)[1] - 1  # floor(log2(length)), exactly
    top = int(levels.max()) + 1
    width = 2 * num_directions
    row_length = width * starts.shape[0]
    table = np.zeros((top, row_length))
    block = 1 << levels
    # Flat indices into the table: ufunc.at is several times faster with one
    # index array than with a (row, column) pair (5 against 32 µs for 656 arcs).
    starts = starts + (width * np.arange(starts.shape[0])[:, None] + row_length * levels)
    flat = table.reshape(-1)
    np.maximum.at(flat, starts, values)
    np.maximum.at(flat, starts + (lengths - block), values)
    for level in range(top - 1, 0, -1):
        half = 1 << (level - 1)
        row, below = table[level], table[level - 1]
        np.maximum(below, row, out=below)
        np.maximum(below[half:], row[:-half], out=below[half:])
    line = table[0].reshape(-1, width)
    result = np.maximum(line[:, :num_directions], line[:, num_directions:])
    return result if sets is not None else result[0]


ARC_EDGE_TOLERANCE = 1e-9
"""Grid directions within this many grid steps of an arc's end count as inside."""


def obstacle_pmf(directions, capsule: Capsule, p_RQ, obstacle_radii, safety_distance: float,
                 sensing_range: float) -> np.ndarray:
    """μ_o^t over the grid: flat-bottomed notches combined by min (eq. 11).

    Each obstacle within the sensing range contributes grade ``1 − depth``
    (eq. 8) inside its blocked arc (eqs. 4–7, closed) and 1 elsewhere.

    Args:
        directions: the grid of :func:`fpm_drake.fpm.directions.direction_grid`.
    """
    return obstacle_pmfs(directions, (capsule,), p_RQ, obstacle_radii, safety_distance,
                         sensing_range)[0]


@kernel
def obstacle_pmfs(directions, capsules, p_RQ, obstacle_radii, safety_distance: float,
                  sensing_range: float, travel: float = math.inf) -> np.ndarray:
    """(K, N): :func:`obstacle_pmf` for each of K capsules (e.g. the robot's
    and its narrow outline, :mod:`fpm_drake.fpm.passage`), from one pass over
    the obstacles — identical to K separate calls. With a finite ``travel``
    [m], each notch is that of a move of that length (:func:`_blocked_arcs`)."""
    num_directions = len(directions)
    p_RQ = np.asarray(p_RQ, dtype=float).reshape(-1, 2)
    if p_RQ.shape[0] == 0:
        return np.ones((len(capsules), num_directions))
    x, y = p_RQ[:, 0], p_RQ[:, 1]
    r_squared = x * x + y * y
    radii = np.asarray(obstacle_radii, dtype=float).reshape(-1)
    D = radii + np.array([[capsule.radius + safety_distance] for capsule in capsules])
    finite = not math.isinf(travel)
    if finite:
        # An obstacle farther from the centre than the move plus D plus the
        # end circles' offset is farther than L + D from both end circles: no
        # notch (the rest of a cluttered scan is left out before any arc).
        offset = max(max(capsule.left, capsule.right) for capsule in capsules)
        distance = np.sqrt(r_squared)
        near = distance <= travel + (D.max(axis=0) + offset)
        if not near.all():
            if not near.any():
                return np.ones((len(capsules), num_directions))
            x, y, r_squared, D = x[near], y[near], r_squared[near], D[:, near]
            distance = distance[near]
    else:
        distance = np.sqrt(r_squared)
    depth = _depth(distance, D, sensing_range)
    bearing, low, high = _blocked_arcs(capsules, x, y, r_squared, D, safety_distance, travel)
    if finite:
        # Obstacles no move of that length comes near: no notch.
        empty = low > high
        if empty.any():
            depth = np.where(empty, 0.0, depth)
            low, high = np.where(empty, 0.0, low), np.where(empty, 0.0, high)
    # Grid direction k is ψ_k = −π + k·step: the arc [bearing + low,
    # bearing + high] covers the indices first … last (mod N).
    scale = num_directions / (2.0 * np.pi)
    first = np.ceil((bearing + low) * scale + (np.pi * scale - ARC_EDGE_TOLERANCE))
    last = np.floor((bearing + high) * scale + (np.pi * scale + ARC_EDGE_TOLERANCE))
    lengths = np.minimum(last - first + 1.0, num_directions).astype(np.int64)
    deepest = max_over_arcs(num_directions, first.astype(np.int64) % num_directions, lengths,
                            depth)
    return 1.0 - deepest


def goal_heights(goal_distance: float, epsilon: float, eta: float) -> tuple[float, float]:
    """(g_a, g_b) of eqs. (12)–(13): g_a = min(1, ‖r_rg‖/ε), g_b = η·g_a."""
    g_a = min(1.0, float(goal_distance) / epsilon)
    return g_a, eta * g_a


def triangle_pmf(directions, peak_direction: float, peak: float, trough: float) -> np.ndarray:
    """A triangle over the circle: ``peak`` at ``peak_direction``, falling
    linearly to ``trough`` at the opposite direction (Fig. 6b)."""
    distance = np.abs(np.asarray(directions, dtype=float) - wrap_angle(peak_direction))
    distance = np.minimum(distance, 2.0 * np.pi - distance)  # |wrap(ψ − peak)|
    return peak - (peak - trough) * distance / np.pi


def goal_pmf(directions, p_RG, epsilon: float, eta: float) -> np.ndarray:
    """μ_g^t, eqs. (12)–(13): triangle toward the goal at ``p_RG`` (robot frame).

    At the goal itself g_a = 0, so the PMF is identically 0 and eq. (15)
    gives v_out = v_min (the robot stops with the default v_min = 0).
    """
    g_x, g_y = float(p_RG[0]), float(p_RG[1])
    g_a, g_b = goal_heights(math.hypot(g_x, g_y), epsilon, eta)
    return triangle_pmf(directions, math.atan2(g_y, g_x), g_a, g_b)


HYSTERESIS_WINDOW = math.radians(15.0)
"""Half-width of the neighbourhood of the previous direction searched for the
hysteresis candidate (see :func:`defuzzify`)."""


def defuzzify(directions, mu_mix, preferred_direction: float,
              previous_direction: float | None = None, hysteresis: float = 0.0) -> int:
    """Index of φ_out = argmax μ_mix (eq. 15) with a deterministic tie-break and
    hysteresis.

    Directions whose grade is within TIE_TOLERANCE of the maximum are tied;
    among them the one closest to ``preferred_direction`` (the goal bearing)
    wins, then the one closest to the front, then the lowest index.

    With a ``previous_direction`` (the last step's φ_out, in the current robot
    frame), the best direction within ±HYSTERESIS_WINDOW of it is kept while its
    grade is at least ``(1 − hysteresis)`` times the maximum: in a symmetric
    situation (a wide robot facing another, the goal straight behind an
    obstacle) the robot commits to one side instead of alternating between
    two equal choices every step.
    """
    mu_mix = np.asarray(mu_mix)
    best = int(np.argmax(mu_mix))
    tied = np.flatnonzero(mu_mix >= mu_mix[best] - TIE_TOLERANCE)
    if tied.size > 1:
        candidates = np.asarray(directions)[tied]
        order = np.lexsort((tied, np.abs(candidates),
                            np.abs(wrap_angle(candidates - preferred_direction))))
        best = int(tied[order[0]])
    if previous_direction is None or not math.isfinite(previous_direction) or hysteresis <= 0:
        return best
    neighbourhood = neighbourhood_indices(previous_direction, mu_mix.shape[0], HYSTERESIS_WINDOW)
    kept = int(neighbourhood[np.argmax(mu_mix[neighbourhood])])
    if mu_mix[kept] >= (1.0 - hysteresis) * mu_mix[best]:
        return kept
    return best


@dataclass
class TranslationalDecision:
    """One translational FPM step (robot frame).

    Attributes:
        phi_out: chosen direction φ_out [rad, CCW from the front].
        v_out: speed ‖v_out‖ of eq. (15) [m/s].
        index: grid index of φ_out.
        mu_goal, mu_obstacle, mu_mix: μ_g^t, μ_o^t, μ_mix^t over the grid.
        mu_obstacle_narrow: μ_o^t of the robot's narrow outline
            (:func:`fpm_drake.fpm.capsule.narrow_outline`, for passage
            alignment) when asked for, else None.
    """

    phi_out: float
    v_out: float
    index: int
    mu_goal: np.ndarray
    mu_obstacle: np.ndarray
    mu_mix: np.ndarray
    mu_obstacle_narrow: np.ndarray | None = None

    @property
    def velocity_R(self) -> np.ndarray:
        """(v_x, v_y) in the robot frame, eqs. (21)–(22) [m/s]."""
        return self.v_out * np.array([np.cos(self.phi_out), np.sin(self.phi_out)])


def notch_travel(translational, p_RG) -> float:
    """The move [m] a notch stands for: ``translational.travel``, at most the
    way to the goal at ``p_RG``; +inf (eq. 6, for ever) with ``travel`` 0."""
    if translational.travel <= 0.0:
        return math.inf
    return min(translational.travel, math.hypot(float(p_RG[0]), float(p_RG[1])))


@kernel
def translational_decision(params: FpmParams, p_RQ, obstacle_radii, p_RG,
                           previous_direction_R: float | None = None,
                           with_narrow_outline: bool = False,
                           for_ever: bool = False) -> TranslationalDecision:
    """Eqs. (4)–(15): μ_mix^t = μ_g^t·μ_o^t, φ_out = argmax, v_out.

    Args:
        params: the FPM parameters (capsule, grid size N, ``translational``).
        p_RQ, obstacle_radii: detected obstacles (robot frame, [m]).
        p_RG: goal position in the robot frame [m].
        previous_direction_R: the previous step's φ_out in the current robot
            frame, for the hysteresis (None on the first step).
        with_narrow_outline: also the narrow outline's μ_o^t (for passage
            alignment; one pass over the obstacles makes both).
        for_ever: every notch is eq. (6)'s, for a move for ever, whatever
            ``translational.travel`` (the controller's, while a mover is in
            sight: :func:`fpm_drake.fpm.tracking.movers_in_sight`).
    """
    directions = direction_grid(params.num_directions)
    t = params.translational
    capsules = ((params.capsule, narrow_outline(params.capsule)) if with_narrow_outline
                else (params.capsule,))
    travel = math.inf if for_ever else notch_travel(t, p_RG)
    pmfs = obstacle_pmfs(directions, capsules, p_RQ, obstacle_radii, t.safety_distance,
                         t.sensing_range, travel)
    mu_obstacle = pmfs[0]
    mu_narrow = pmfs[1] if with_narrow_outline else None
    mu_goal = goal_pmf(directions, p_RG, t.epsilon, t.eta)
    mu_mix = mu_goal * mu_obstacle  # eq. (14)
    bearing = math.atan2(p_RG[1], p_RG[0])
    approach = final_approach(params, p_RQ, obstacle_radii, p_RG)
    if approach is not None:
        index = grid_index(bearing, params.num_directions)
        return TranslationalDecision(bearing, approach, index, mu_goal, mu_obstacle, mu_mix,
                                     mu_narrow)
    index = defuzzify(directions, mu_mix, bearing, previous_direction_R, t.hysteresis)
    v_out = float(mu_mix[index]) * (t.v_max - t.v_min) + t.v_min  # eq. (15)
    recede = recede_direction(params, p_RQ, obstacle_radii, p_RG, mu_obstacle)
    if recede is not None:
        index = grid_index(recede, params.num_directions)
        v_out = t.recede_speed
    return TranslationalDecision(float(directions[index]), v_out, index, mu_goal, mu_obstacle,
                                 mu_mix, mu_narrow)


RECEDE_DIRECTIONS = 72
"""Directions tried by :func:`recede_direction` (every 5°)."""
RECEDE_TOLERANCE = 0.005
"""[m] directions within this of the most clearance count as equal."""


def recede_direction(params: FpmParams, p_RQ, obstacle_radii, p_RG,
                     mu_obstacle) -> float | None:
    """Recede (ours): the direction out of a place the notches leave no way
    out of, or None.

    Where the capsule stands nearer than d_s to an obstacle and μ_o^t is 0
    in every direction — close to a dense run of returns eq. (7) leaves each
    return only the directions straight away from it, and a wall's returns
    together leave none: the FPM has no move at all — this
    is the direction in which a move of d_s (at least Ca) leaves the capsule
    the most clearance (exact distances to the segment P_R P_L), among those
    within RECEDE_TOLERANCE of that the one nearest the goal's bearing. None
    where no move gains 2·RECEDE_TOLERANCE, within ``goal_snap_radius`` of
    the goal (at it, the final approach and the goal's slow-down decide), or
    with ``recede_speed`` 0 (the paper). Non-finite obstacles are left out.
    """
    t = params.translational
    if (t.recede_speed <= 0.0
            or math.hypot(p_RG[0], p_RG[1]) <= params.rotational.goal_snap_radius):
        return None
    if mu_obstacle.any():
        return None
    p = np.asarray(p_RQ, dtype=float).reshape(-1, 2)
    radii = np.asarray(obstacle_radii, dtype=float).reshape(-1)
    known = np.isfinite(p).all(axis=1) & np.isfinite(radii)
    p, radii = p[known], radii[known]
    if len(p) == 0:
        return None
    capsule = params.capsule
    now = float(np.min(capsule_signed_distance(capsule, p) - radii))
    if now >= t.safety_distance:
        return None
    psi = direction_grid(RECEDE_DIRECTIONS)
    step = max(t.safety_distance, capsule.radius)
    moves = step * np.column_stack([np.cos(psi), np.sin(psi)])
    after = np.min(capsule_signed_distance(capsule, p[None] - moves[:, None]) - radii, axis=1)
    best = float(after.max())
    # A real gain (a move along a wall gains only rounding): every direction
    # in the pool gains at least RECEDE_TOLERANCE.
    if best < now + 2.0 * RECEDE_TOLERANCE:
        return None
    pool = np.flatnonzero(after >= best - RECEDE_TOLERANCE)
    bearing = math.atan2(p_RG[1], p_RG[0])
    return float(psi[pool[np.argmin(np.abs(wrap_angle(psi[pool] - bearing)))]])


def final_approach(params: FpmParams, p_RQ, obstacle_radii, p_RG) -> float | None:
    """The final approach (ours): v_out toward the goal, or None.

    Within ``translational.approach_radius`` of the goal, if the capsule can
    move straight to it keeping d_s — or at least the clearance it keeps
    already, or the clearance it has standing at the goal, which a goal set
    near a wall chooses — (:func:`fpm_drake.fpm.capsule.swept_clearance` over
    the goal's distance; the last only toward the obstacles the capsule at the
    goal is nearer than d_s to), the robot heads straight for the goal at
    :func:`approach_speed`. The notches of eqs. (4)–(11) stay as they are
    elsewhere; here they would hold the robot off a goal in a room, where
    every direction has a wall within the sensing range and the goal triangle,
    shallow so near the goal, loses to them.
    """
    t = params.translational
    distance = math.hypot(p_RG[0], p_RG[1])
    if distance > t.approach_radius or distance == 0.0:
        return None
    bearing = math.atan2(p_RG[1], p_RG[0])
    p_RQ = np.asarray(p_RQ, dtype=float).reshape(-1, 2)
    radii = np.asarray(obstacle_radii, dtype=float).reshape(-1)
    exact = t.safety_distance + 0.01
    now = float(swept_clearance(params.capsule, p_RQ, radii, [0.0], bearing, travel=0.0,
                                exact_below=exact)[0])
    moving = float(swept_clearance(params.capsule, p_RQ, radii, [0.0], bearing,
                                   travel=distance, exact_below=exact)[0])
    if moving < min(t.safety_distance, now) - 1e-9:
        # A goal placed nearer than d_s to something (a wall's end, a room's
        # corner) is the user's choice of how close to come to *that*: the
        # approach may come as near those obstacles as the capsule standing at
        # the goal (not touching), and keeps d_s (or what it keeps already)
        # from everything else.
        at_goal = capsule_signed_distance(params.capsule, p_RQ - np.asarray(p_RG)[:2]) - radii
        by_goal = at_goal < t.safety_distance
        if not by_goal.any():
            return None
        there = float(at_goal.min())  # the least is among by_goal
        if not there > 0.0:
            return None
        rest = float(swept_clearance(params.capsule, p_RQ[~by_goal], radii[~by_goal], [0.0],
                                     bearing, travel=distance, exact_below=exact)[0])
        near = float(swept_clearance(params.capsule, p_RQ[by_goal], radii[by_goal], [0.0],
                                     bearing, travel=distance, exact_below=exact)[0])
        if (rest < min(t.safety_distance, now) - 1e-9
                or near < min(t.safety_distance, now, there) - 1e-9):
            return None
    return approach_speed(t, distance, params.control_period)


def approach_speed(t, distance: float, control_period: float) -> float:
    """[m/s] the final approach's speed ``distance`` [m] from the goal: eq.
    (15)'s for the goal's own grade g_a (eq. 12), or, with an
    ``approach_deceleration`` a, the braking speed √(2·a·distance) (at most
    v_max, and at most the distance in one ``control_period``: the last step
    ends at the goal instead of about it) where that is faster: the robot
    still stops at the goal, but does not creep toward it."""
    g_a, _ = goal_heights(distance, t.epsilon, t.eta)
    speed = g_a * (t.v_max - t.v_min) + t.v_min
    if t.approach_deceleration > 0.0:
        braking = min(t.v_max, math.sqrt(2.0 * t.approach_deceleration * distance),
                      distance / control_period)
        speed = max(speed, braking)
    return speed
