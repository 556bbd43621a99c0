"""The FPM controllers and the wheel kinematics as Drake LeafSystems.

Both controllers are periodic discrete-update systems (sample and hold at the
control period, no direct feedthrough) whose outputs are state output ports.
An initialization event makes the first decision at t = 0, so the held
command is valid from the start. The math is in :mod:`fpm_drake.fpm.translational`,
:mod:`fpm_drake.fpm.rotational` and :mod:`fpm_drake.fpm.kinematics`.

Robot state vectors are ``[x, y, θ, v_x, v_y, ω]`` in the world frame; goals
are ``[x, y, θ]``.
"""

from __future__ import annotations

import math
import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from fpm_drake.fpm.directions import direction_grid, wrap_angle
from fpm_drake.fpm.kinematics import motor_response, saturate_twist
from fpm_drake.fpm.parameters import FpmParams, OmniWheelParams
from fpm_drake.fpm.planar_scene import DetectedObstacles, RangeScan
from fpm_drake.fpm.rotational import rotational_decision
from fpm_drake.fpm.safety import (
    OK,
    ROTATION_HELD,
    STOPPED_INVALID_INPUT,
    rotation_allowed,
    sensor_fault,
    translation_scale,
)
from fpm_drake.fpm.translational import translational_decision

TRANSLATIONAL_COMMAND = ("v_x", "v_y", "phi_out", "v_out", "direction")
"""Entries of the translational controller's ``command`` output: v_x, v_y
[m/s] and φ_out in the robot frame, v_out [m/s], and the direction of motion
θ + φ_out in the world frame (NaN before the first decision)."""
SAFETY_STATUS = ("status", "scale")
"""Entries of the controllers' ``safety`` output: the governor's status code
(:data:`fpm_drake.fpm.safety.STATUS_NAMES`) and the factor applied to the command."""
ROTATIONAL_COMMAND = ("omega", "phi_ori", "target_heading", "desired_heading")
"""Entries of the rotational controller's ``command`` output: ω [rad/s], φ_ori
(robot frame), the target orientation θ + φ_ori in the world frame, and the
desired heading of μ_g^r in the world frame [rad]."""


def goal_reached(robot_state, goal, position_tolerance: float, heading_tolerance: float,
                 controls_heading: bool = True) -> bool:
    """Within the position tolerance of the goal and, if the heading is
    controlled (not Method I), within the heading tolerance too."""
    distance = math.hypot(goal[0] - robot_state[0], goal[1] - robot_state[1])
    heading_error = abs(wrap_angle(float(goal[2]) - float(robot_state[2])))
    return distance <= position_tolerance and (not controls_heading
                                               or heading_error <= heading_tolerance)


class GoalSequencer(LeafSystem):
    """A patrol: the goal, then each waypoint in turn, round and round.

    At the control rate, when the robot has reached the current waypoint
    (:func:`goal_reached`) the next one becomes the goal.

    Input: ``robot_state`` (6). Outputs: ``goal`` (3) and ``waypoints_reached``
    (1, the count so far).
    """

    def __init__(self, waypoints, position_tolerance: float, heading_tolerance: float,
                 controls_heading: bool, control_period: float):
        super().__init__()
        self._waypoints = np.asarray(waypoints, dtype=float).reshape(-1, 3)
        self._tolerances = (position_tolerance, heading_tolerance, controls_heading)
        self.robot_state_input = self.DeclareVectorInputPort("robot_state", 6)
        self._state = self.DeclareDiscreteState(2)  # [index, count]
        self.DeclarePeriodicDiscreteUpdateEvent(control_period, 0.0, self._update)
        self.goal_output = self.DeclareVectorOutputPort("goal", 3, self._calc_goal,
                                                        {self.xd_ticket()})
        self.count_output = self.DeclareVectorOutputPort(
            "waypoints_reached", 1, lambda c, o: o.SetAtIndex(
                0, c.get_discrete_state(self._state).get_value()[1]), {self.xd_ticket()})

    def _update(self, context, discrete_state):
        index, count = context.get_discrete_state(self._state).get_value()
        goal = self._waypoints[int(index)]
        if goal_reached(self.robot_state_input.Eval(context), goal, *self._tolerances):
            discrete_state.get_mutable_vector(self._state).SetFromVector(
                [(index + 1) % len(self._waypoints), count + 1])
        return EventStatus.Succeeded()

    def _calc_goal(self, context, output):
        index = int(context.get_discrete_state(self._state).get_value()[0])
        output.SetFromVector(self._waypoints[index])


def _declare_scan_input(system, num_beams: int):
    return system.DeclareAbstractInputPort(
        "range_scan", AbstractValue.Make(RangeScan(np.zeros(num_beams),
                                                   np.zeros(num_beams, dtype=bool))))


def goal_in_robot_frame(robot_state, goal) -> tuple[np.ndarray, float]:
    """(p_RG, goal heading relative to the robot) from world-frame vectors:
    p_RG = R_WRᵀ(p_WG − p_WR) (the scalar form of
    :func:`fpm_drake.fpm.planar_scene.world_to_robot`)."""
    theta = float(robot_state[2])
    c, s = math.cos(theta), math.sin(theta)
    d_x, d_y = float(goal[0]) - float(robot_state[0]), float(goal[1]) - float(robot_state[1])
    return np.array([c * d_x + s * d_y, c * d_y - s * d_x]), wrap_angle(float(goal[2]) - theta)


class _FpmController(LeafSystem):
    """What both FPM controllers share: the inputs ``range_scan``,
    ``robot_state`` and ``goal``; a held ``command``, a held ``safety``
    status and held PMFs on the direction grid (grade 1 — nothing blocked —
    until the first decision), all as state output ports; a periodic update
    at the control rate and an initialization event that decides at t = 0."""

    def __init__(self, params: FpmParams, initial_command, pmf_names):
        super().__init__()
        self._params = params
        self.step_durations = []  # wall time of each decision [s]
        n = params.num_directions
        self._directions = direction_grid(n)
        self.scan_input = _declare_scan_input(self, n)
        self.robot_state_input = self.DeclareVectorInputPort("robot_state", 6)
        self.goal_input = self.DeclareVectorInputPort("goal", 3)
        self._command = self.DeclareDiscreteState(initial_command)
        self._safety = self.DeclareDiscreteState([float(OK), 1.0])  # SAFETY_STATUS
        self._pmfs = [self.DeclareDiscreteState(np.ones(n)) for _ in pmf_names]
        self.DeclarePeriodicDiscreteUpdateEvent(params.control_period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self.command_output = self.DeclareStateOutputPort("command", self._command)
        for name, index in zip(pmf_names, self._pmfs):
            setattr(self, f"{name}_output", self.DeclareStateOutputPort(name, index))
        self.safety_output = self.DeclareStateOutputPort("safety", self._safety)

    @property
    def params(self) -> FpmParams:
        return self._params

    def _previous_in_robot_frame(self, context, index: int, robot_state) -> float | None:
        """The previous step's world-frame angle ``command[index]`` in the current
        robot frame, or None before the first decision (for the hysteresis)."""
        previous_W = context.get_discrete_state(self._command).get_value()[index]
        return None if math.isnan(previous_W) else wrap_angle(
            float(previous_W) - float(robot_state[2]))

    def _inputs_invalid(self, context, discrete_state) -> bool:
        """With a NaN or infinite pose or goal nothing can be decided: hold the
        robot (zero command, status STOPPED_INVALID_INPUT) and return True."""
        if np.all(np.isfinite(self.robot_state_input.Eval(context))) and np.all(
                np.isfinite(self.goal_input.Eval(context))):
            return False
        command = np.array(context.get_discrete_state(self._command).get_value())
        command[:self._speed_entries] = 0.0
        discrete_state.get_mutable_vector(self._command).SetFromVector(command)
        discrete_state.get_mutable_vector(self._safety).SetFromVector(
            [float(STOPPED_INVALID_INPUT), 0.0])
        return True

    def _timed_decision(self, context):
        start = time.perf_counter()
        decision = self.decide(context)
        self.step_durations.append(time.perf_counter() - start)
        return decision

    def _write(self, discrete_state, command, safety, pmfs) -> None:
        discrete_state.get_mutable_vector(self._command).SetFromVector(command)
        discrete_state.get_mutable_vector(self._safety).SetFromVector(safety)
        for index, values in zip(self._pmfs, pmfs):
            discrete_state.get_mutable_vector(index).SetFromVector(values)


class FpmTranslationalController(_FpmController):
    """Translational FPM (eqs. 4–15) at the control rate.

    The commanded velocity is eq. (15)'s, scaled by the safety governor
    (:func:`fpm_drake.fpm.safety.translation_scale`; a stale or blind scan stops
    the robot); ``v_out`` stays eq. (15)'s value.

    Inputs: ``obstacles`` (DetectedObstacles, robot frame), ``range_scan``,
    ``robot_state`` (6), ``goal`` (3). Outputs (held between updates):
    ``command`` — [v_x, v_y, φ_out, v_out, direction]
    (:data:`TRANSLATIONAL_COMMAND`); ``mu_goal``, ``mu_obstacle``, ``mu_mix`` —
    μ_g^t, μ_o^t, μ_mix^t on the direction grid (paper Figs. 7 and 12 for any
    step); ``safety`` — [status, scale] (:data:`SAFETY_STATUS`).
    """

    def __init__(self, params: FpmParams):
        super().__init__(params, [0.0, 0.0, 0.0, 0.0, math.nan],
                         ("mu_goal", "mu_obstacle", "mu_mix"))
        self.obstacles_input = self.DeclareAbstractInputPort(
            "obstacles", AbstractValue.Make(DetectedObstacles(np.zeros((0, 2)), np.zeros(0), 0)))

    def decide(self, context):
        """The decision for the current inputs (used by the update)."""
        obstacles = self.obstacles_input.Eval(context)
        robot_state = self.robot_state_input.Eval(context)
        p_RG, _ = goal_in_robot_frame(robot_state, self.goal_input.Eval(context))
        previous_R = self._previous_in_robot_frame(context, 4, robot_state)
        return translational_decision(self._directions, self._params.capsule, obstacles.p_RQ,
                                      obstacles.radii, p_RG, self._params.translational,
                                      previous_R)

    _speed_entries = 2  # v_x, v_y

    def _update(self, context, discrete_state):
        if self._inputs_invalid(context, discrete_state):
            return EventStatus.Succeeded()
        decision = self._timed_decision(context)
        v_x, v_y = decision.velocity_R
        scale, status = 1.0, OK
        safety = self._params.safety
        if safety.enabled:
            scan = self.scan_input.Eval(context)
            status = sensor_fault(scan.stamp, scan.valid_fraction, context.get_time(), safety)
            if status == OK:
                scale, status = translation_scale(self._params.capsule, scan.ranges,
                                                  decision.phi_out, safety)
            else:
                scale = 0.0
        theta = float(self.robot_state_input.Eval(context)[2])
        self._write(discrete_state,
                    [scale * v_x, scale * v_y, decision.phi_out, decision.v_out,
                     wrap_angle(theta + decision.phi_out)], [float(status), scale],
                    (decision.mu_goal, decision.mu_obstacle, decision.mu_mix))
        return EventStatus.Succeeded()


class FpmRotationalController(_FpmController):
    """Rotational FPM (eqs. 16–20) at the control rate.

    Inputs: ``range_scan`` (its ranges are the profile d(ψ)), ``robot_state``
    (6), ``goal`` (3). Outputs (held): ``command`` — [ω, φ_ori, target
    heading, desired heading] (:data:`ROTATIONAL_COMMAND`); ``mu_goal``,
    ``mu_obstacle``, ``mu_mix`` and ``h`` on the grid (paper Fig. 9);
    ``safety`` — [status, scale]: ω is held at 0 on a stale or blind scan or
    when turning would sweep the capsule into something
    (:func:`fpm_drake.fpm.safety.rotation_allowed`).

    The previous target heading (world frame) is kept in the state for the
    hysteresis of :func:`fpm_drake.fpm.rotational.choose_orientation_index`. With
    rotation disabled (Method I) ω stays 0.
    """

    def __init__(self, params: FpmParams):
        # [ω, φ_ori, target heading, desired heading]; NaN target: no previous one.
        super().__init__(params, [0.0, 0.0, math.nan, 0.0],
                         ("mu_goal", "mu_obstacle", "mu_mix", "h"))

    def decide(self, context):
        p = self._params
        robot_state = self.robot_state_input.Eval(context)
        p_RG, goal_heading_R = goal_in_robot_frame(robot_state, self.goal_input.Eval(context))
        previous_R = self._previous_in_robot_frame(context, 2, robot_state)
        return rotational_decision(
            self._directions, p.capsule, self.scan_input.Eval(context).ranges, p_RG,
            goal_heading_R,
            p.rotational, p.translational.sensing_range, p.alpha, p.translational.eta,
            p.control_period, previous_R, p.translational.epsilon)

    _speed_entries = 1  # ω

    def _update(self, context, discrete_state):
        if self._inputs_invalid(context, discrete_state):
            return EventStatus.Succeeded()
        decision = self._timed_decision(context)
        omega, status = decision.omega, OK
        safety = self._params.safety
        if safety.enabled and omega != 0.0:
            scan = self.scan_input.Eval(context)
            status = sensor_fault(scan.stamp, scan.valid_fraction, context.get_time(), safety)
            if status == OK and not rotation_allowed(self._params.capsule, scan.ranges,
                                                     omega * self._params.control_period,
                                                     safety):
                status = ROTATION_HELD
            if status != OK:
                omega = 0.0
        theta = float(self.robot_state_input.Eval(context)[2])
        self._write(discrete_state,
                    [omega, decision.phi_ori, wrap_angle(theta + decision.phi_ori),
                     wrap_angle(theta + decision.heading)],
                    [float(status), 1.0 if omega == decision.omega else 0.0],
                    (decision.mu_goal, decision.mu_obstacle, decision.mu_mix, decision.h))
        return EventStatus.Succeeded()


ACTUATOR_STATUS = ("failed_wheel", "response")
"""Entries of the IK's ``actuator_status`` output: the wheel found seized (1–4,
0 for none) and the response: 0 none, 2 stopped."""
IK_DELAY = 1e-3
"""[s] the IK samples the controllers' commands this long after each control step."""
SEIZED_SPEED = 0.01
"""[m/s] a wheel measured slower than this ..."""
SEIZED_TURNING = 0.05
"""[m/s] ... while the motor model says it should turn faster than this, at two
control steps in a row, is seized."""


class OmniWheelInverseKinematics(LeafSystem):
    """Eq. (23) with saturation and wheel-fault handling: the held FPM command →
    wheel speeds.

    The wheel speeds are a function of the held commands (they change at the
    control rate). When a wheel would exceed its limit, the whole twist is
    scaled down (its direction is kept, DESIGN.md §5).

    Wheel failures. A wheel whose motor stops driving but which still rolls
    freely changes nothing: its speed is what the other three impose, and
    those three realise any twist of eq. (23) on their own (their rows are
    independent), so the base keeps holonomic control. A *seized* wheel does:
    at every control step the measured speeds are compared with the motor
    model's prediction (:func:`fpm_drake.fpm.kinematics.motor_response`); a wheel
    that stands still twice in a row while it should turn is seized, and the
    robot is stopped (its base can no longer follow the command).

    The wheel speeds are computed a moment (``delay``, 1 ms by default) after
    each control step, from the controllers' fresh commands, and held: a
    sampled output, like the controllers' (the base sees the new command at
    its next step).

    Inputs: ``translational_command`` (v_x, v_y first), ``rotational_command``
    (ω first), ``measured_wheel_speeds`` (4). Outputs (held): ``wheel_speeds``
    (4) [m/s], ``twist`` (3: the saturated (v_x, v_y, ω), robot frame),
    ``saturation_scale`` (1, ≥ 1), ``actuator_status`` (:data:`ACTUATOR_STATUS`).
    """

    def __init__(self, wheels: OmniWheelParams, motor_time_constant: float = 0.0,
                 control_period: float = 0.05, delay: float | None = None):
        super().__init__()
        delay = IK_DELAY if delay is None else delay
        self._wheels = wheels
        self._period = control_period
        self._tau = motor_time_constant
        self.translational_input = self.DeclareVectorInputPort("translational_command",
                                                               len(TRANSLATIONAL_COMMAND))
        self.rotational_input = self.DeclareVectorInputPort("rotational_command",
                                                            len(ROTATIONAL_COMMAND))
        self.measured_input = self.DeclareVectorInputPort("measured_wheel_speeds", 4)
        self._wheel_speeds = self.DeclareDiscreteState(4)
        self._twist = self.DeclareDiscreteState(3)
        self._scale = self.DeclareDiscreteState([1.0])
        self._status = self.DeclareDiscreteState(2)  # [seized wheel (1-4, 0 none), response]
        self._monitor = self.DeclareDiscreteState(12)  # suspect counts, command, measurement
        self.DeclarePeriodicDiscreteUpdateEvent(control_period, delay, self._update)
        self.wheel_speeds_output = self.DeclareStateOutputPort("wheel_speeds",
                                                               self._wheel_speeds)
        self.twist_output = self.DeclareStateOutputPort("twist", self._twist)
        self.scale_output = self.DeclareStateOutputPort("saturation_scale", self._scale)
        self.status_output = self.DeclareStateOutputPort("actuator_status", self._status)

    def saturated(self, context, failed: int = 0, response: int = 0):
        """(twist, wheel speeds, scale) for the current inputs."""
        translational = self.translational_input.Eval(context)
        omega = self.rotational_input.Eval(context)[0]
        twist = np.zeros(3) if response == 2 else np.array(
            [translational[0], translational[1], omega])
        active = None if failed == 0 else [i for i in range(4) if i != failed - 1]
        w = self._wheels
        return saturate_twist(twist, w.gradient_angle, w.half_diagonal, w.max_wheel_speed,
                              active)

    def _update(self, context, discrete_state):
        failed, response = (int(v) for v in context.get_discrete_state(self._status).get_value())
        monitor = np.array(context.get_discrete_state(self._monitor).get_value())
        measured = self.measured_input.Eval(context)
        if (failed == 0 and context.get_time() > self._period
                and (monitor[:4].any() or np.abs(measured).min() < SEIZED_SPEED)):
            # The motor model over one control period (the command is constant
            # over it, so one exact step of the lag is the whole period).
            predicted = motor_response(monitor[8:12], monitor[4:8], self._period, self._tau,
                                       self._wheels.max_wheel_speed)
            seized = (np.abs(measured) < SEIZED_SPEED) & (np.abs(predicted) > SEIZED_TURNING)
            monitor[:4] = np.where(seized, monitor[:4] + 1, 0.0)
            if monitor[:4].max() >= 2:
                failed, response = int(np.argmax(monitor[:4])) + 1, 2
        twist, speeds, scale = self.saturated(context, failed, response)
        monitor[4:8] = speeds
        monitor[8:12] = measured
        discrete_state.get_mutable_vector(self._wheel_speeds).SetFromVector(speeds)
        discrete_state.get_mutable_vector(self._twist).SetFromVector(twist)
        discrete_state.get_mutable_vector(self._scale).SetAtIndex(0, float(scale))
        discrete_state.get_mutable_vector(self._status).SetFromVector([failed, response])
        discrete_state.get_mutable_vector(self._monitor).SetFromVector(monitor)
        return EventStatus.Succeeded()
