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
from pydrake.systems.framework import EventStatus, LeafSystem

from fpm_drake.fpm.decision import passage_alignment
from fpm_drake.fpm.directions import wrap_angle
from fpm_drake.fpm.heading_plan import HEADING_BINS, heading_bin
from fpm_drake.fpm.kinematics import motor_response, saturate_twist, wheel_jacobian
from fpm_drake.fpm.parameters import FpmParams, OmniWheelParams
from fpm_drake.fpm.passage import AlignmentState, applies
from fpm_drake.fpm.planar_scene import DetectedObstacles, ranges_seen_from, vectors_to_world
from fpm_drake.fpm.rotational import rotational_decision
from fpm_drake.fpm.safety import (
    EVADING,
    EVADING_BLIND,
    MAKING_ROOM,
    OK,
    ROTATION_HELD,
    SLIDING,
    STOPPED_INVALID_INPUT,
    STOPPED_OBSTACLE,
    motion_allowed,
    rotation_allowed,
    scan_returns,
    sector_clearance,
    sensor_fault,
    translation_scale,
)
from fpm_drake.fpm.tracking import (
    Tracks,
    coast,
    evasive_direction,
    met_agent,
    movers_in_sight,
    passing_offset,
    predicted_obstacles,
    room_to_pass,
    strike_risk,
)
from fpm_drake.fpm.translational import translational_decision
from fpm_drake.sensors import declare_obstacles_input, declare_scan_input
from fpm_drake.signals import (
    ACTUATOR_STATUS,
    GOAL,
    ROBOT_STATE,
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
from fpm_drake.timing import declare_step_timing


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


def goal_in_robot_frame(robot_state, goal) -> tuple[np.ndarray, float]:
    """(p_RG, goal heading relative to the robot) from world-frame vectors:
    p_RG = R_WRᵀ(p_WG − p_WR) (the scalar form of
    :func:`fpm_drake.fpm.planar_scene.world_to_robot`)."""
    state, target = RobotState(robot_state), Goal(goal)
    c, s = math.cos(state.theta), math.sin(state.theta)
    d_x, d_y = float(target.x) - float(state.x), float(target.y) - float(state.y)
    return (np.array([c * d_x + s * d_y, c * d_y - s * d_x]),
            wrap_angle(float(target.theta) - float(state.theta)))


SEIZED_SPEED = 0.01
"""[m/s] a wheel measured slower than this ..."""
SEIZED_TURNING = 0.05
"""[m/s] ... while the motor model says it should turn faster than this (under
the last command and the one before, either way), at two control steps with
no step between at which it was measured turning, is seized."""
STOPPED = 2
"""The response to a seized wheel (:data:`fpm_drake.signals.ACTUATOR_STATUS`)."""
MAKE_ROOM_TIME = 0.5
"""[s] making room for a robot met, the robot steps aside at the room left
there over this time (at most v_max): it slows as it nears the wall ..."""
MAKE_ROOM_MIN = 0.02
"""[m] ... and leaves the FPM to decide once less than this is left."""
JAM_TIME = 2.0
"""[s] stopped this long by the governor, the robot takes the move nearest the
FPM's that the governor lets through ..."""
SLIDE_OFFSETS = np.radians(np.arange(15, 181, 15))
"""[rad] ... trying these offsets from the FPM's direction, either way."""
EVASION_DIRECTIONS = np.linspace(-math.pi, math.pi, 16, endpoint=False)
"""The robot-frame directions an evasive move chooses from."""
PMF_OUTPUTS = ("translational_mu_goal", "translational_mu_obstacle", "translational_mu_mix",
               "rotational_mu_goal", "rotational_mu_obstacle", "rotational_mu_mix",
               "rotational_h")
"""The PMF outputs (with ``publish_pmfs``): μ_g^t, μ_o^t, μ_mix^t (paper Figs. 7,
12) and μ_g^r, μ_o^r, μ_mix^r, h (Fig. 9) on the direction grid."""


class FpmController(LeafSystem):
    """The FPM — translation (eqs. 4–15), passage alignment (ours), rotation
    (eqs. 16–20) — the safety governor and the omni-wheel kinematics (eq. 23),
    in one periodic discrete update at the control rate.

    .. pydrake_system::

        name: FpmController
        input_ports:
        - range_scan
        - obstacles
        - robot_state
        - goal
        - measured_wheel_speeds
        - tracks
        - planned_heading
        - admissible_headings
        output_ports:
        - translational_command
        - rotational_command
        - translational_safety
        - rotational_safety
        - alignment
        - wheel_speeds
        - twist
        - saturation_scale
        - actuator_status
        - translational_mu_goal
        - translational_mu_obstacle
        - translational_mu_mix
        - rotational_mu_goal
        - rotational_mu_obstacle
        - rotational_mu_mix
        - rotational_h

    Each step evaluates every input once and makes, in order:

    - with ``tracks`` (moving obstacles, ours; the port exists when
      ``tracking.enabled``), an obstacle where each mover will be at its
      closest approach (:func:`fpm_drake.fpm.tracking.predicted_obstacles`)
      joins the detections, the target of translation and alignment moves
      to the right of another robot met ahead
      (:func:`fpm_drake.fpm.tracking.passing_offset`), a robot met too close
      across the way to pass is made room for by a step to the right
      (:func:`fpm_drake.fpm.tracking.room_to_pass`, status MAKING_ROOM), and a
      mover still predicted to strike the capsule is evaded
      (:func:`fpm_drake.fpm.tracking.evasive_direction`; with no room to
      evade, a turn that would bring the capsule nearer a mover is held);
      stopped by a frozen or blind sensor, the robot still evades what it
      tracked before (each mover coasting at its last velocity, its radius
      grown by ``blind_growth`` per second unseen,
      :func:`fpm_drake.fpm.tracking.coast`), judging room and the governor by
      the last good scan carried to where it is now
      (:func:`fpm_drake.fpm.planar_scene.ranges_seen_from`; status
      EVADING_BLIND), and makes no other move;
    - the translational decision (:func:`fpm_drake.fpm.translational.translational_decision`,
      with the hysteresis of the held direction), scaled by the governor
      (:func:`fpm_drake.fpm.safety.translation_scale`; a stale or blind scan
      stops the robot; a move the governor has stopped for JAM_TIME in a row
      gives way to the nearest one it lets through, status SLIDING):
      ``translational_command``
      (:data:`fpm_drake.signals.TRANSLATIONAL_COMMAND`) and
      ``translational_safety``;
    - passage alignment (:func:`fpm_drake.fpm.decision.passage_alignment`, from
      the same translational decision), whose mode, committed side and entry
      point are held in ``alignment`` (:data:`fpm_drake.signals.ALIGNMENT_STATUS`);
    - the rotational decision (:func:`fpm_drake.fpm.rotational.rotational_decision`,
      the aligned heading replacing the usual one while aligning, otherwise
      the ``planned_heading`` of the path guidance where it is not NaN — the
      port exists with ``planned_heading`` —), ω held at 0
      on a stale or blind scan or when turning would sweep the capsule into
      something (:func:`fpm_drake.fpm.safety.rotation_allowed`):
      ``rotational_command`` (:data:`fpm_drake.signals.ROTATIONAL_COMMAND`)
      and ``rotational_safety``;
    - the wheel speeds of eq. (23) for the twist, the whole twist scaled down
      when a wheel would exceed its limit (docs/design.md §5.3):
      ``wheel_speeds`` [m/s], ``twist`` (:data:`fpm_drake.signals.TWIST`),
      ``saturation_scale`` (≥ 1); and the seized-wheel check — a wheel that
      stood still at two steps in a row while the motor model
      (:func:`fpm_drake.fpm.kinematics.motor_response`) says it should turn
      stops the robot: ``actuator_status``
      (:data:`fpm_drake.signals.ACTUATOR_STATUS`); stopped, it makes only
      evasive moves, along the seized wheel's rollers. A wheel that rolls freely
      changes nothing: the other three realise any twist of eq. (23).

    All outputs are state outputs, held between steps (sample and hold, no
    direct feedthrough); an initialization event decides at t = 0. The PMF
    outputs (:data:`PMF_OUTPUTS`, grade 1 until the first step) exist with
    ``publish_pmfs`` only: writing them costs a seventh of a step. With a NaN
    or infinite pose or goal the robot is held (status STOPPED_INVALID_INPUT).
    """

    def __init__(self, params: FpmParams, wheels: OmniWheelParams,
                 motor_time_constant: float = 0.0, publish_pmfs: bool = False,
                 planned_heading: bool = False):
        super().__init__()
        self._params = params
        self._wheels = wheels
        self._tau = motor_time_constant
        self._aligns = applies(params)
        n = params.num_directions
        self.scan_input = declare_scan_input(self, n)
        self.obstacles_input = declare_obstacles_input(self)
        self.robot_state_input = self.DeclareVectorInputPort("robot_state", len(ROBOT_STATE))
        self.goal_input = self.DeclareVectorInputPort("goal", len(GOAL))
        self.measured_input = self.DeclareVectorInputPort("measured_wheel_speeds",
                                                          len(WHEEL_SPEEDS))
        self.tracks_input = None
        if params.tracking.enabled:
            self.tracks_input = self.DeclareAbstractInputPort("tracks",
                                                              AbstractValue.Make(Tracks()))
        self.planned_heading_input = self.admissible_headings_input = None
        if planned_heading:
            self.planned_heading_input = self.DeclareVectorInputPort("planned_heading", 1)
            self.admissible_headings_input = self.DeclareVectorInputPort("admissible_headings",
                                                                         HEADING_BINS)
        no_direction = make_vector(TranslationalCommand, direction=math.nan)
        no_target = make_vector(RotationalCommand, target_heading=math.nan)
        ok = make_vector(SafetyStatus, status=float(OK), scale=1.0)
        held = {
            "translational_command": no_direction[:],
            "rotational_command": no_target[:],
            "translational_safety": ok[:],
            "rotational_safety": ok[:],
            "alignment": make_vector(AlignmentStatus, narrow_direction=math.nan,
                                     target_heading=math.nan)[:],
            "wheel_speeds": np.zeros(len(WHEEL_SPEEDS)),
            "twist": np.zeros(len(TWIST)),
            "saturation_scale": np.ones(1),
            "actuator_status": np.zeros(len(ACTUATOR_STATUS)),
        }
        if publish_pmfs:
            held.update({name: np.ones(n) for name in PMF_OUTPUTS})
        self._state = {name: self.DeclareDiscreteState(value) for name, value in held.items()}
        # The seized-wheel check: per wheel, how many steps in a row it stood
        # still while it should turn; the last two commands and the last
        # measurement.
        for name in ("suspect_counts", "last_command", "command_before_last", "last_measured"):
            self._state[name] = self.DeclareDiscreteState(len(WHEEL_SPEEDS))
        # The last scan seen without a sensor fault: the pose it was taken
        # from (x, y, θ) and its ranges (NaN until the first).
        self._state["last_sight"] = self.DeclareDiscreteState(np.full(3 + n, np.nan))
        # How many steps in a row the governor has stopped the FPM's move.
        self._state["stopped_steps"] = self.DeclareDiscreteState(1)
        self._timing = declare_step_timing(self)
        self.DeclarePeriodicDiscreteUpdateEvent(params.control_period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        for name in held:
            setattr(self, f"{name}_output", self.DeclareStateOutputPort(name,
                                                                        self._state[name]))

    @property
    def params(self) -> FpmParams:
        return self._params

    def step_timing(self, context):
        """The :class:`fpm_drake.timing.StepTiming` of the updates made so far
        in ``context`` (this system's context)."""
        return self._timing.Eval(context)

    def _held(self, context, name: str) -> np.ndarray:
        return np.array(context.get_discrete_state(self._state[name]).get_value())

    def _update(self, context, discrete_state):
        # The simulated sensors (the scan and the detection) compute their
        # outputs when first evaluated: that is not the robot's step.
        scan = self.scan_input.Eval(context)
        self.obstacles_input.Eval(context)
        start = time.perf_counter()
        robot_state = self.robot_state_input.Eval(context)
        goal = self.goal_input.Eval(context)
        measured = self.measured_input.Eval(context)
        values = {}
        if np.isfinite(robot_state).all() and np.isfinite(goal).all():
            values.update(self._decide(context, robot_state, goal, scan))
        else:
            values.update(self._hold(context))
        values.update(self._wheel_step(context, values["translational_command"],
                                       values["rotational_command"], measured,
                                       values.pop("roller_move", False)))
        for name, value in values.items():
            if name in self._state:
                discrete_state.get_mutable_vector(self._state[name]).SetFromVector(value)
        self._timing.Eval(context).record(context, start)
        return EventStatus.Succeeded()

    def _hold(self, context) -> dict:
        """A NaN or infinite pose or goal: nothing can be decided; zero speeds."""
        translational = TranslationalCommand(self._held(context, "translational_command"))
        translational.v_x = translational.v_y = 0.0
        rotational = RotationalCommand(self._held(context, "rotational_command"))
        rotational.omega = 0.0
        stopped = make_vector(SafetyStatus, status=float(STOPPED_INVALID_INPUT), scale=0.0)
        return {"translational_command": translational[:], "rotational_command": rotational[:],
                "translational_safety": stopped[:], "rotational_safety": stopped[:]}

    def _decide(self, context, robot_state, goal, scan) -> dict:
        p = self._params
        state = RobotState(robot_state)
        theta = float(state.theta)
        obstacles = self.obstacles_input.Eval(context)
        tracks = self.tracks_input.Eval(context) if self.tracks_input is not None else None
        v_robot_W = (float(state.v_x), float(state.v_y))
        seen = obstacles
        if tracks is not None:
            p_future, r_future = predicted_obstacles(tracks, robot_state, v_robot_W,
                                                     p.tracking, p.capsule.reach)
            if len(r_future):
                seen = DetectedObstacles(np.vstack([obstacles.p_RQ, p_future]),
                                         np.concatenate([obstacles.radii, r_future]),
                                         obstacles.num_circles, obstacles.stamp)
        p_RG, goal_heading_R = goal_in_robot_frame(robot_state, goal)
        p_RG_rotation = p_RG
        if tracks is not None:
            # Keep right, where there is room on the right (pressed against a
            # wall, the shifted target only holds the robot there).
            shift = passing_offset(tracks, robot_state, p_RG, p.tracking)
            if shift.any() and self._room_on_the_right(scan, p_RG)[1] >= MAKE_ROOM_MIN:
                p_RG = p_RG + shift
        now = context.get_time()
        fault = sensor_fault(scan.stamp, scan.valid_fraction, now, p.safety) \
            if p.safety.enabled else OK

        # Translation, eqs. (4)–(15), then the governor.
        held_t = TranslationalCommand(self._held(context, "translational_command"))
        # Something in sight moves: every notch is for ever (eq. 6).
        for_ever = tracks is not None and movers_in_sight(tracks, robot_state, p.tracking,
                                                          p.translational.sensing_range)
        translational = translational_decision(p, seen.p_RQ, seen.radii, p_RG,
                                               _in_robot_frame(held_t.direction, theta),
                                               self._aligns, for_ever)
        direction, v_x, v_y = translational.phi_out, *translational.velocity_R
        evading, own = False, OK
        # A seized wheel stopped the robot: it moves only to evade, along the
        # seized wheel's rollers (the twists that leave that wheel still).
        seized = self._seized_wheel(context)
        directions = EVASION_DIRECTIONS
        if seized is not None:
            # It stands still (the FPM's move is not made) and can move only
            # along the seized wheel's rollers.
            directions, v_x, v_y = self._roller_directions(seized), 0.0, 0.0
        evasive_move, boxed_in, risk, blind_view = False, False, math.inf, None
        if tracks is not None:
            if fault == OK:
                view, known, evading_status = scan.ranges, tracks, EVADING
            else:
                # It cannot see (frozen or blind) and stands, but still evades
                # what it tracked: each mover predicted on at its last
                # velocity, the last good scan carried to where it is now.
                blind_view = self._blind_view(context, robot_state)
                v_x = v_y = 0.0
                view, known, evading_status = (blind_view, coast(tracks, now,
                                                                 p.tracking.blind_growth),
                                               EVADING_BLIND)
            evasion = None if view is None else self._evasion(
                known, robot_state, view, theta, v_x, v_y, directions,
                less_room=seized is not None)
            if evasion is not None and evasion[0] is not None:
                direction, speed = evasion
                evading, own, evasive_move = True, evading_status, True
                v_x, v_y = speed * math.cos(direction), speed * math.sin(direction)
            elif fault != OK:
                pass  # blind: no other move
            elif evasion is not None:
                # A strike no move can avoid (boxed in): the FPM's move stands,
                # but not a turn that sweeps the capsule toward the mover.
                boxed_in, risk = True, evasion[1]
            elif seized is None:
                aside = self._room_step(tracks, robot_state, scan, p_RG_rotation)
                if aside is not None:
                    direction, speed = aside
                    v_x, v_y, own = speed * math.cos(direction), speed * math.sin(direction), \
                        MAKING_ROOM
        scale, status, stopped_steps = 1.0, own, 0.0
        # The drive's first-order lag τ: a command u given at a speed u_now
        # moves u·T + u_now·τ in all if the next step stops.
        # (R_WRᵀ v as in fpm.planar_scene.vectors_to_robot, on two scalars.)
        c, s = np.cos(theta), np.sin(theta)
        v_x_W, v_y_W = v_robot_W
        coast_R = ((c * v_x_W + s * v_y_W) * self._tau, (-s * v_x_W + c * v_y_W) * self._tau)

        def step_R(scale: float) -> tuple:
            return (scale * v_x * p.control_period + coast_R[0],
                    scale * v_y * p.control_period + coast_R[1])

        # The scan's returns as the governor judges every motion by them.
        returns = (scan_returns(p.capsule, scan.ranges) if p.safety.enabled and fault == OK
                   else None)
        if p.safety.enabled:
            if fault == OK:
                scale, governed = translation_scale(p.capsule, scan.ranges, direction, p.safety)
                status = governed if governed != OK else own
                if scale > 0.0 and not motion_allowed(p.capsule, scan.ranges, p.safety,
                                                      translation_R=step_R(scale),
                                                      returns=returns):
                    scale, status = 0.0, STOPPED_OBSTACLE
                if scale == 0.0 and not evading and (v_x != 0.0 or v_y != 0.0):
                    stopped_steps = float(self._held(context, "stopped_steps")[0]) + 1.0
                    slide = None
                    if stopped_steps * p.control_period >= JAM_TIME:
                        slide = self._slide(scan.ranges, direction, math.hypot(v_x, v_y),
                                            coast_R, returns)
                    if slide is not None:
                        direction, speed, scale = slide
                        v_x, v_y = speed * math.cos(direction), speed * math.sin(direction)
                        status = SLIDING
            elif evasive_move:
                # The governor judges the blind evasion by the carried scan.
                scale, _ = translation_scale(p.capsule, blind_view, direction, p.safety)
                if scale > 0.0 and not motion_allowed(p.capsule, blind_view, p.safety,
                                                      translation_R=step_R(scale)):
                    scale = 0.0
                status = own if scale > 0.0 else fault
            else:
                scale, status = 0.0, fault
        values = {
            "stopped_steps": [stopped_steps],
            "translational_command": make_vector(
                TranslationalCommand, v_x=scale * v_x, v_y=scale * v_y,
                phi_out=direction, v_out=translational.v_out,
                direction=wrap_angle(theta + direction))[:],
            "translational_safety": make_vector(SafetyStatus, status=float(status),
                                                scale=scale)[:],
            # A seized-wheel robot's roller move (the wheel step lets only that through).
            "roller_move": evasive_move and seized is not None and scale > 0.0,
        }
        if fault == OK:
            values["last_sight"] = np.concatenate([scan.X_WR[:3], scan.ranges])

        # Passage alignment (ours), from the same translational decision.
        held_a = AlignmentStatus(self._held(context, "alignment"))
        narrow_R = _in_robot_frame(held_a.narrow_direction, theta)
        travelled = (math.hypot(state.x - held_a.entry_x, state.y - held_a.entry_y)
                     if held_a.aligning else 0.0)
        alignment = passage_alignment(p, seen, p_RG, goal_heading_R, translational,
                                      AlignmentState(bool(held_a.aligning), int(held_a.side),
                                                     math.nan if narrow_R is None else narrow_R,
                                                     travelled))
        new = alignment.state
        entry = ((held_a.entry_x, held_a.entry_y) if held_a.aligning and new.aligning
                 else (float(state.x), float(state.y)))
        values["alignment"] = make_vector(
            AlignmentStatus, aligning=float(new.aligning), side=float(new.side),
            narrow_direction=(wrap_angle(theta + alignment.narrow_direction)
                              if math.isfinite(alignment.narrow_direction) else math.nan),
            target_heading=(math.nan if alignment.target_R is None
                            else wrap_angle(theta + alignment.target_R)),
            entry_x=entry[0], entry_y=entry[1])[:]

        # Rotation, eqs. (16)–(20), then the governor; the desired heading
        # passage alignment's where the heading plan admits it, else the
        # plan's, else the usual one.
        held_r = RotationalCommand(self._held(context, "rotational_command"))
        target_R = alignment.target_R
        if self.planned_heading_input is not None:
            planned_R = _in_robot_frame(float(self.planned_heading_input.Eval(context)[0]),
                                        theta)
            if planned_R is not None and (
                    target_R is None or not self.admissible_headings_input.Eval(context)[
                        heading_bin(theta + target_R)]):
                target_R = planned_R
        rotational = rotational_decision(p, scan.ranges, p_RG_rotation, goal_heading_R,
                                         _in_robot_frame(held_r.target_heading, theta),
                                         target_R, float(held_r.omega))
        omega, status = rotational.omega, OK
        if evading and omega != 0.0:
            # The evasive direction was chosen for the capsule at its current
            # heading; a turn now would sweep its ends toward the mover (the
            # governor judges the scan as if it stood still).
            omega, status = 0.0, ROTATION_HELD
        elif boxed_in and omega != 0.0 and self._turn_toward_mover(tracks, robot_state,
                                                                   omega, v_x, v_y, risk):
            omega, status = 0.0, ROTATION_HELD
        if p.safety.enabled and omega != 0.0:
            status = fault
            # This step's turn and move and the coast after them.
            turn = omega * p.control_period + float(state.omega) * self._tau
            if status == OK and not rotation_allowed(p.capsule, scan.ranges, turn, p.safety,
                                                     step_R(scale), returns):
                status = ROTATION_HELD
            if status != OK:
                omega = 0.0
        values["rotational_command"] = make_vector(
            RotationalCommand, omega=omega, phi_ori=rotational.phi_ori,
            target_heading=wrap_angle(theta + rotational.phi_ori),
            desired_heading=wrap_angle(theta + rotational.heading))[:]
        values["rotational_safety"] = make_vector(
            SafetyStatus, status=float(status),
            scale=1.0 if omega == rotational.omega else 0.0)[:]
        if "translational_mu_mix" in self._state:
            for name, pmf in zip(PMF_OUTPUTS, (
                    translational.mu_goal, translational.mu_obstacle, translational.mu_mix,
                    rotational.mu_goal, rotational.mu_obstacle, rotational.mu_mix,
                    rotational.h)):
                values[name] = pmf
        return values

    def _seized_wheel(self, context) -> int | None:
        """The index of the wheel found seized (the robot stopped), or None."""
        status = ActuatorStatus(self._held(context, "actuator_status"))
        if int(status.response) != STOPPED or int(status.failed_wheel) == 0:
            return None
        return int(status.failed_wheel) - 1

    def _roller_directions(self, wheel: int) -> np.ndarray:
        """The two robot-frame directions of translation that leave ``wheel``
        still (eq. 23's row of that wheel is zero along them): along its
        rollers."""
        row = self._wheel_row(wheel)
        along = math.atan2(row[0], -row[1])
        return np.array([along, wrap_angle(along + math.pi)])

    def _wheel_row(self, wheel: int) -> np.ndarray:
        """Eq. (23)'s row of ``wheel`` (0–3): its speed per unit of twist."""
        return wheel_jacobian(self._wheels.gradient_angle, self._wheels.half_diagonal)[wheel]

    def _turn_toward_mover(self, tracks, robot_state, omega: float, v_x: float,
                           v_y: float, now: float) -> bool:
        """Whether turning at ``omega`` for the evasion horizon, while moving at
        (v_x, v_y) (robot frame), brings the capsule nearer a mover than
        ``now``, the least predicted clearance without turning
        (:func:`fpm_drake.fpm.tracking.strike_risk` at the turned heading)."""
        p = self._params
        theta = float(robot_state[2])
        v_W = vectors_to_world((v_x, v_y), theta)
        turned = (float(robot_state[0]), float(robot_state[1]),
                  theta + omega * p.tracking.evade_horizon)
        after, _ = strike_risk(p.capsule, tracks, turned, v_W, p.tracking)
        return after < now

    def _blind_view(self, context, robot_state) -> np.ndarray | None:
        """The last scan seen without a sensor fault as it would read from
        ``robot_state``'s pose (:func:`fpm_drake.fpm.planar_scene.ranges_seen_from`);
        None before the first."""
        sight = self._held(context, "last_sight")
        if not math.isfinite(sight[0]):
            return None
        return ranges_seen_from(sight[3:], sight[:3], robot_state[:3])

    def _evasion(self, tracks, robot_state, ranges, theta: float, v_x: float, v_y: float,
                 directions=EVASION_DIRECTIONS, less_room: bool = False) -> tuple | None:
        """None if no mover is predicted to come within ``evade_margin`` of the
        capsule moving at the FPM's velocity; else (direction, speed) of the
        evasive move (robot frame), or (None, the least predicted clearance at
        the FPM's velocity) when no move beats standing still (``less_room``:
        see :func:`fpm_drake.fpm.tracking.evasive_direction`)."""
        p = self._params
        v_W = vectors_to_world((v_x, v_y), theta)
        risk, _ = strike_risk(p.capsule, tracks, robot_state, v_W, p.tracking)
        if risk >= p.tracking.evade_margin:
            return None
        free = [sector_clearance(p.capsule, ranges, d, p.safety.sector_half_width)
                for d in directions]
        free = [-math.inf if f is None else f for f in free]
        best = evasive_direction(p.capsule, tracks, robot_state, free, p.tracking,
                                 p.translational.v_max, directions, less_room)
        return (None, risk) if best is None else (best[0], best[1])

    def _slide(self, ranges, direction: float, speed: float, coast_R, returns=None):
        """(direction, speed, scale) of the move nearest ``direction`` (robot
        frame, SLIDE_OFFSETS either way) that the governor lets through — its
        sector clear of the stop clearance (:func:`fpm_drake.fpm.safety.translation_scale`)
        and the exact swept test of the step and the coast ``coast_R`` after it
        passed (:func:`fpm_drake.fpm.safety.motion_allowed`; ``returns``, the
        ranges' :func:`fpm_drake.fpm.safety.scan_returns`, if made) — at the
        FPM's speed and that sector's scale; None if none."""
        p = self._params
        for offset in SLIDE_OFFSETS:
            for d in (direction + offset, direction - offset):
                d = wrap_angle(d)
                scale, _ = translation_scale(p.capsule, ranges, d, p.safety)
                if scale <= 0.0:
                    continue
                step = (scale * speed * math.cos(d) * p.control_period + coast_R[0],
                        scale * speed * math.sin(d) * p.control_period + coast_R[1])
                if motion_allowed(p.capsule, ranges, p.safety, translation_R=step,
                                  returns=returns):
                    return d, speed, scale
        return None

    def _room_step(self, tracks, robot_state, scan, p_RG) -> tuple[float, float] | None:
        """(direction, speed), robot frame: the step aside to the right of the
        way to ``p_RG`` when another robot is met too close across the way to
        pass (:func:`fpm_drake.fpm.tracking.room_to_pass`) and there is room
        on the right (the capsule's clearance there beyond d_s and
        ``room_margin``, :func:`fpm_drake.fpm.safety.sector_clearance`); else
        None. Both robots keep right: each makes half the room."""
        p = self._params
        met = met_agent(tracks, robot_state, p_RG, p.tracking)
        d_s = p.translational.safety_distance
        if met is None or room_to_pass(p.capsule, met, p_RG, d_s) <= 0.0:
            return None
        right, room = self._room_on_the_right(scan, p_RG)
        if room < MAKE_ROOM_MIN:
            return None
        return right, min(p.translational.v_max, room / MAKE_ROOM_TIME)

    def _room_on_the_right(self, scan, p_RG) -> tuple[float, float]:
        """(the direction at right angles to the right of the way to ``p_RG``,
        robot frame; how far [m] the robot can step that way keeping d_s and
        ``room_margin``: the capsule's sector clearance there
        (:func:`fpm_drake.fpm.safety.sector_clearance`) less both, −inf where
        it cannot see)."""
        p = self._params
        right = wrap_angle(math.atan2(p_RG[1], p_RG[0]) - 0.5 * math.pi)
        free = sector_clearance(p.capsule, scan.ranges, right, p.safety.sector_half_width)
        if free is None:
            return right, -math.inf
        return right, free - p.translational.safety_distance - p.tracking.room_margin

    def _wheel_step(self, context, translational_command, rotational_command,
                    measured, roller_move: bool = False) -> dict:
        """Eq. (23) with saturation, and the seized-wheel check. A robot
        stopped by a seized wheel (at an earlier step) makes only an evasive
        move (``roller_move``: the translational command is one, chosen along
        the seized wheel's rollers), no rotation, and only one that leaves that
        wheel still."""
        status = ActuatorStatus(self._held(context, "actuator_status"))
        failed, response = int(status.failed_wheel), int(status.response)
        suspects = self._held(context, "suspect_counts")
        period = self._params.control_period
        if (failed == 0 and context.get_time() > period
                and (suspects.any() or np.abs(measured).min() < SEIZED_SPEED)):
            # The motor model over one control period (the command is constant
            # over it, so one exact step of the lag is the whole period). The
            # measurement may lag the command by a step (a drive updated at the
            # same instants as this controller reads it before it applies the
            # new command): a wheel is suspect only if both the last command
            # and the one before would have turned it (either way) — a wheel
            # measured at zero just after it was first commanded to turn, or
            # after a command to stop, is not seized.
            last = self._held(context, "last_measured")
            predicted = [motor_response(last, self._held(context, name), period, self._tau,
                                        self._wheels.max_wheel_speed)
                         for name in ("last_command", "command_before_last")]
            seized = ((np.abs(measured) < SEIZED_SPEED)
                      & (np.minimum(np.abs(predicted[0]), np.abs(predicted[1])) > SEIZED_TURNING))
            # Only a wheel measured turning is cleared: a step at which the
            # model expects it to stand tells nothing, and must not reset the
            # count (a seized wheel under a command that stops every third
            # step would never be caught).
            suspects = np.where(seized, suspects + 1,
                                np.where(np.abs(measured) >= SEIZED_SPEED, 0.0, suspects))
            if suspects.max() >= 2:
                failed, response = int(np.argmax(suspects)) + 1, STOPPED
        translational = TranslationalCommand(translational_command)
        if response != STOPPED:
            twist = np.array([translational.v_x, translational.v_y,
                              RotationalCommand(rotational_command).omega])
        else:
            twist = np.zeros(len(TWIST))
            if roller_move:  # set only for a robot stopped at an earlier step
                move = np.array([translational.v_x, translational.v_y, 0.0])
                if abs(float(self._wheel_row(failed - 1) @ move)) <= 1e-9:  # wheel kept still
                    twist = move
        active = None if failed == 0 else [i for i in range(4) if i != failed - 1]
        w = self._wheels
        twist, speeds, scale = saturate_twist(twist, w.gradient_angle, w.half_diagonal,
                                              w.max_wheel_speed, active)
        return {"wheel_speeds": speeds, "twist": twist, "saturation_scale": [float(scale)],
                "actuator_status": make_vector(ActuatorStatus, failed_wheel=failed,
                                               response=response)[:],
                "suspect_counts": suspects, "last_command": speeds,
                "command_before_last": self._held(context, "last_command"),
                "last_measured": np.array(measured)}


def _in_robot_frame(angle_W: float, theta: float) -> float | None:
    """A world-frame angle in the robot frame at heading ``theta``, or None if it
    is NaN (no previous decision, for the hysteresis)."""
    return None if math.isnan(angle_W) else wrap_angle(float(angle_W) - theta)
