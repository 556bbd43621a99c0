"""The FPM controllers and the wheel kinematics as Drake LeafSystems.

Both controllers are periodic discrete-update systems (sample and hold at the
control period, no direct feedthrough) whose outputs are state output ports.
An initialization event makes the first decision at t = 0, so the held
command is valid from the start. The math is in :mod:`fpm_drake.translational`,
:mod:`fpm_drake.rotational` and :mod:`fpm_drake.kinematics`.

Robot state vectors are ``[x, y, θ, v_x, v_y, ω]`` in the world frame; goals
are ``[x, y, θ]``.
"""

from __future__ import annotations

import math
import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from fpm_drake.directions import direction_grid, wrap_angle
from fpm_drake.kinematics import saturate_twist
from fpm_drake.parameters import FpmParams, OmniWheelParams
from fpm_drake.planar_scene import DetectedObstacles
from fpm_drake.rotational import rotational_decision
from fpm_drake.translational import translational_decision

TRANSLATIONAL_COMMAND = ("v_x", "v_y", "phi_out", "v_out", "direction")
"""Entries of the translational controller's ``command`` output: v_x, v_y
[m/s] and φ_out in the robot frame, v_out [m/s], and the direction of motion
θ + φ_out in the world frame (NaN before the first decision)."""
ROTATIONAL_COMMAND = ("omega", "phi_ori", "target_heading", "desired_heading")
"""Entries of the rotational controller's ``command`` output: ω [rad/s], φ_ori
(robot frame), the target orientation θ + φ_ori in the world frame, and the
desired heading of μ_g^r in the world frame [rad]."""


def goal_in_robot_frame(robot_state, goal) -> tuple[np.ndarray, float]:
    """(p_RG, goal heading relative to the robot) from world-frame vectors:
    p_RG = R_WRᵀ(p_WG − p_WR) (the scalar form of
    :func:`fpm_drake.planar_scene.world_to_robot`)."""
    theta = float(robot_state[2])
    c, s = math.cos(theta), math.sin(theta)
    d_x, d_y = float(goal[0]) - float(robot_state[0]), float(goal[1]) - float(robot_state[1])
    return np.array([c * d_x + s * d_y, c * d_y - s * d_x]), wrap_angle(float(goal[2]) - theta)


class FpmTranslationalController(LeafSystem):
    """Translational FPM (eqs. 4–15) at the control rate.

    Inputs: ``obstacles`` (DetectedObstacles, robot frame), ``robot_state``
    (6), ``goal`` (3). Outputs (held between updates): ``command`` —
    [v_x, v_y, φ_out, v_out, direction] (:data:`TRANSLATIONAL_COMMAND`);
    ``mu_goal``, ``mu_obstacle``, ``mu_mix`` — μ_g^t, μ_o^t, μ_mix^t on the
    direction grid (paper Figs. 7 and 12 for any step).
    """

    def __init__(self, params: FpmParams):
        super().__init__()
        self._params = params
        self.step_durations = []  # wall time of each decision (sensing included) [s]
        n = params.num_directions
        self._directions = direction_grid(n)
        self.obstacles_input = self.DeclareAbstractInputPort(
            "obstacles", AbstractValue.Make(DetectedObstacles(np.zeros((0, 2)), np.zeros(0), 0)))
        self.robot_state_input = self.DeclareVectorInputPort("robot_state", 6)
        self.goal_input = self.DeclareVectorInputPort("goal", 3)
        self._command = self.DeclareDiscreteState([0.0, 0.0, 0.0, 0.0, math.nan])
        # Neutral PMFs (grade 1: nothing blocked) until the first decision.
        self._pmfs = [self.DeclareDiscreteState(np.ones(n)) for _ in range(3)]
        self.DeclarePeriodicDiscreteUpdateEvent(params.control_period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self.command_output = self.DeclareStateOutputPort("command", self._command)
        self.mu_goal_output = self.DeclareStateOutputPort("mu_goal", self._pmfs[0])
        self.mu_obstacle_output = self.DeclareStateOutputPort("mu_obstacle", self._pmfs[1])
        self.mu_mix_output = self.DeclareStateOutputPort("mu_mix", self._pmfs[2])

    @property
    def params(self) -> FpmParams:
        return self._params

    def decide(self, context):
        """The decision for the current inputs (used by the update)."""
        obstacles = self.obstacles_input.Eval(context)
        robot_state = self.robot_state_input.Eval(context)
        p_RG, _ = goal_in_robot_frame(robot_state, self.goal_input.Eval(context))
        previous_W = context.get_discrete_state(self._command).get_value()[4]
        previous_R = (None if math.isnan(previous_W)
                      else wrap_angle(float(previous_W) - float(robot_state[2])))
        return translational_decision(self._directions, self._params.capsule, obstacles.p_RQ,
                                      obstacles.radii, p_RG, self._params.translational,
                                      previous_R)

    def _update(self, context, discrete_state):
        start = time.perf_counter()
        decision = self.decide(context)
        self.step_durations.append(time.perf_counter() - start)
        v_x, v_y = decision.velocity_R
        theta = float(self.robot_state_input.Eval(context)[2])
        discrete_state.get_mutable_vector(self._command).SetFromVector(
            [v_x, v_y, decision.phi_out, decision.v_out, wrap_angle(theta + decision.phi_out)])
        for index, values in zip(self._pmfs, (decision.mu_goal, decision.mu_obstacle,
                                              decision.mu_mix)):
            discrete_state.get_mutable_vector(index).SetFromVector(values)
        return EventStatus.Succeeded()


class FpmRotationalController(LeafSystem):
    """Rotational FPM (eqs. 16–20) at the control rate.

    Inputs: ``ranges`` (N, the range profile d(ψ)), ``robot_state`` (6),
    ``goal`` (3). Outputs (held): ``command`` — [ω, φ_ori, target heading,
    desired heading] (:data:`ROTATIONAL_COMMAND`); ``mu_goal``,
    ``mu_obstacle``, ``mu_mix`` and ``h`` on the grid (paper Fig. 9).

    The previous target heading (world frame) is kept in the state for the
    hysteresis of :func:`fpm_drake.rotational.choose_orientation_index`. With
    rotation disabled (Method I) ω stays 0.
    """

    def __init__(self, params: FpmParams):
        super().__init__()
        self._params = params
        self.step_durations = []  # wall time of each decision [s]
        n = params.num_directions
        self._directions = direction_grid(n)
        self.ranges_input = self.DeclareVectorInputPort("ranges", n)
        self.robot_state_input = self.DeclareVectorInputPort("robot_state", 6)
        self.goal_input = self.DeclareVectorInputPort("goal", 3)
        # [ω, φ_ori, target heading, desired heading]; NaN target: no previous one.
        self._command = self.DeclareDiscreteState([0.0, 0.0, math.nan, 0.0])
        self._pmfs = [self.DeclareDiscreteState(np.ones(n)) for _ in range(4)]
        self.DeclarePeriodicDiscreteUpdateEvent(params.control_period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self.command_output = self.DeclareStateOutputPort("command", self._command)
        self.mu_goal_output = self.DeclareStateOutputPort("mu_goal", self._pmfs[0])
        self.mu_obstacle_output = self.DeclareStateOutputPort("mu_obstacle", self._pmfs[1])
        self.mu_mix_output = self.DeclareStateOutputPort("mu_mix", self._pmfs[2])
        self.h_output = self.DeclareStateOutputPort("h", self._pmfs[3])

    @property
    def params(self) -> FpmParams:
        return self._params

    def decide(self, context):
        p = self._params
        robot_state = self.robot_state_input.Eval(context)
        p_RG, goal_heading_R = goal_in_robot_frame(robot_state, self.goal_input.Eval(context))
        previous_W = context.get_discrete_state(self._command).get_value()[2]
        previous_R = (None if math.isnan(previous_W)
                      else wrap_angle(float(previous_W) - float(robot_state[2])))
        return rotational_decision(
            self._directions, p.capsule, self.ranges_input.Eval(context), p_RG, goal_heading_R,
            p.rotational, p.translational.sensing_range, p.alpha, p.translational.eta,
            p.control_period, previous_R, p.translational.epsilon)

    def _update(self, context, discrete_state):
        start = time.perf_counter()
        decision = self.decide(context)
        self.step_durations.append(time.perf_counter() - start)
        theta = float(self.robot_state_input.Eval(context)[2])
        discrete_state.get_mutable_vector(self._command).SetFromVector(
            [decision.omega, decision.phi_ori, wrap_angle(theta + decision.phi_ori),
             wrap_angle(theta + decision.heading)])
        for index, values in zip(self._pmfs, (decision.mu_goal, decision.mu_obstacle,
                                              decision.mu_mix, decision.h)):
            discrete_state.get_mutable_vector(index).SetFromVector(values)
        return EventStatus.Succeeded()


class OmniWheelInverseKinematics(LeafSystem):
    """Eq. (23) with saturation: the held FPM command → wheel speeds.

    A pure function of its inputs (no state): its output changes exactly when
    the controllers' held commands change, i.e. at the control rate. When a
    wheel would exceed its limit, the whole twist is scaled down (its
    direction is kept, DESIGN.md §5).

    Inputs: ``translational_command`` (the translational controller's
    ``command``: v_x, v_y first), ``rotational_command`` (ω first).
    Outputs: ``wheel_speeds`` (4) [m/s], ``twist`` (3: the saturated
    (v_x, v_y, ω), robot frame), ``saturation_scale`` (1, ≥ 1).
    """

    def __init__(self, wheels: OmniWheelParams):
        super().__init__()
        self._wheels = wheels
        self._last_key, self._last = None, None
        self.translational_input = self.DeclareVectorInputPort("translational_command",
                                                               len(TRANSLATIONAL_COMMAND))
        self.rotational_input = self.DeclareVectorInputPort("rotational_command",
                                                            len(ROTATIONAL_COMMAND))
        self.wheel_speeds_output = self.DeclareVectorOutputPort("wheel_speeds", 4,
                                                                self._calc_wheel_speeds)
        self.twist_output = self.DeclareVectorOutputPort("twist", 3, self._calc_twist)
        self.scale_output = self.DeclareVectorOutputPort("saturation_scale", 1,
                                                         self._calc_scale)

    def saturated(self, context):
        """(twist, wheel speeds, scale) for the current inputs.

        The held commands change only at the control rate, but Drake
        recomputes this output after every plant step; the last result is
        reused while the inputs are unchanged.
        """
        translational = self.translational_input.Eval(context)
        key = (float(translational[0]), float(translational[1]),
               float(self.rotational_input.Eval(context)[0]))
        if key != self._last_key:
            w = self._wheels
            self._last = saturate_twist(np.array(key), w.gradient_angle, w.half_diagonal,
                                        w.max_wheel_speed)
            self._last_key = key
        return self._last

    def _calc_wheel_speeds(self, context, output):
        output.SetFromVector(self.saturated(context)[1])

    def _calc_twist(self, context, output):
        output.SetFromVector(self.saturated(context)[0])

    def _calc_scale(self, context, output):
        output.SetAtIndex(0, float(self.saturated(context)[2]))
