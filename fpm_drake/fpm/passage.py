"""Passage alignment (ours, an extension of the rotational FPM): turn the
capsule *before* a passage that it can take only turned.

Why. The translational PMF (eqs. 4–11) is built for the capsule at its
*current* heading: before a doorway narrower than the capsule's width the
opening lies inside a notch and is never a free direction, while the
rotational PMF (eqs. 16–19) turns the front toward the nearest jamb — the two
rules wait on each other and the robot slides along the wall (docs/design.md
§8.7 has the measurements). Here the rotational half looks at the passage the
way the translational half would see it with the robot's *narrowest* outline
— the capsule turned so that its long axis lies along the direction of
travel, which sweeps a strip of half-width Ca: the translational PMF of a
circle of radius Ca. When the best direction for that outline is a passage
the capsule at its current heading cannot take, the target heading becomes
the orientation nearest the usual desired heading at which the real capsule
*can* move along that direction, found by an exact swept-capsule test. Eqs.
4–15 are untouched: once the robot has turned, the opening is free in its own
translational PMF and it moves through.

Hysteresis: the mode is entered when the capsule at the usual desired
heading cannot take the passage and either its current heading can (it is
kept, not turned back) or the narrow outline's mixed grade beats the current
capsule's best by ``enter_gain`` (the turn is worth it); it keeps one
committed side (the sense of the turn from the usual heading), and it is left
only when the capsule at the usual heading could take the passage again with
``exit_margin`` to spare (the passage is behind it) — not before the robot
has moved ``min_travel`` since the mode began, so that a narrow direction that
wavers between steps does not switch it on and off — or when no heading on
the committed side passes any more. Only obstacles ahead of the capsule's
path count (the region it sweeps over the next ``horizon`` metres), so
obstacles already passed do not hold it, and the shallow notches of far ones
(eq. 8) are left to later steps.

A best direction of the narrow outline more than 90° from the goal's bearing
is a retreat, not a passage on the way: the mode is not entered for it (once
on, the mode ends by the rules above). (In a corner of corridors barely wider
than the capsule no way ahead is straight, and the narrow outline's best
direction became straight back along the corridor the robot came from:
aligning for it held the capsule along that corridor and undid the heading
plan's turn, docs/design.md §8.7.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fpm_drake.fpm.backend import kernel
from fpm_drake.fpm.capsule import narrow_outline, swept_clearance
from fpm_drake.fpm.directions import direction_grid, wrap_angle
from fpm_drake.fpm.parameters import FpmParams
from fpm_drake.fpm.translational import defuzzify, goal_pmf, obstacle_pmf

NARROW_HYSTERESIS = 0.2
"""The narrow outline's best direction keeps to the previous one while its
grade is within this share of the best (:func:`fpm_drake.fpm.translational.defuzzify`)."""


@dataclass
class AlignmentState:
    """What passage alignment remembers between control steps.

    Attributes:
        aligning: the mode is on.
        side: +1 (the target lies counter-clockwise of the usual heading) or
            −1, committed on entry; 0 when not aligning.
        narrow_direction_R: the narrow outline's previous best direction in
            the current robot frame (NaN: none), for its hysteresis.
        travelled: [m] how far the robot has moved since the mode began.
    """

    aligning: bool = False
    side: int = 0
    narrow_direction_R: float = math.nan
    travelled: float = 0.0


@dataclass
class AlignmentDecision:
    """One step of passage alignment.

    Attributes:
        target_R: the heading to turn to (robot frame, rad), or None (the
            usual rotational FPM decides).
        state: the state for the next step.
        narrow_direction: the narrow outline's best direction (robot frame).
        narrow_grade: its mixed grade μ_g·μ_o of the narrow outline.
        clearance_now: the swept clearance along it at the current heading [m]
            (inf where it is not worked out: alignment off, or a retreat).
    """

    target_R: float | None
    state: AlignmentState
    narrow_direction: float
    narrow_grade: float
    clearance_now: float


def _candidate_headings(count: int, direction: float) -> np.ndarray:
    """``count`` headings round the circle, and exactly side-on to the direction
    (the narrowest orientation, which a tight passage may need to the degree)."""
    return np.concatenate([direction_grid(max(count, 36)),
                           wrap_angle(direction + np.array([0.5, -0.5]) * math.pi)])


def leads_toward(direction: float, goal_bearing: float) -> bool:
    """The narrow outline's best direction leads toward the goal: it lies
    within 90° of the goal's bearing (both robot frame)."""
    return abs(wrap_angle(direction - goal_bearing)) <= 0.5 * math.pi


def applies(params: FpmParams) -> bool:
    """Passage alignment is on, the rotation is controlled and the capsule has
    a narrow side (a circle has none)."""
    capsule = params.capsule
    return (params.passage.enabled and params.rotational.enabled
            and capsule.left + capsule.right > 0.0)


@kernel
def align(params: FpmParams, p_RQ, radii, p_RG, usual_heading_R: float, current_best: float,
          state: AlignmentState, mu_goal=None, mu_obstacle_narrow=None) -> AlignmentDecision:
    """One step of passage alignment (module docstring).

    Args:
        params: the FPM parameters (``passage`` for this rule; capsule, d_s,
            the sensing range, ε, η from the others).
        p_RQ, radii: detected obstacles (robot frame, [m]), as for eqs. 4–11.
        p_RG: the goal the FPM heads for, robot frame [m].
        usual_heading_R: the desired heading of the rotational goal PMF
            (robot frame).
        current_best: max μ_mix^t of the capsule at its current heading.
        state: the previous step's :class:`AlignmentState`.
        mu_goal: μ_g^t over the direction grid for ``p_RG`` (eqs. 12–13), if
            the translational decision has it already.
        mu_obstacle_narrow: μ_o^t of the narrow outline for these obstacles,
            likewise (:func:`fpm_drake.fpm.translational.translational_decision`
            with ``with_narrow_outline``).
    """
    passage = params.passage
    t = params.translational
    d_s = t.safety_distance
    capsule = params.capsule
    off = AlignmentDecision(None, AlignmentState(), math.nan, 0.0, math.inf)
    if not applies(params):
        return off  # off, no rotation control, or a circle (it has no narrow side)
    directions = direction_grid(params.num_directions)
    p_RQ = np.asarray(p_RQ, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    in_range = np.hypot(p_RQ[:, 0], p_RQ[:, 1]) < t.sensing_range
    p_RQ, radii = p_RQ[in_range], radii[in_range]
    if mu_goal is None:
        mu_goal = goal_pmf(directions, p_RG, t.epsilon, t.eta)
    if mu_obstacle_narrow is None:
        # Obstacles out of range have no notch (eq. 8): the same PMF as for all.
        mu_obstacle_narrow = obstacle_pmf(directions, narrow_outline(capsule), p_RQ, radii, d_s,
                                          t.sensing_range)
    mu_mix = mu_goal * mu_obstacle_narrow
    previous = state.narrow_direction_R if state.aligning else None
    goal_bearing = math.atan2(p_RG[1], p_RG[0])
    index = defuzzify(directions, mu_mix, goal_bearing, previous, NARROW_HYSTERESIS)
    direction, grade = float(directions[index]), float(mu_mix[index])
    kept = AlignmentState(False, 0, direction)
    if not state.aligning and not leads_toward(direction, goal_bearing):
        # A retreat: no passage to turn for (module docstring).
        return AlignmentDecision(None, kept, direction, grade, math.inf)
    exact = d_s + max(passage.margin, passage.exit_margin) + 0.01  # what the tests compare
    reach = passage.horizon  # the passage at hand: what the robot meets within this
    def clearances(candidates):
        return swept_clearance(capsule, p_RQ, radii, candidates, direction, travel=reach,
                               exact_below=exact)

    # The current heading (0 in the robot frame) and the usual one; while
    # aligning the candidates are almost always needed too: one call.
    if state.aligning:
        headings = _candidate_headings(passage.num_headings, direction)
        if state.side != 0:
            # Only the committed side can be chosen (below): the others are not swept.
            headings = headings[np.sign(wrap_angle(headings - usual_heading_R)) == state.side]
        swept = clearances(np.concatenate([[0.0, usual_heading_R], headings]))
        clearance = swept[2:]
    else:
        swept, clearance = clearances([0.0, usual_heading_R]), None
    now, usual = float(swept[0]), float(swept[1])
    holding = state.aligning and state.travelled < passage.min_travel
    if not holding and usual >= d_s + (passage.exit_margin if state.aligning else 0.0):
        # The usual heading takes the passage (or it is behind): nothing to do.
        return AlignmentDecision(None, kept, direction, grade, now)
    if not state.aligning:
        # Turning for the passage must be worth it; a robot whose heading
        # already fits keeps it (the usual heading would not).
        if now < d_s and grade < current_best + passage.enter_gain:
            return AlignmentDecision(None, kept, direction, grade, now)
        side, needed = 0, d_s
        headings = _candidate_headings(passage.num_headings, direction)
        clearance = clearances(headings)
    else:
        side, needed = state.side, d_s - passage.slack
    offset = wrap_angle(headings - usual_heading_R)
    allowed = clearance >= needed
    if side != 0:
        allowed &= np.sign(offset) == side
    if not allowed.any():
        return AlignmentDecision(None, kept, direction, grade, now)
    # Nearest the usual heading, preferring those that keep the margin beyond
    # d_s, then those that keep d_s (the staying tolerance is for holding the
    # mode, not for choosing the heading).
    for tier in (d_s + passage.margin, d_s, needed):
        pool = allowed & (clearance >= tier)
        if pool.any():
            break
    k = int(np.flatnonzero(pool)[np.argmin(np.abs(offset[pool]))])
    target = float(headings[k])
    if side == 0:
        side = 1 if offset[k] >= 0.0 else -1
    return AlignmentDecision(target, AlignmentState(True, side, direction, state.travelled),
                             direction, grade, now)
