"""The FPM decision: translation (eqs. 4–15), passage alignment (ours) and
rotation (eqs. 16–20), from robot-frame observations.

:func:`decide` composes :mod:`fpm_drake.fpm.translational`,
:mod:`fpm_drake.fpm.passage` and :mod:`fpm_drake.fpm.rotational`; the robot's
whole step (:func:`fpm_drake.fpm.step.control_step`: the held state, movers,
the governor, eq. 23) makes the same decision through the same functions, and
:func:`fpm_drake.fpm.step.decide_in_scene` runs that step in a planar scene.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fpm_drake.fpm import backend
from fpm_drake.fpm.directions import ccw_to_paper_cw
from fpm_drake.fpm.parameters import FpmParams
from fpm_drake.fpm.passage import AlignmentDecision, AlignmentState, align, applies
from fpm_drake.fpm.planar_scene import (
    DetectedObstacles,
)
from fpm_drake.fpm.rotational import RotationalDecision, desired_heading, rotational_decision
from fpm_drake.fpm.translational import TranslationalDecision, translational_decision
from fpm_drake.fpm.validation import ParameterError


@dataclass
class FpmDecision:
    """The outcome of one FPM decision, in the robot frame; ``memory``, where
    it was made by the robot's step, the step's
    :class:`~fpm_drake.fpm.step.ControllerMemory` (its commands after the
    governor and eq. 23)."""

    translational: TranslationalDecision
    rotational: RotationalDecision
    alignment: AlignmentDecision
    memory: object = None

    @property
    def twist_R(self) -> np.ndarray:
        """(v_x, v_y, ω) in the robot frame, before wheel saturation."""
        v = self.translational.velocity_R
        return np.array([v[0], v[1], self.rotational.omega])

    def summary(self) -> dict:
        """JSON-ready numbers (angles in rad; the paper's clockwise convention
        for φ_out is ``phi_out_paper_cw = −phi_out``)."""
        t, r = self.translational, self.rotational
        return {
            "phi_out": t.phi_out,
            "phi_out_paper_cw": float(ccw_to_paper_cw(t.phi_out)),
            "v_out": t.v_out,
            "phi_ori": r.phi_ori,
            "phi_ori_paper_cw": float(ccw_to_paper_cw(r.phi_ori)),
            "omega": r.omega,
            "v_x": float(self.twist_R[0]),
            "v_y": float(self.twist_R[1]),
            **({} if self.memory is None else {
                "command_twist": [float(v) for v in self.memory.twist],
                "wheel_speeds": [float(v) for v in self.memory.wheel_speeds],
                "translational_status": int(self.memory.translational_safety[0]),
                "rotational_status": int(self.memory.rotational_safety[0])}),
        }


def decide(params: FpmParams, obstacles: DetectedObstacles, ranges, p_RG, goal_heading_R: float,
           previous_target_R: float | None = None,
           previous_direction_R: float | None = None,
           alignment_state: AlignmentState | None = None) -> FpmDecision:
    """One FPM decision from robot-frame observations: translation (eqs.
    4–15), passage alignment (ours, :mod:`fpm_drake.fpm.passage`), rotation
    (eqs. 16–20).

    Args:
        params: the parameters (capsule, grid size, translational, rotational,
            passage).
        obstacles: detected obstacle circles and scan points (robot frame).
        ranges: the range profile d(ψ) on the direction grid [m].
        p_RG: goal position in the robot frame [m].
        goal_heading_R: goal heading minus robot heading [rad].
        previous_target_R: previous target orientation, current robot frame.
        previous_direction_R: previous φ_out, current robot frame.
        alignment_state: passage alignment's state from the previous step
            (None: a fresh one).
    """
    if not (math.isfinite(p_RG[0]) and math.isfinite(p_RG[1]) and math.isfinite(goal_heading_R)):
        raise ParameterError(f"p_RG and goal_heading_R must be finite (got {p_RG!r}, "
                             f"{goal_heading_R!r})")
    backend.note_fallback()
    translational = translational_decision(params, obstacles.p_RQ, obstacles.radii, p_RG,
                                           previous_direction_R, applies(params))
    alignment = passage_alignment(params, obstacles, p_RG, goal_heading_R, translational,
                                  alignment_state or AlignmentState())
    rotational = rotational_decision(params, ranges, p_RG, goal_heading_R, previous_target_R,
                                     alignment.target_R)
    return FpmDecision(translational, rotational, alignment)


def passage_alignment(params: FpmParams, obstacles: DetectedObstacles, p_RG,
                      goal_heading_R: float, translational: TranslationalDecision,
                      state: AlignmentState) -> AlignmentDecision:
    """Passage alignment for this step: :func:`fpm_drake.fpm.passage.align`
    with the usual desired heading and the capsule's own best translational
    grade."""
    usual = desired_heading(p_RG, goal_heading_R, params.rotational.goal_heading_radius)
    return align(params, obstacles.p_RQ, obstacles.radii, p_RG, usual,
                 float(translational.mu_mix.max()), state, translational.mu_goal,
                 translational.mu_obstacle_narrow)
