"""Rotational PMFs, the window integral and the ω law (paper §3.4–3.5, eqs. 16–20).

The rotational problem picks a target orientation φ_ori (robot frame, CCW):
the direction the robot's front should turn to. All functions are vectorised
over the direction grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fpm_drake.fpm.backend import kernel
from fpm_drake.fpm.capsule import Capsule, capsule_contour_on_grid
from fpm_drake.fpm.directions import direction_grid, grid_index, wrap_angle
from fpm_drake.fpm.parameters import FpmParams
from fpm_drake.fpm.translational import triangle_pmf

RANGE_UNKNOWN = 0.0
"""Range used for beams that returned NaN, −inf or a negative value: unknown
is never read as free space, it counts as an obstacle touching the robot."""


def sanitize_ranges(ranges, sensing_range: float) -> np.ndarray:
    """The range profile d(ψ) the PMFs use.

    +inf (no return) becomes the sensing range a; NaN, −inf and negative
    values become RANGE_UNKNOWN (0: occupied); everything is capped at a.
    """
    ranges = np.asarray(ranges, dtype=float)
    capped = np.minimum(ranges, sensing_range)  # +inf → a; NaN stays NaN
    if (capped >= 0.0).all():  # the common case: no NaN, nothing negative
        return capped
    return np.where(capped >= 0.0, capped, RANGE_UNKNOWN)


def half_turn(values: np.ndarray) -> np.ndarray:
    """``values(ψ + π)`` on the direction grid (exact roll for even N)."""
    n = values.shape[-1]
    if n % 2 == 0:
        return np.concatenate((values[n // 2:], values[:n // 2]))
    # Odd N: ψ + π falls half-way between two grid directions; interpolate.
    positions = (np.arange(n) + n / 2.0) % n
    return np.interp(positions, np.arange(n + 1), np.append(values, values[0]))


def rotational_obstacle_pmf(directions, capsule: Capsule, ranges, sensing_range: float,
                            alpha: float, front_back_symmetric: bool = True) -> np.ndarray:
    """μ_o^r = clip(μ_e^r − μ_c^r, 0, 1), eqs. (16)–(17).

    ``μ_e^r = d(ψ)/α`` from the range profile and ``μ_c^r(ψ) = l(ψ)/α`` from
    the capsule contour, both along the same robot-frame direction; their
    difference is the normalised clearance between capsule and obstacles.
    With ``front_back_symmetric`` the robot may turn its front *or* back to the
    closest obstacle: ``min(μ_o^r(ψ), μ_o^r(ψ+π))`` (docs/design.md §4.2).
    """
    d = sanitize_ranges(ranges, sensing_range)
    clearance = d - capsule_contour_on_grid(capsule, len(directions))
    mu_obstacle = np.minimum(np.maximum(clearance / alpha, 0.0), 1.0)
    if front_back_symmetric:
        mu_obstacle = np.minimum(mu_obstacle, half_turn(mu_obstacle))
    return mu_obstacle


def desired_heading(p_RG, goal_heading_R: float, goal_heading_radius: float) -> float:
    """Where the front should point when nothing is in the way (robot frame).

    The goal bearing beyond 2·radius, the goal's own heading within radius,
    blended linearly in between (docs/design.md §4.4).
    """
    distance = math.hypot(p_RG[0], p_RG[1])
    bearing = math.atan2(p_RG[1], p_RG[0])
    weight = min(1.0, max(0.0, (2.0 * goal_heading_radius - distance) / goal_heading_radius))
    return float(wrap_angle(bearing + weight * wrap_angle(goal_heading_R - bearing)))


def rotational_goal_pmf(directions, heading: float, eta: float, closeness: float = 1.0
                        ) -> np.ndarray:
    """μ_g^r: the goal triangle of eqs. (12)–(13) turned upside down.

    Because φ_ori is an argmin (eq. 19), the PMF is lowest at the desired
    heading and highest, 1, opposite it. Reading: the height stays 1 at every
    goal distance (with g_a → 0 the rotational PMF would vanish at the goal),
    and the trough is ``g_b = η·closeness`` with ``closeness = min(1, ‖r_rg‖/ε)``
    — the translational g_a of eq. (12). Far from the goal that is eq. (13);
    at the goal the trough reaches 0, so μ_mix^r vanishes at the goal heading
    and obstacles still in range cannot hold the robot off it (measured: a
    column pair 3.5 m behind the goal kept the heading 0.09 rad off with the
    trough fixed at η).
    """
    return triangle_pmf(directions, heading + np.pi, 1.0, eta * closeness)


_ZERO = np.zeros(1)


def window_integral(values: np.ndarray, half_width: float) -> np.ndarray:
    """h(φ) of eq. (19): ∫_{φ−ζ}^{φ+ζ} values(ψ) dψ over the circular grid.

    A rectangle-rule sum over the grid directions within ±ζ (the nearest whole
    number of grid steps), via a cumulative sum: O(N).
    """
    n = values.shape[-1]
    step = 2.0 * np.pi / n
    w = min(int(round(half_width / step)), (n - 1) // 2)
    if w == 0:
        return values * step
    padded = np.concatenate((_ZERO, values[-w:], values, values[:w]))
    cumulative = np.cumsum(padded)  # cumulative[i] = sum of the first i padded values
    return (cumulative[2 * w + 1:] - cumulative[:-2 * w - 1]) * step


def choose_orientation_index(directions, h, previous_target_R: float | None,
                             hysteresis: float) -> int:
    """φ_ori = argmin h (eq. 19) with hysteresis between near-equal candidates.

    Without a previous target, the global minimum wins; exact ties go to the
    smallest rotation |φ|, then to the lowest index. With a previous target
    (expressed in the current robot frame), the local minimum of h whose basin
    holds it (found by descending from it) is kept while ``h`` there is within
    ``hysteresis·(max h − min h)`` of the global minimum: two equally near
    obstacles left and right of a gap, or two shallow minima a few degrees
    apart, then do not make the target flip every step, and the kept target
    follows its own minimum as the robot moves and turns.
    """
    h = np.asarray(h)
    best = int(h.argmin())
    h_min = float(h[best])
    is_tied = h <= h_min + 1e-12 * max(1.0, abs(h_min))
    if np.count_nonzero(is_tied) > 1:
        tied = np.flatnonzero(is_tied)
        best = int(tied[np.argmin(np.abs(np.asarray(directions)[tied]))])
    if previous_target_R is None or not math.isfinite(previous_target_R) or hysteresis <= 0.0:
        return best
    n = h.shape[0]
    kept = descend(h, grid_index(previous_target_R, n))
    if h[kept] <= h_min + hysteresis * (float(h.max()) - h_min):
        return kept
    return best


def descend(values: np.ndarray, index: int) -> int:
    """The local minimum reached from ``index`` by stepping to the lower
    neighbour (circular) until neither neighbour is lower."""
    n = values.shape[0]
    for _ in range(n):
        left, right = (index - 1) % n, (index + 1) % n
        lower = left if values[left] < values[right] else right
        if values[lower] >= values[index]:
            return index
        index = lower
    return index


def refine_minimum(directions, h, index: int) -> float:
    """Sub-grid φ_ori: vertex of the parabola through h at index−1, index, index+1."""
    n = h.shape[0]
    h_left, h_mid, h_right = float(h[(index - 1) % n]), float(h[index]), float(h[(index + 1) % n])
    curvature = h_left - 2.0 * h_mid + h_right
    offset = 0.0
    if curvature > 0.0:
        offset = min(0.5, max(-0.5, 0.5 * (h_left - h_right) / curvature))
    return wrap_angle(float(directions[index]) + offset * 2.0 * np.pi / n)


def omega_command(phi_ori: float, params, control_period: float) -> float:
    """ω from φ_ori: our completion of the truncated eq. (20).

    ``ω = sgn(φ_ori)·f`` with ``f = clip(k_ω·|φ_ori|, ω_min, ω_max)``, further
    limited to ``|φ_ori|/T`` so that one control period T never turns past the
    target (no overshoot, hence no chatter), and 0 within the dead band.
    """
    error = abs(phi_ori)
    if not params.enabled or error <= params.heading_deadband or error == 0.0:
        return 0.0
    speed = min(max(params.omega_gain * error, params.omega_min), params.omega_max)
    speed = min(speed, error / control_period)
    return math.copysign(speed, phi_ori)


@dataclass
class RotationalDecision:
    """One rotational FPM step (robot frame).

    Attributes:
        phi_ori: target orientation φ_ori [rad, CCW]: how far to turn.
        omega: commanded yaw rate [rad/s].
        index: grid index of the chosen minimum of h.
        heading: the desired heading used by μ_g^r [rad, robot frame].
        mu_goal, mu_obstacle, mu_mix, h: μ_g^r, μ_o^r, μ_mix^r (eq. 18) and the
            window integral h (eq. 19) over the grid.
    """

    phi_ori: float
    omega: float
    index: int
    heading: float
    mu_goal: np.ndarray
    mu_obstacle: np.ndarray
    mu_mix: np.ndarray
    h: np.ndarray


@kernel
def rotational_decision(params: FpmParams, ranges, p_RG, goal_heading_R: float,
                        previous_target_R: float | None = None,
                        aligned_heading_R: float | None = None,
                        turning: float = 0.0) -> RotationalDecision:
    """Eqs. (16)–(20): μ_mix^r = μ_g^r·μ_o^r, h, φ_ori = argmin h, ω.

    With ``aligned_heading_R`` (passage alignment, :mod:`fpm_drake.fpm.passage`)
    — and within ``goal_snap_radius`` of the goal, where it is the goal's
    heading — the desired heading of μ_g^r is that heading and μ_o^r is left
    out (grade 1): facing the nearest obstacle must not undo the turn into a
    passage or hold the robot off the goal heading (the safety governor still
    holds a rotation that would sweep into something).

    Args:
        params: the FPM parameters (capsule, grid size N, ``rotational``, and
            from ``translational`` the sensing range a, η and ε; α; the
            control period T for the no-overshoot limit of the ω law).
        ranges: d(ψ) on the grid [m] (see :func:`sanitize_ranges`).
        p_RG: goal position in the robot frame [m].
        goal_heading_R: the goal's heading relative to the robot's [rad].
        previous_target_R: the previous step's target orientation in the
            current robot frame, for the hysteresis (None on the first step).
        aligned_heading_R: the heading passage alignment turns to (robot
            frame), or None.
        turning: the yaw rate commanded at the previous step [rad/s]: a
            target within one grid step of straight behind is turned to the
            way the robot was turning (the sub-grid minimum there wraps from +π
            to −π and back between steps: a robot whose goal heading was 180°
            from its own turned ±1 rad/s alternately, on the spot, for 45 s).
            The command, not the measured rate: after the governor held a
            turn the command is 0 and either way is free again.
    """
    directions = direction_grid(params.num_directions)
    r, t = params.rotational, params.translational
    if math.hypot(p_RG[0], p_RG[1]) <= r.goal_snap_radius:
        aligned_heading_R = goal_heading_R  # at the goal: its heading itself
    if aligned_heading_R is None:
        heading = desired_heading(p_RG, goal_heading_R, r.goal_heading_radius)
        mu_obstacle = rotational_obstacle_pmf(directions, params.capsule, ranges,
                                              t.sensing_range, params.alpha,
                                              r.front_back_symmetric)
    else:
        heading = float(aligned_heading_R)
        mu_obstacle = np.ones(len(directions))
    closeness = min(1.0, math.hypot(p_RG[0], p_RG[1]) / t.epsilon)
    mu_goal = rotational_goal_pmf(directions, heading, t.eta, closeness)
    mu_mix = mu_goal * mu_obstacle  # eq. (18)
    h = window_integral(mu_mix, r.window_half_width)  # eq. (19)
    index = choose_orientation_index(directions, h, previous_target_R, r.hysteresis)
    phi_ori = refine_minimum(directions, h, index)
    if (phi_ori * turning < 0.0
            and abs(phi_ori) > math.pi - 2.0 * math.pi / len(directions)):
        phi_ori -= math.copysign(2.0 * math.pi, phi_ori)
    omega = omega_command(phi_ori, r, params.control_period)
    return RotationalDecision(phi_ori, omega, index, heading, mu_goal, mu_obstacle, mu_mix, h)
