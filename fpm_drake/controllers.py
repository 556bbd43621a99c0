"""The FPM controllers and the wheel kinematics as Drake LeafSystems.

Both controllers are periodic discrete-update systems (sample and hold at the
control period, no direct feedthrough) whose outputs are state output ports.
An initialization event makes the first decision at t = 0, so the held
command is valid from the start. The math is in
:mod:`fpm_drake.fpm.translational`, :mod:`fpm_drake.fpm.rotational`,
:mod:`fpm_drake.fpm.safety` and :mod:`fpm_drake.fpm.kinematics`; the vectors
on the ports are the named vectors of :mod:`fpm_drake.signals`.
"""

from __future__ import annotations

import math
import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem, ValueProducer

from fpm_drake.fpm.decision import passage_alignment
from fpm_drake.fpm.directions import wrap_angle
from fpm_drake.fpm.kinematics import motor_response, saturate_twist
from fpm_drake.fpm.parameters import FpmParams, OmniWheelParams
from fpm_drake.fpm.passage import AlignmentState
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
from fpm_drake.signals import (
    ACTUATOR_STATUS,
    GOAL,
    ROBOT_STATE,
    ROTATIONAL_COMMAND,
    TRANSLATIONAL_COMMAND,
    TWIST,
    WHEEL_SPEEDS,
    ActuatorStatus,
    AlignmentStatus,
    Goal,
    RobotState,
    RotationalCommand,
    SafetyStatus,
    TranslationalCommand,
    make_vector,
)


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

    .. pydrake_system::

        name: GoalSequencer
        input_ports:
        - robot_state
        output_ports:
        - goal
        - waypoints_reached

    At the control rate, when the robot has reached the current waypoint
    (:func:`goal_reached`) the next one becomes the goal. ``robot_state`` is a
    :data:`fpm_drake.signals.ROBOT_STATE` vector, ``goal`` a
    :data:`fpm_drake.signals.GOAL`; ``waypoints_reached`` counts them.
    """

    def __init__(self, waypoints, position_tolerance: float, heading_tolerance: float,
                 controls_heading: bool, control_period: float):
        super().__init__()
        self._waypoints = np.asarray(waypoints, dtype=float).reshape(-1, len(GOAL))
        self._tolerances = (position_tolerance, heading_tolerance, controls_heading)
        self.robot_state_input = self.DeclareVectorInputPort("robot_state", len(ROBOT_STATE))
        self._index = self.DeclareDiscreteState(1)  # the current waypoint
        self._count = self.DeclareDiscreteState(1)  # waypoints reached so far
        self.DeclarePeriodicDiscreteUpdateEvent(control_period, 0.0, self._update)
        self.goal_output = self.DeclareVectorOutputPort("goal", len(GOAL), self._calc_goal,
                                                        {self.xd_ticket()})
        self.count_output = self.DeclareStateOutputPort("waypoints_reached", self._count)

    def _update(self, context, discrete_state):
        index = int(context.get_discrete_state(self._index).GetAtIndex(0))
        count = context.get_discrete_state(self._count).GetAtIndex(0)
        if goal_reached(self.robot_state_input.Eval(context), self._waypoints[index],
                        *self._tolerances):
            discrete_state.get_mutable_vector(self._index).SetAtIndex(
                0, (index + 1) % len(self._waypoints))
            discrete_state.get_mutable_vector(self._count).SetAtIndex(0, count + 1)
        return EventStatus.Succeeded()

    def _calc_goal(self, context, output):
        index = int(context.get_discrete_state(self._index).GetAtIndex(0))
        output.SetFromVector(self._waypoints[index])


def _declare_scan_input(system, num_beams: int):
    return system.DeclareAbstractInputPort(
        "range_scan", AbstractValue.Make(RangeScan(np.zeros(num_beams),
                                                   np.zeros(num_beams, dtype=bool))))


def goal_in_robot_frame(robot_state, goal) -> tuple[np.ndarray, float]:
    """(p_RG, goal heading relative to the robot) from world-frame vectors:
    p_RG = R_WRᵀ(p_WG − p_WR) (the scalar form of
    :func:`fpm_drake.fpm.planar_scene.world_to_robot`)."""
    state, target = RobotState(robot_state), Goal(goal)
    c, s = math.cos(state.theta), math.sin(state.theta)
    d_x, d_y = float(target.x) - float(state.x), float(target.y) - float(state.y)
    return (np.array([c * d_x + s * d_y, c * d_y - s * d_x]),
            wrap_angle(float(target.theta) - float(state.theta)))


class StepTiming:
    """Wall time of each decision of one controller in one context [s]
    (kept in a per-context cache entry, never in the System)."""

    def __init__(self):
        self.durations = []


def _declare_step_timing(system):
    """A cache entry that holds a :class:`StepTiming` per context. It depends on
    nothing, so once evaluated it stays valid; the updates append to it."""
    return system.DeclareCacheEntry(
        "step_timing", ValueProducer(allocate=lambda: AbstractValue.Make(StepTiming()),
                                     calc=lambda context, value: None),
        prerequisites_of_calc={system.nothing_ticket()})


class _FpmController(LeafSystem):
    """What both FPM controllers share: the inputs ``range_scan``,
    ``robot_state`` and ``goal``; a held ``command``, a held ``safety``
    status and held PMFs on the direction grid (grade 1 — nothing blocked —
    until the first decision), all as state output ports; a periodic update
    at the control rate and an initialization event that decides at t = 0."""

    def __init__(self, params: FpmParams, command_view, initial_command, pmf_names):
        super().__init__()
        self._params = params
        self._command_view = command_view
        n = params.num_directions
        self.scan_input = _declare_scan_input(self, n)
        self.robot_state_input = self.DeclareVectorInputPort("robot_state", len(ROBOT_STATE))
        self.goal_input = self.DeclareVectorInputPort("goal", len(GOAL))
        self._command = self.DeclareDiscreteState(initial_command[:])
        self._safety = self.DeclareDiscreteState(
            make_vector(SafetyStatus, status=float(OK), scale=1.0)[:])
        self._pmfs = [self.DeclareDiscreteState(np.ones(n)) for _ in pmf_names]
        self._timing = _declare_step_timing(self)
        self.DeclarePeriodicDiscreteUpdateEvent(params.control_period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self.command_output = self.DeclareStateOutputPort("command", self._command)
        for name, index in zip(pmf_names, self._pmfs):
            setattr(self, f"{name}_output", self.DeclareStateOutputPort(name, index))
        self.safety_output = self.DeclareStateOutputPort("safety", self._safety)

    @property
    def params(self) -> FpmParams:
        return self._params

    def step_durations(self, context) -> list:
        """The wall time of every decision made so far in ``context`` (this
        system's context) [s]."""
        return self._timing.Eval(context).durations

    def _held_command(self, context):
        return self._command_view(np.array(context.get_discrete_state(self._command).get_value()))

    @staticmethod
    def _in_robot_frame(angle_W: float, robot_state) -> float | None:
        """A world-frame angle in the current robot frame, or None if it is NaN
        (no previous decision, for the hysteresis)."""
        return None if math.isnan(angle_W) else wrap_angle(
            float(angle_W) - float(RobotState(robot_state).theta))

    def _inputs_invalid(self, context, discrete_state) -> bool:
        """With a NaN or infinite pose or goal nothing can be decided: hold the
        robot (zero speeds, status STOPPED_INVALID_INPUT) and return True."""
        if np.all(np.isfinite(self.robot_state_input.Eval(context))) and np.all(
                np.isfinite(self.goal_input.Eval(context))):
            return False
        command = self._held_command(context)
        self._stop(command)
        discrete_state.get_mutable_vector(self._command).SetFromVector(command[:])
        discrete_state.get_mutable_vector(self._safety).SetFromVector(
            make_vector(SafetyStatus, status=float(STOPPED_INVALID_INPUT), scale=0.0)[:])
        return True

    def _timed_decision(self, context):
        start = time.perf_counter()
        decision = self.decide(context)
        self._timing.Eval(context).durations.append(time.perf_counter() - start)
        return decision

    def _write(self, discrete_state, command, safety, pmfs) -> None:
        discrete_state.get_mutable_vector(self._command).SetFromVector(command[:])
        discrete_state.get_mutable_vector(self._safety).SetFromVector(safety[:])
        for index, values in zip(self._pmfs, pmfs):
            discrete_state.get_mutable_vector(index).SetFromVector(values)


class FpmTranslationalController(_FpmController):
    """Translational FPM (eqs. 4–15) at the control rate.

    .. pydrake_system::

        name: FpmTranslationalController
        input_ports:
        - range_scan
        - robot_state
        - goal
        - obstacles
        output_ports:
        - command
        - mu_goal
        - mu_obstacle
        - mu_mix
        - safety

    The commanded velocity is eq. (15)'s, scaled by the safety governor
    (:func:`fpm_drake.fpm.safety.translation_scale`; a stale or blind scan
    stops the robot); ``v_out`` stays eq. (15)'s value.

    ``obstacles`` is a DetectedObstacles (robot frame), ``range_scan`` a
    RangeScan, ``robot_state`` a :data:`fpm_drake.signals.ROBOT_STATE` and
    ``goal`` a :data:`fpm_drake.signals.GOAL` vector. Held outputs:
    ``command`` (:data:`fpm_drake.signals.TRANSLATIONAL_COMMAND`);
    ``mu_goal``, ``mu_obstacle``, ``mu_mix`` — μ_g^t, μ_o^t, μ_mix^t on the
    direction grid (paper Figs. 7 and 12 for any step); ``safety``
    (:data:`fpm_drake.signals.SAFETY_STATUS`).
    """

    def __init__(self, params: FpmParams):
        initial = make_vector(TranslationalCommand)
        initial.direction = math.nan  # no previous decision
        super().__init__(params, TranslationalCommand, initial,
                         ("mu_goal", "mu_obstacle", "mu_mix"))
        self.obstacles_input = self.DeclareAbstractInputPort(
            "obstacles", AbstractValue.Make(DetectedObstacles(np.zeros((0, 2)), np.zeros(0), 0)))

    def decide(self, context):
        """The decision for the current inputs (used by the update)."""
        obstacles = self.obstacles_input.Eval(context)
        robot_state = self.robot_state_input.Eval(context)
        p_RG, _ = goal_in_robot_frame(robot_state, self.goal_input.Eval(context))
        previous_R = self._in_robot_frame(self._held_command(context).direction, robot_state)
        return translational_decision(self._params, obstacles.p_RQ, obstacles.radii, p_RG,
                                      previous_R)

    @staticmethod
    def _stop(command) -> None:
        command.v_x = command.v_y = 0.0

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
        theta = float(RobotState(self.robot_state_input.Eval(context)).theta)
        command = make_vector(TranslationalCommand, v_x=scale * v_x, v_y=scale * v_y,
                              phi_out=decision.phi_out, v_out=decision.v_out,
                              direction=wrap_angle(theta + decision.phi_out))
        self._write(discrete_state, command,
                    make_vector(SafetyStatus, status=float(status), scale=scale),
                    (decision.mu_goal, decision.mu_obstacle, decision.mu_mix))
        return EventStatus.Succeeded()


class FpmRotationalController(_FpmController):
    """Rotational FPM (eqs. 16–20) with passage alignment (ours) at the control rate.

    .. pydrake_system::

        name: FpmRotationalController
        input_ports:
        - range_scan
        - robot_state
        - goal
        - obstacles
        output_ports:
        - command
        - mu_goal
        - mu_obstacle
        - mu_mix
        - h
        - safety
        - alignment

    ``range_scan``'s ranges are the profile d(ψ); ``obstacles`` (the same
    detections as the translational controller's) feed passage alignment
    (:func:`fpm_drake.fpm.decision.passage_alignment`), whose target heading,
    while it is on, replaces the usual desired heading. Held outputs:
    ``command`` (:data:`fpm_drake.signals.ROTATIONAL_COMMAND`); ``mu_goal``,
    ``mu_obstacle``, ``mu_mix`` and ``h`` on the grid (paper Fig. 9);
    ``safety`` (:data:`fpm_drake.signals.SAFETY_STATUS`): ω is held at 0 on a
    stale or blind scan or when turning would sweep the capsule into something
    (:func:`fpm_drake.fpm.safety.rotation_allowed`); ``alignment``
    (:data:`fpm_drake.signals.ALIGNMENT_STATUS`), whose mode and committed side
    are the alignment's state.

    The previous target heading (world frame) is kept in the state for the
    hysteresis of :func:`fpm_drake.fpm.rotational.choose_orientation_index`.
    With rotation disabled (Method I) ω stays 0.
    """

    def __init__(self, params: FpmParams):
        initial = make_vector(RotationalCommand)
        initial.target_heading = math.nan  # no previous target
        super().__init__(params, RotationalCommand, initial,
                         ("mu_goal", "mu_obstacle", "mu_mix", "h"))
        self.obstacles_input = self.DeclareAbstractInputPort(
            "obstacles", AbstractValue.Make(DetectedObstacles(np.zeros((0, 2)), np.zeros(0), 0)))
        self._alignment = self.DeclareDiscreteState(make_vector(
            AlignmentStatus, narrow_direction=math.nan, target_heading=math.nan)[:])
        self.alignment_output = self.DeclareStateOutputPort("alignment", self._alignment)

    def decide(self, context):
        """(rotational decision, alignment decision) for the current inputs."""
        robot_state = self.robot_state_input.Eval(context)
        obstacles = self.obstacles_input.Eval(context)
        p_RG, goal_heading_R = goal_in_robot_frame(robot_state, self.goal_input.Eval(context))
        held = AlignmentStatus(np.array(context.get_discrete_state(self._alignment).get_value()))
        narrow_R = self._in_robot_frame(held.narrow_direction, robot_state)
        state = RobotState(robot_state)
        travelled = (math.hypot(state.x - held.entry_x, state.y - held.entry_y)
                     if held.aligning else 0.0)
        previous = AlignmentState(bool(held.aligning), int(held.side),
                                  math.nan if narrow_R is None else narrow_R, travelled)
        alignment = passage_alignment(
            self._params, obstacles, p_RG, goal_heading_R,
            translational_decision(self._params, obstacles.p_RQ, obstacles.radii, p_RG),
            previous)
        previous_R = self._in_robot_frame(self._held_command(context).target_heading,
                                          robot_state)
        rotational = rotational_decision(self._params, self.scan_input.Eval(context).ranges,
                                         p_RG, goal_heading_R, previous_R, alignment.target_R)
        return rotational, alignment

    @staticmethod
    def _stop(command) -> None:
        command.omega = 0.0

    def _update(self, context, discrete_state):
        if self._inputs_invalid(context, discrete_state):
            return EventStatus.Succeeded()
        decision, alignment = self._timed_decision(context)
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
        robot = RobotState(self.robot_state_input.Eval(context))
        theta = float(robot.theta)
        command = make_vector(RotationalCommand, omega=omega, phi_ori=decision.phi_ori,
                              target_heading=wrap_angle(theta + decision.phi_ori),
                              desired_heading=wrap_angle(theta + decision.heading))
        self._write(discrete_state, command,
                    make_vector(SafetyStatus, status=float(status),
                                scale=1.0 if omega == decision.omega else 0.0),
                    (decision.mu_goal, decision.mu_obstacle, decision.mu_mix, decision.h))
        state = alignment.state
        held = AlignmentStatus(np.array(context.get_discrete_state(self._alignment).get_value()))
        entry = ((held.entry_x, held.entry_y) if held.aligning and state.aligning
                 else (float(robot.x), float(robot.y)))
        discrete_state.get_mutable_vector(self._alignment).SetFromVector(make_vector(
            AlignmentStatus, aligning=float(state.aligning), side=float(state.side),
            narrow_direction=(wrap_angle(theta + alignment.narrow_direction)
                              if math.isfinite(alignment.narrow_direction) else math.nan),
            target_heading=(math.nan if alignment.target_R is None
                            else wrap_angle(theta + alignment.target_R)),
            entry_x=entry[0], entry_y=entry[1])[:])
        return EventStatus.Succeeded()


IK_DELAY = 1e-3
"""[s] the IK samples the controllers' commands this long after each control step."""
SEIZED_SPEED = 0.01
"""[m/s] a wheel measured slower than this ..."""
SEIZED_TURNING = 0.05
"""[m/s] ... while the motor model says it should turn faster than this, at two
control steps in a row, is seized."""
STOPPED = 2
"""The IK's response to a seized wheel (:data:`fpm_drake.signals.ACTUATOR_STATUS`)."""


class OmniWheelInverseKinematics(LeafSystem):
    """Eq. (23) with saturation and wheel-fault handling: the held FPM command →
    wheel speeds.

    .. pydrake_system::

        name: OmniWheelInverseKinematics
        input_ports:
        - translational_command
        - rotational_command
        - measured_wheel_speeds
        output_ports:
        - wheel_speeds
        - twist
        - saturation_scale
        - actuator_status

    The wheel speeds are a function of the held commands (they change at the
    control rate). When a wheel would exceed its limit, the whole twist is
    scaled down (its direction is kept, docs/design.md §5.3).

    Wheel failures. A wheel whose motor stops driving but which still rolls
    freely changes nothing: its speed is what the other three impose, and
    those three realise any twist of eq. (23) on their own (their rows are
    independent), so the base keeps holonomic control. A *seized* wheel does:
    at every control step the measured speeds are compared with the motor
    model's prediction (:func:`fpm_drake.fpm.kinematics.motor_response`); a
    wheel that stands still twice in a row while it should turn is seized, and
    the robot is stopped (its base can no longer follow the command).

    The wheel speeds are computed a moment (``delay``, 1 ms by default) after
    each control step, from the controllers' fresh commands, and held: a
    sampled output, like the controllers' (the base sees the new command at
    its next step).

    Inputs: the controllers' commands (:data:`fpm_drake.signals.TRANSLATIONAL_COMMAND`,
    :data:`fpm_drake.signals.ROTATIONAL_COMMAND`) and the measured wheel speeds
    (:data:`fpm_drake.signals.WHEEL_SPEEDS`). Held outputs: ``wheel_speeds``
    [m/s], ``twist`` (:data:`fpm_drake.signals.TWIST`, saturated, robot
    frame), ``saturation_scale`` (≥ 1), ``actuator_status``
    (:data:`fpm_drake.signals.ACTUATOR_STATUS`).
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
        self.measured_input = self.DeclareVectorInputPort("measured_wheel_speeds",
                                                          len(WHEEL_SPEEDS))
        self._wheel_speeds = self.DeclareDiscreteState(len(WHEEL_SPEEDS))
        self._twist = self.DeclareDiscreteState(len(TWIST))
        self._scale = self.DeclareDiscreteState([1.0])
        self._status = self.DeclareDiscreteState(len(ACTUATOR_STATUS))
        # The seized-wheel check: per wheel, how many control steps in a row it
        # stood still while it should turn; the last command and measurement.
        self._suspect_counts = self.DeclareDiscreteState(len(WHEEL_SPEEDS))
        self._last_command = self.DeclareDiscreteState(len(WHEEL_SPEEDS))
        self._last_measured = self.DeclareDiscreteState(len(WHEEL_SPEEDS))
        self.DeclarePeriodicDiscreteUpdateEvent(control_period, delay, self._update)
        self.wheel_speeds_output = self.DeclareStateOutputPort("wheel_speeds",
                                                               self._wheel_speeds)
        self.twist_output = self.DeclareStateOutputPort("twist", self._twist)
        self.scale_output = self.DeclareStateOutputPort("saturation_scale", self._scale)
        self.status_output = self.DeclareStateOutputPort("actuator_status", self._status)

    def saturated(self, context, failed: int = 0, response: int = 0):
        """(twist, wheel speeds, scale) for the current inputs."""
        translational = TranslationalCommand(self.translational_input.Eval(context))
        rotational = RotationalCommand(self.rotational_input.Eval(context))
        twist = np.zeros(len(TWIST)) if response == STOPPED else np.array(
            [translational.v_x, translational.v_y, rotational.omega])
        active = None if failed == 0 else [i for i in range(4) if i != failed - 1]
        w = self._wheels
        return saturate_twist(twist, w.gradient_angle, w.half_diagonal, w.max_wheel_speed,
                              active)

    def _update(self, context, discrete_state):
        status = ActuatorStatus(np.array(context.get_discrete_state(self._status).get_value()))
        failed, response = int(status.failed_wheel), int(status.response)
        suspects = np.array(context.get_discrete_state(self._suspect_counts).get_value())
        measured = self.measured_input.Eval(context)
        if (failed == 0 and context.get_time() > self._period
                and (suspects.any() or np.abs(measured).min() < SEIZED_SPEED)):
            # The motor model over one control period (the command is constant
            # over it, so one exact step of the lag is the whole period).
            predicted = motor_response(
                context.get_discrete_state(self._last_measured).get_value(),
                context.get_discrete_state(self._last_command).get_value(), self._period,
                self._tau, self._wheels.max_wheel_speed)
            seized = (np.abs(measured) < SEIZED_SPEED) & (np.abs(predicted) > SEIZED_TURNING)
            suspects = np.where(seized, suspects + 1, 0.0)
            if suspects.max() >= 2:
                failed, response = int(np.argmax(suspects)) + 1, STOPPED
        twist, speeds, scale = self.saturated(context, failed, response)
        discrete_state.get_mutable_vector(self._wheel_speeds).SetFromVector(speeds)
        discrete_state.get_mutable_vector(self._twist).SetFromVector(twist)
        discrete_state.get_mutable_vector(self._scale).SetAtIndex(0, float(scale))
        discrete_state.get_mutable_vector(self._status).SetFromVector(
            make_vector(ActuatorStatus, failed_wheel=failed, response=response)[:])
        discrete_state.get_mutable_vector(self._suspect_counts).SetFromVector(suspects)
        discrete_state.get_mutable_vector(self._last_command).SetFromVector(speeds)
        discrete_state.get_mutable_vector(self._last_measured).SetFromVector(measured)
        return EventStatus.Succeeded()
