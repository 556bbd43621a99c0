"""The capsule case of paper §2 (eqs. 1–3) and its fit to a robot footprint.

The capsule is two circles of radius ``Ca`` centred at ``p_RL = (0, CL)`` (left)
and ``p_RR = (0, −CR)`` (right) in the robot frame R, joined by their two
tangent lines. Equivalently it is the set of points within ``Ca`` of the
segment ``p_RR p_RL``. ``CL ≠ CR`` describes an asymmetric body (an arm held
out to one side, paper Fig. 1).

This module does not use ``from __future__ import annotations``: Drake's
YAML loader reads the dataclasses' field types at run time.
"""


import functools
import math
from dataclasses import dataclass

import numpy as np

from fpm_drake.fpm.backend import kernel
from fpm_drake.fpm.directions import ccw_to_paper_contour_angle, direction_grid
from fpm_drake.fpm.validation import bounded, check_fields, require_finite, require_range
from fpm_drake.fpm.vectors import norm, squared_norm


@dataclass
class Capsule:
    """Capsule case parameters (paper §2, Fig. 2; defaults from §4)."""

    # Ca [m]: radius of both end circles, also the capsule's half-depth (its
    # extent to the front and to the back).
    radius: float = bounded(0.3, low=0.0, low_inclusive=False)
    # CL [m]: distance from the robot centre P_O to the left circle's centre P_L.
    left: float = bounded(0.3, low=0.0)
    # CR [m]: distance from P_O to the right circle's centre P_R.
    right: float = bounded(0.3, low=0.0)

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "capsule") -> None:
        check_fields(self, prefix)

    @property
    def p_RL(self) -> np.ndarray:
        """Centre P_L of the left end circle in the robot frame [m]."""
        return np.array([0.0, self.left])

    @property
    def p_RR(self) -> np.ndarray:
        """Centre P_R of the right end circle in the robot frame [m]."""
        return np.array([0.0, -self.right])

    @property
    def reach(self) -> float:
        """[m] the farthest the capsule extends from the robot centre:
        Ca + max(CL, CR)."""
        return self.radius + max(self.left, self.right)

    @property
    def area(self) -> float:
        return 2.0 * self.radius * (self.left + self.right) + math.pi * self.radius**2

    @staticmethod
    def circle(radius: float) -> "Capsule":
        """A circular case (CL = CR = 0), e.g. Method I's circle of 0.6 m."""
        return Capsule(radius=radius, left=0.0, right=0.0)


@functools.lru_cache(maxsize=16)
def _circle(radius: float) -> Capsule:
    return Capsule.circle(radius)


def narrow_outline(capsule: Capsule) -> Capsule:
    """The robot's narrowest outline (:mod:`fpm_drake.fpm.passage`): the
    capsule turned so that its long axis lies along the direction of travel
    sweeps a strip of half-width Ca, which is what the circle of radius Ca
    sweeps. Shared, not to be modified."""
    return _circle(float(capsule.radius))


def capsule_contour_paper(capsule: Capsule, phi):
    """``l(φ)`` of eqs. (1)–(3): distance from P_O to the capsule boundary [m].

    ``φ`` is measured clockwise from the robot's back, in [0, 2π) (eq. 1). The
    regions are φ1 = atan(CL/Ca), φ2 = π − φ1, φ3 = π + atan(CR/Ca),
    φ4 = 2π − atan(CR/Ca): the back tangent on [0, φ1) ∪ [φ4, 2π) (the OCR text
    drops the last interval), the left circle on [φ1, φ2), the front tangent on
    [φ2, φ3) and the right circle on [φ3, φ4).

    On the circles, eq. (3) is evaluated in the algebraically identical form
    ``sqrt(X² + Y²) = C|sin φ| + sqrt(Ca² − C² cos² φ)`` (using
    1 + tan²(π/2 − φ) = 1/sin² φ), which stays finite at φ = 0 and φ = π where
    tan(π/2 − φ) is unbounded (that happens for CL = 0 or CR = 0, e.g. a circle).
    """
    phi = np.mod(np.asarray(phi, dtype=float), 2.0 * np.pi)
    ca, cl, cr = capsule.radius, capsule.left, capsule.right
    phi1 = math.atan2(cl, ca)
    phi2 = math.pi - phi1
    phi3 = math.pi + math.atan2(cr, ca)
    phi4 = 2.0 * math.pi - math.atan2(cr, ca)

    cos_phi = np.cos(phi)
    abs_sin_phi = np.abs(np.sin(phi))
    on_left = (phi >= phi1) & (phi < phi2)
    on_right = (phi >= phi3) & (phi < phi4)
    on_circle = on_left | on_right
    centre_offset = np.where(on_left, cl, cr)
    circle_part = centre_offset * abs_sin_phi + np.sqrt(
        np.maximum(ca**2 - (centre_offset * cos_phi) ** 2, 0.0)
    )
    # Tangent lines: Ca/cos φ at the back, −Ca/cos φ at the front (eq. 1). On
    # those intervals |cos φ| ≥ Ca/sqrt(Ca² + C²) > 0, so the division is safe;
    # the guard only keeps numpy quiet for the circle entries it discards.
    tangent_part = ca / np.maximum(np.abs(cos_phi), 1e-300)
    result = np.where(on_circle, circle_part, tangent_part)
    if result.ndim == 0:
        return float(result)
    return result


def capsule_contour(capsule: Capsule, psi):
    """``l`` along robot-frame directions ``psi`` (rad, CCW from the front) [m].

    This is eq. (1) with the single conversion φ = π − ψ (see
    :func:`fpm_drake.fpm.directions.ccw_to_paper_contour_angle`).
    """
    return capsule_contour_paper(capsule, ccw_to_paper_contour_angle(psi))


@functools.lru_cache(maxsize=64)
def _contour_on_grid(radius: float, left: float, right: float, num_directions: int):
    contour = capsule_contour(Capsule(radius, left, right), direction_grid(num_directions))
    contour.setflags(write=False)
    return contour


def capsule_contour_on_grid(capsule: Capsule, num_directions: int) -> np.ndarray:
    """``l`` on :func:`fpm_drake.fpm.directions.direction_grid` (cached, read-only)."""
    return _contour_on_grid(capsule.radius, capsule.left, capsule.right, num_directions)


def capsule_signed_distance(capsule: Capsule, p_RQ) -> np.ndarray:
    """Signed distance from points ``p_RQ`` (…×2, robot frame) to the capsule [m].

    Negative inside. This is the distance to the segment P_R P_L minus Ca.
    """
    p_RQ = np.asarray(p_RQ, dtype=float)
    y_on_segment = np.minimum(np.maximum(p_RQ[..., 1], -capsule.right), capsule.left)
    return norm(p_RQ[..., 0], p_RQ[..., 1] - y_on_segment) - capsule.radius


def _centre_offsets_for_radius(footprint: np.ndarray, inner_radius) -> tuple:
    """Smallest CL, CR for which circles of ``inner_radius`` cover ``footprint``.

    A vertex (x, y) with |x| ≤ r lies inside the capsule iff
    −CR − sqrt(r² − x²) ≤ y ≤ CL + sqrt(r² − x²).
    """
    r = np.asarray(inner_radius, dtype=float)[..., None]
    reach = np.sqrt(np.maximum(r**2 - footprint[:, 0] ** 2, 0.0))
    left = np.maximum(np.max(footprint[:, 1] - reach, axis=-1), 0.0)
    right = np.maximum(np.max(-footprint[:, 1] - reach, axis=-1), 0.0)
    return left, right


def fit_capsule(footprint_xy, radius: float | None = None, margin: float = 0.0) -> Capsule:
    """Fits (Ca, CL, CR) so that the footprint polygon lies within the capsule.

    The paper chooses the capsule "in a way that wide-robot shape falls within
    the capsule case" (§2.2). The capsule is convex, so covering the polygon's
    vertices covers the polygon.

    Args:
        footprint_xy: (M, 2) vertices of the footprint in the robot frame [m]
            (x front, y left), e.g. the chassis corners and anything that sticks
            out. The hull of several shapes may be passed as all their vertices.
        radius: Ca to use [m]. If None, the radius is chosen to minimise the
            capsule's area (searched over [max|x| + margin, that + the lateral
            extent]). The chosen radius must be ≥ max |x| + margin.
        margin: clearance added all round the footprint [m], ≥ 0.

    Returns:
        The fitted Capsule; CL and CR are the smallest values that contain the
        footprint inflated by ``margin``.
    """
    footprint = np.asarray(footprint_xy, dtype=float)
    if footprint.ndim != 2 or footprint.shape[1] != 2 or footprint.shape[0] < 1:
        raise ValueError(
            f"footprint_xy must be an (M, 2) array of vertices with M >= 1; got shape "
            f"{footprint.shape}"
        )
    require_finite("footprint_xy", footprint)
    require_range("margin", margin, low=0.0)
    min_inner_radius = float(np.max(np.abs(footprint[:, 0])))
    if radius is not None:
        require_range("radius", radius, low=min_inner_radius + margin, low_inclusive=True)
        require_range("radius", radius, low=0.0, low_inclusive=False)
        left, right = _centre_offsets_for_radius(footprint, radius - margin)
        return Capsule(radius=float(radius), left=float(left), right=float(right))

    lateral_extent = float(np.max(np.abs(footprint[:, 1])))
    # A positive radius even for a footprint on the lateral axis (all x = 0).
    smallest = max(min_inner_radius, 1e-9 if margin == 0.0 else 0.0)
    lo = smallest
    hi = smallest + max(lateral_extent, 1e-6)
    for _ in range(3):  # coarse grid, then two refinements around the best
        candidates = np.linspace(lo, hi, 201)
        left, right = _centre_offsets_for_radius(footprint, candidates)
        outer = candidates + margin
        area = 2.0 * outer * (left + right) + np.pi * outer**2
        best = int(np.argmin(area))
        step = candidates[1] - candidates[0]
        lo, hi = max(smallest, candidates[best] - step), candidates[best] + step
    inner = float(candidates[best])
    left, right = _centre_offsets_for_radius(footprint, inner)
    return Capsule(radius=inner + margin, left=float(left), right=float(right))


def capsule_contains(capsule: Capsule, footprint_xy, tolerance: float = 1e-9) -> bool:
    """True if every footprint vertex lies inside the capsule (within tolerance)."""
    return bool(np.all(capsule_signed_distance(capsule, footprint_xy) <= tolerance))


def capsule_outline(capsule: Capsule, num_points: int = 180) -> np.ndarray:
    """(num_points, 2) points of the capsule boundary in the robot frame (eq. 1)."""
    psi = direction_grid(max(num_points, 36))
    length = capsule_contour(capsule, psi)
    return np.column_stack([length * np.cos(psi), length * np.sin(psi)])


@kernel
def swept_clearance(capsule: Capsule, p_RQ, radii, headings_R, direction_R: float,
                    travel: float = math.inf, exact_below: float = math.inf) -> np.ndarray:
    """The clearance between obstacles and the capsule moving straight along
    ``direction_R`` from where it stands, for each hypothetical heading
    (robot frame, rad), over a distance ``travel`` [m] (for ever by default).

    (K,) [m]: the smallest, over the obstacles (centres ``p_RQ``, radii), of
    the distance from an obstacle's surface to the region the capsule sweeps:
    the segment P_R P_L swept along the direction — a half-strip, or a
    parallelogram for a finite travel — grown by Ca. +inf without obstacles.
    Obstacles behind the segment count only through their distance to it.

    Clearances above ``exact_below`` [m] may be reported as +inf: obstacles
    that cannot come that close to the swept region at any heading are left
    out first (a bounding-box test), which is what makes the many scan points
    of walls cheap.
    """
    headings = np.asarray(headings_R, dtype=float).reshape(-1)
    p = np.asarray(p_RQ, dtype=float).reshape(-1, 2)
    r = np.asarray(radii, dtype=float).reshape(-1)
    u_x, u_y = math.cos(direction_R), math.sin(direction_R)
    # Travel coordinates: a along the direction, b to its left.
    a_q = p[:, 0] * u_x + p[:, 1] * u_y
    b_q = -p[:, 0] * u_y + p[:, 1] * u_x
    if math.isfinite(exact_below):
        reach = capsule.reach + exact_below + r
        near = (np.abs(b_q) < reach) & (a_q > -reach) & (a_q < travel + reach)
        a_q, b_q, r = a_q[near], b_q[near], r[near]
    result = np.full(headings.shape[0], np.inf)
    if len(a_q) == 0:
        return result
    if math.isinf(travel):
        # A half-strip: the same as a parallelogram whose far end is farther
        # from every obstacle than the start segment (which passes through the
        # robot's centre, within |a| + |b| of each).
        travel = 2.0 * float(np.max(np.abs(a_q)) + np.max(np.abs(b_q))) + capsule.reach + 1.0
    # The capsule's lateral axis (0, 1) at each heading θ, in travel
    # coordinates: (sin(ψ − θ), cos(ψ − θ)) for the direction ψ.
    ey_a, ey_b = np.sin(direction_R - headings), np.cos(direction_R - headings)
    a_l, b_l = capsule.left * ey_a, capsule.left * ey_b
    a_r, b_r = -capsule.right * ey_a, -capsule.right * ey_b
    b_low, b_high = np.minimum(b_l, b_r), np.maximum(b_l, b_r)
    # The (heading, obstacle) pairs to measure: with ``exact_below``, only the
    # obstacles inside the bounding box of the region swept at that heading,
    # grown by Ca + exact_below + r (the others are farther than exact_below).
    if math.isfinite(exact_below):
        grow = capsule.radius + exact_below
        a_low = np.minimum(a_l, a_r) - grow
        a_high = np.maximum(a_l, a_r) + (travel + grow)
        heading, j = np.nonzero((a_q > a_low[:, None] - r) & (a_q < a_high[:, None] + r)
                                & (b_q > (b_low - grow)[:, None] - r)
                                & (b_q < (b_high + grow)[:, None] + r))
    else:
        heading = np.repeat(np.arange(headings.shape[0]), len(a_q))
        j = np.tile(np.arange(len(a_q)), headings.shape[0])
    if len(j) == 0:
        return np.where(np.isnan(headings), np.nan, result)
    a_q, b_q, r = a_q[j], b_q[j], r[j]
    a_l, b_l, a_r, b_r = a_l[heading], b_l[heading], a_r[heading], b_r[heading]
    b_low, b_high = b_low[heading], b_high[heading]
    # The swept region's boundary: the segment P_R P_L where it starts and
    # where it stops (one projection for both), and the two sides swept by
    # its ends (parallel to the direction).
    d_a, d_b = a_l - a_r, b_l - b_r
    length2 = np.maximum(d_a * d_a + d_b * d_b, 1e-18)
    along = ((a_q - a_r) * d_a + (b_q - b_r) * d_b) / length2
    s_start = np.minimum(np.maximum(along, 0.0), 1.0)
    s_end = np.minimum(np.maximum(along - travel * d_a / length2, 0.0), 1.0)
    distance = np.sqrt(np.minimum(
        np.minimum(squared_norm(a_q - (a_r + s_start * d_a), b_q - (b_r + s_start * d_b)),
                   squared_norm(a_q - (a_r + travel + s_end * d_a), b_q - (b_r + s_end * d_b))),
        np.minimum(squared_norm(a_q - np.minimum(np.maximum(a_q, a_r), a_r + travel), b_q - b_r),
                   squared_norm(a_q - np.minimum(np.maximum(a_q, a_l), a_l + travel), b_q - b_l))))
    # Inside the swept region: between the sides, ahead of the segment and
    # behind its final position.
    span = np.where(np.abs(d_b) > 1e-12, d_b, 1e-12)
    a_segment = a_r + (b_q - b_r) / span * d_a
    inside = (b_q >= b_low) & (b_q <= b_high) & (a_q >= a_segment) & (a_q <= a_segment + travel)
    with np.errstate(invalid="ignore"):  # NaN headings: NaN distances
        np.minimum.at(result, heading, np.where(inside, 0.0, distance) - capsule.radius - r)
    # A NaN heading sweeps nothing known: NaN, as every distance to it is.
    return np.where(np.isnan(headings), np.nan, result)
