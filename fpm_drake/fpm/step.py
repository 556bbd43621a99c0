"""One control step of a wide robot: everything it decides at one instant.

:func:`control_step` is the whole policy of :class:`fpm_drake.controllers.FpmController`
as a pure function: from what the robot holds (:class:`ControllerMemory`, the
Context's discrete state) and what it observes now (:class:`Observation`), the
memory of the next step, whose fields are also the controller's outputs. In
order:

- with tracks (moving obstacles, ours), an obstacle where each mover will be at
  its closest approach (:func:`fpm_drake.fpm.tracking.predicted_obstacles`)
  joins the detections; the target moves to the right of another robot met
  ahead (:func:`fpm_drake.fpm.tracking.passing_offset`); a robot met too close
  across the way to pass is made room for by a step to the right (status
  MAKING_ROOM); a mover still predicted to strike the capsule is evaded
  (:func:`fpm_drake.fpm.tracking.evasive_direction`); stopped by a frozen or
  blind sensor, the robot still evades what it tracked, judging by the last
  good scan carried to where it is now (status EVADING_BLIND);
- translation, eqs. (4)–(15) (:func:`fpm_drake.fpm.translational.translational_decision`),
  scaled by the governor (:func:`fpm_drake.fpm.safety.translation_scale` and
  the exact swept test); a move the governor has stopped for :data:`JAM_TIME`
  gives way to the nearest one it lets through (status SLIDING);
- passage alignment (:func:`fpm_drake.fpm.decision.passage_alignment`), its
  mode, side and entry point held in ``alignment``;
- rotation, eqs. (16)–(20) (:func:`fpm_drake.fpm.rotational.rotational_decision`),
  toward the aligned heading, else the planned heading, else the usual one; ω
  held at 0 on a stale or blind scan or where turning would sweep the capsule
  into something (:func:`fpm_drake.fpm.safety.rotation_allowed`);
- the wheel speeds of eq. (23), the whole twist scaled down when a wheel would
  exceed its limit, and the seized-wheel check: a wheel that stood still at
  two steps in a row while the motor model says it should turn stops the
  robot, which then makes only evasive moves along that wheel's rollers
  (:func:`fpm_drake.fpm.wheel_step.wheel_step`).

With a NaN or infinite pose or goal the robot is held (STOPPED_INVALID_INPUT).
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from fpm_drake.fpm import backend
from fpm_drake.fpm.commands import (
    ActuatorStatus,
    AlignmentStatus,
    Goal,
    RobotState,
    RotationalCommand,
    SafetyStatus,
    TranslationalCommand,
    Twist,
    WheelSpeeds,
    as_vector,
)
from fpm_drake.fpm.decision import FpmDecision, passage_alignment
from fpm_drake.fpm.directions import direction_grid, wrap_angle
from fpm_drake.fpm.heading_plan import heading_bin
from fpm_drake.fpm.parameters import FpmParams, OmniWheelParams
from fpm_drake.fpm.passage import AlignmentState, applies
from fpm_drake.fpm.planar_scene import (
    DetectedObstacles,
    PlanarScene,
    RangeScan,
    detect_obstacles,
    range_scan,
    ranges_seen_from,
    vectors_to_world,
)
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
    lateral_distance,
    met_agent,
    movers_in_sight,
    passing_offset,
    predicted_obstacles,
    room_to_pass,
    strike_risk,
)
from fpm_drake.fpm.translational import translational_decision
from fpm_drake.fpm.validation import ParameterError
from fpm_drake.fpm.wheel_step import STOPPED, wheel_step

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
MEMORY_ONLY = ("suspect_counts", "last_command", "command_before_last", "last_measured",
               "last_sight", "stopped_steps")
"""The :class:`ControllerMemory` fields that are not outputs."""
PMF_OUTPUTS = ("translational_mu_goal", "translational_mu_obstacle", "translational_mu_mix",
               "rotational_mu_goal", "rotational_mu_obstacle", "rotational_mu_mix",
               "rotational_h")
"""The PMF outputs (with ``publish_pmfs``): μ_g^t, μ_o^t, μ_mix^t (paper Figs. 7,
12) and μ_g^r, μ_o^r, μ_mix^r, h (Fig. 9) on the direction grid."""


@dataclass(frozen=True)
class Observation:
    """What the robot observes at one control instant.

    Attributes:
        time: [s] now.
        robot_state: its :class:`~fpm_drake.fpm.commands.RobotState` vector, world frame.
        goal: the goal (or carrot) pose, a :class:`~fpm_drake.fpm.commands.Goal` vector.
        scan: the range scan of the direction grid.
        obstacles: the detected circles (robot frame).
        measured_wheel_speeds: [m/s] eq. (23)'s order.
        tracks: the tracked movers, or None without tracking.
        planned_heading: [rad] the path guidance's heading, world frame (NaN:
            none now), or None without a heading plan.
        admissible_headings: per heading bin, whether the plan admits it
            (with ``planned_heading``).
        planned_clearance: [m] the least map clearance of the pose path's
            footprint up to the carrot (NaN: no pose path), or None without
            one (:func:`notch_safety_distance`).
    """

    time: float
    robot_state: np.ndarray
    goal: np.ndarray
    scan: RangeScan
    obstacles: DetectedObstacles
    measured_wheel_speeds: np.ndarray
    tracks: Tracks | None = None
    planned_heading: float | None = None
    admissible_headings: np.ndarray | None = None
    planned_clearance: float | None = None


PLAN_CLEARANCE_FLOOR = 0.5
"""The notches keep at least this share of d_s, whatever the plan keeps."""


def notch_safety_distance(params: FpmParams, planned_clearance: float | None) -> float:
    """[m] the d_s the translational notches keep (eqs. 4–11; ours).

    d_s itself, except where the pose path the robot follows keeps less up
    to the carrot (``planned_clearance``, its map clearance): there what
    the path keeps less ``guidance.plan_clearance_margin``, at least
    PLAN_CLEARANCE_FLOOR·d_s. In a passage the plan takes with less than
    d_s — a corridor barely wider than the body, a bend the body turns in —
    every notch of eq. (7) blocks the way along it while the capsule is
    nearer than d_s to both walls, and the robot rocks or stands; the
    governor's stop distance stays the last line.
    """
    d_s = params.translational.safety_distance
    margin = params.guidance.plan_clearance_margin
    if planned_clearance is None or not math.isfinite(planned_clearance) or margin < 0.0:
        return d_s
    return min(d_s, max(PLAN_CLEARANCE_FLOOR * d_s, planned_clearance - margin))


def _with_safety_distance(params: FpmParams, safety_distance: float) -> FpmParams:
    """``params`` with the translational d_s replaced by ``safety_distance``
    (positive and at most d_s: valid as ``params`` is). Shallow copies, not
    :func:`dataclasses.replace`, which validates every field again (150 µs,
    at every step where the plan's clearance changes)."""
    if safety_distance == params.translational.safety_distance:
        return params
    translational = copy.copy(params.translational)
    translational.safety_distance = safety_distance
    replaced = copy.copy(params)
    replaced.translational = translational
    return replaced


@dataclass(frozen=True)
class ControllerMemory:
    """What the controller holds from one step to the next: the commands and
    statuses it outputs (sample and hold) and what the seized-wheel check, the
    blind evasion and the slide remember. Every field is a float vector.

    Attributes:
        translational_command, rotational_command: the held commands.
        translational_safety, rotational_safety: the governor's verdicts.
        alignment: passage alignment's mode, side, directions and entry point.
        wheel_speeds: [m/s] eq. (23)'s wheel speeds for the held twist.
        twist: the held twist after saturation, robot frame.
        saturation_scale: (≥ 1) how much the twist was scaled down.
        actuator_status: the seized wheel and the response.
        suspect_counts: per wheel, steps in a row it stood while it should turn.
        last_command, command_before_last, last_measured: the wheel speeds
            commanded at the last two steps and measured at the last.
        last_sight: the pose (x, y, θ) and ranges of the last scan seen
            without a sensor fault (NaN before the first).
        stopped_steps: how many steps in a row the governor stopped the move.
        translational_mu_goal, …, rotational_h: the PMFs of the step (paper
            Figs. 7, 9, 12), kept only when not None (:meth:`initial`'s
            ``keep_pmfs``).
    """

    translational_command: np.ndarray
    rotational_command: np.ndarray
    translational_safety: np.ndarray
    rotational_safety: np.ndarray
    alignment: np.ndarray
    wheel_speeds: np.ndarray
    twist: np.ndarray
    saturation_scale: np.ndarray
    actuator_status: np.ndarray
    suspect_counts: np.ndarray
    last_command: np.ndarray
    command_before_last: np.ndarray
    last_measured: np.ndarray
    last_sight: np.ndarray
    stopped_steps: np.ndarray
    translational_mu_goal: np.ndarray | None = None
    translational_mu_obstacle: np.ndarray | None = None
    translational_mu_mix: np.ndarray | None = None
    rotational_mu_goal: np.ndarray | None = None
    rotational_mu_obstacle: np.ndarray | None = None
    rotational_mu_mix: np.ndarray | None = None
    rotational_h: np.ndarray | None = None

    @classmethod
    def initial(cls, num_directions: int, keep_pmfs: bool = False,
                num_wheels: int = len(WheelSpeeds._fields)) -> ControllerMemory:
        """Before the first step: no direction or target (NaN), status OK,
        ``num_wheels`` wheels still, PMFs of grade 1."""
        wheels = np.zeros(num_wheels)
        pmfs = {name: np.ones(num_directions) for name in PMF_OUTPUTS} if keep_pmfs else {}
        return cls(
            translational_command=as_vector(TranslationalCommand(direction=math.nan)),
            rotational_command=as_vector(RotationalCommand(target_heading=math.nan)),
            translational_safety=as_vector(SafetyStatus(status=float(OK), scale=1.0)),
            rotational_safety=as_vector(SafetyStatus(status=float(OK), scale=1.0)),
            alignment=as_vector(AlignmentStatus(narrow_direction=math.nan,
                                                target_heading=math.nan)),
            wheel_speeds=wheels, twist=np.zeros(len(Twist._fields)),
            saturation_scale=np.ones(1),
            actuator_status=as_vector(ActuatorStatus()),
            suspect_counts=wheels, last_command=wheels, command_before_last=wheels,
            last_measured=wheels, last_sight=np.full(3 + num_directions, np.nan),
            stopped_steps=np.zeros(1), **pmfs)

    @staticmethod
    def layout(num_directions: int, keep_pmfs: bool = False,
               num_wheels: int = len(WheelSpeeds._fields)) -> dict:
        """Field name → its slice of the memory as one vector (the fields in
        order, the PMFs last where kept): how the controller holds it and the
        compiled step writes it. Made once per size (do not change it)."""
        return _memory_layout(num_directions, keep_pmfs, num_wheels)

    @classmethod
    def from_vector(cls, vector: np.ndarray, num_directions: int, keep_pmfs: bool = False,
                    num_wheels: int = len(WheelSpeeds._fields)) -> ControllerMemory:
        """The memory held as one vector laid out as :meth:`layout`: each
        field a view of ``vector``, which :meth:`as_vector` gives back.

        How the controller and the compiled step hand the memory on at every
        step without splitting and joining it field by field."""
        # Filled in as __init__ would (each field set once), without its
        # per-field frozen-instance checks; ``_vector`` is not a field, so
        # dataclasses.replace() drops it.
        memory = cls.__new__(cls)
        fields = memory.__dict__
        for name, part in cls.layout(num_directions, keep_pmfs, num_wheels).items():
            fields[name] = vector[part]
        if not keep_pmfs:
            fields.update(_NO_PMFS)
        fields["_vector"] = vector
        return memory

    def __getstate__(self):
        # A copy or a pickle holds the fields alone: its as_vector joins
        # them, whatever is later written into them.
        state = dict(self.__dict__)
        state.pop("_vector", None)
        return state

    def as_vector(self) -> np.ndarray:
        """The memory as one vector (:meth:`layout`): the one it was made
        from by :meth:`from_vector`, else its fields joined."""
        vector = self.__dict__.get("_vector")
        if vector is None:
            vector = np.concatenate(list(self.vectors().values()))
        return vector

    def vectors(self) -> dict:
        """Field name → vector, the PMFs only where kept."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if getattr(self, f.name) is not None}


_NO_PMFS = dict.fromkeys(PMF_OUTPUTS)


@functools.lru_cache(maxsize=64)
def _memory_layout(num_directions: int, keep_pmfs: bool, num_wheels: int) -> dict:
    vectors = ControllerMemory.initial(num_directions, keep_pmfs, num_wheels).vectors()
    ends = np.cumsum([len(value) for value in vectors.values()]).tolist()
    return {name: slice(end - len(value), end)
            for (name, value), end in zip(vectors.items(), ends)}


@backend.kernel
def control_step(params: FpmParams, wheels: OmniWheelParams, memory: ControllerMemory,
                 observation: Observation, motor_time_constant: float = 0.0
                 ) -> ControllerMemory:
    """One control step (module docstring): the memory after it, whose fields
    are the held outputs. ``motor_time_constant`` [s] is the drive's
    first-order lag τ, used to predict the coast after a step and the wheels'
    response. (Its compiled twin takes the steps of a robot that tracks no
    other robot and nothing moving.)"""
    return step_with_decision(params, wheels, memory, observation, motor_time_constant)[0]


def step_with_decision(params: FpmParams, wheels: OmniWheelParams, memory: ControllerMemory,
                       observation: Observation, motor_time_constant: float = 0.0
                       ) -> tuple[ControllerMemory, FpmDecision | None]:
    """:func:`control_step`, and the FPM decision it made on the way (the two
    halves and passage alignment, before the governor; None where the robot
    was held on a non-finite pose or goal)."""
    values = {}
    if np.isfinite(observation.robot_state).all() and np.isfinite(observation.goal).all():
        values.update(_decide(params, wheels, motor_time_constant, memory, observation))
    else:
        values.update(_hold(memory))
    values.update(_wheel_step(params, wheels, motor_time_constant, memory, observation.time,
                              values["translational_command"], values["rotational_command"],
                              observation.measured_wheel_speeds,
                              values.pop("roller_move", False)))
    decision = values.pop("decision", None)
    kept = {name: np.asarray(value, dtype=float) for name, value in values.items()
            if getattr(memory, name) is not None}
    return dataclasses.replace(memory, **kept), decision


def observe_scene(params: FpmParams, scene: PlanarScene, X_WR, goal_W, time: float = 0.0,
                  robot_state=None, measured_wheel_speeds=None) -> Observation:
    """What the Drake sensors would give a robot at ``X_WR = (x, y, θ)`` in a
    planar scene at ``time``: the scan and the detected circles
    (:func:`~fpm_drake.fpm.planar_scene.range_scan`,
    :func:`~fpm_drake.fpm.planar_scene.detect_obstacles`), the robot standing
    unless ``robot_state`` is given, the wheels still unless measured."""
    X_WR = np.asarray(X_WR, dtype=float)
    directions = direction_grid(params.num_directions)
    a = params.translational.sensing_range
    scan = range_scan(scene, X_WR, directions, a)
    scan.stamp = time
    return Observation(
        time=time,
        robot_state=(np.concatenate([X_WR[:3], np.zeros(3)]) if robot_state is None
                     else np.asarray(robot_state, dtype=float)),
        goal=np.asarray(goal_W, dtype=float), scan=scan,
        obstacles=detect_obstacles(scene, X_WR, a, scan, directions),
        measured_wheel_speeds=(np.zeros(len(WheelSpeeds._fields))
                               if measured_wheel_speeds is None
                               else np.asarray(measured_wheel_speeds, dtype=float)))


def decide_in_scene(params: FpmParams, scene: PlanarScene, X_WR, goal_W,
                    wheels: OmniWheelParams | None = None,
                    motor_time_constant: float = 0.0) -> FpmDecision:
    """The first control step of a robot standing at ``X_WR = (x, y, θ)`` in
    a planar scene with the goal ``goal_W = (x, y, θ)``, sensed as the Drake
    sensors sense it: the closed loop's step at t = 0
    (:func:`step_with_decision` from :meth:`ControllerMemory.initial`) for a
    robot with these ``wheels`` (default: :class:`OmniWheelParams`' values) and
    drive lag. The decision carries the step's commands
    (:attr:`FpmDecision.memory`)."""
    backend.note_fallback()
    X_WR = np.asarray(X_WR, dtype=float)
    observation = observe_scene(params, scene, X_WR, goal_W)
    memory, decision = step_with_decision(params, wheels or OmniWheelParams(),
                                          ControllerMemory.initial(params.num_directions),
                                          observation, motor_time_constant)
    if decision is None:
        raise ParameterError(f"the pose {tuple(X_WR)} and the goal {tuple(goal_W)} must be "
                             f"finite")
    return dataclasses.replace(decision, memory=memory)


def goal_reached(robot_state, goal, position_tolerance: float, heading_tolerance: float,
                 controls_heading: bool = True) -> bool:
    """Within the position tolerance of the goal and, if the heading is
    controlled (not Method I), within the heading tolerance too."""
    distance = math.hypot(goal[0] - robot_state[0], goal[1] - robot_state[1])
    heading_error = abs(wrap_angle(float(goal[2]) - float(robot_state[2])))
    return distance <= position_tolerance and (not controls_heading
                                               or heading_error <= heading_tolerance)


def goal_in_robot_frame(robot_state, goal) -> tuple[np.ndarray, float]:
    """(p_RG, goal heading relative to the robot) from world-frame vectors:
    p_RG = R_WRᵀ(p_WG − p_WR) (the scalar form of
    :func:`fpm_drake.fpm.planar_scene.world_to_robot`)."""
    state, target = RobotState(*robot_state), Goal(*goal)
    c, s = math.cos(state.theta), math.sin(state.theta)
    d_x, d_y = float(target.x) - float(state.x), float(target.y) - float(state.y)
    return (np.array([c * d_x + s * d_y, c * d_y - s * d_x]),
            wrap_angle(float(target.theta) - float(state.theta)))


def _hold(memory: ControllerMemory) -> dict:
    """A NaN or infinite pose or goal: nothing can be decided; zero speeds."""
    translational = TranslationalCommand(*memory.translational_command)._replace(v_x=0.0,
                                                                                  v_y=0.0)
    rotational = RotationalCommand(*memory.rotational_command)._replace(omega=0.0)
    stopped = as_vector(SafetyStatus(status=float(STOPPED_INVALID_INPUT), scale=0.0))
    return {"translational_command": as_vector(translational),
            "rotational_command": as_vector(rotational),
            "translational_safety": stopped, "rotational_safety": stopped}


def _decide(params: FpmParams, wheels: OmniWheelParams, tau: float, memory: ControllerMemory,
            observation: Observation) -> dict:
    p = params
    robot_state, goal, scan = observation.robot_state, observation.goal, observation.scan
    state = RobotState(*robot_state)
    theta = float(state.theta)
    obstacles = observation.obstacles
    tracks = observation.tracks
    # The tracks the tracking rules below act on: none unless one is another
    # robot or moves (each rule would find nothing to act on).
    live = tracks if tracks is not None and tracks.dynamic(p.tracking) else None
    v_robot_W = (float(state.v_x), float(state.v_y))
    seen = obstacles
    if live is not None:
        p_future, r_future = predicted_obstacles(live, robot_state, v_robot_W,
                                                 p.tracking, p.capsule.reach)
        if len(r_future):
            seen = DetectedObstacles(np.vstack([obstacles.p_RQ, p_future]),
                                     np.concatenate([obstacles.radii, r_future]),
                                     obstacles.num_circles, obstacles.stamp)
    p_RG, goal_heading_R = goal_in_robot_frame(robot_state, goal)
    p_RG_rotation = p_RG
    # Another robot met that the robot passes only side-on and with less
    # than d_s: the d_s both can keep (None: not so).
    shared = _passing_safety_distance(p, live, robot_state, scan, p_RG)
    passing = shared is not None
    keep = shared if passing else p.translational.safety_distance
    if live is not None:
        # Keep right, where there is room on the right (pressed against a
        # wall, the shifted target only holds the robot there).
        shift = passing_offset(live, robot_state, p_RG, p.tracking)
        if shift.any() and _room_on_the_right(p, scan, p_RG, keep)[1] >= MAKE_ROOM_MIN:
            p_RG = p_RG + shift
    now = observation.time
    fault = sensor_fault(scan.stamp, scan.valid_fraction, now, p.safety) \
        if p.safety.enabled else OK

    # Translation, eqs. (4)–(15), then the governor.
    held_t = TranslationalCommand(*memory.translational_command)
    # Something in sight moves: every notch is for ever (eq. 6).
    for_ever = live is not None and movers_in_sight(live, robot_state, p.tracking,
                                                    p.translational.sensing_range)
    # The notches keep d_s, or what the pose path keeps where that is less
    # (not while a mover is in sight: the map does not show it).
    # Passing another robot side-on, the notches keep the shared d_s.
    p_notch = p if for_ever else _with_safety_distance(
        p, notch_safety_distance(p, observation.planned_clearance))
    if passing:
        p_notch = _with_safety_distance(p, min(keep, p_notch.translational.safety_distance))
    translational = translational_decision(p_notch, seen.p_RQ, seen.radii, p_RG,
                                           _in_robot_frame(held_t.direction, theta),
                                           applies(p), for_ever)
    direction, v_x, v_y = translational.phi_out, *translational.velocity_R
    evading, own = False, OK
    # A seized wheel stopped the robot: it moves only to evade, along the
    # seized wheel's rollers (the twists that leave that wheel still).
    seized = _seized_wheel(memory)
    directions = EVASION_DIRECTIONS
    if seized is not None:
        # It stands still (the FPM's move is not made) and can move only
        # along the seized wheel's rollers.
        directions, v_x, v_y = _roller_directions(wheels, seized), 0.0, 0.0
    evasive_move, boxed_in, risk, blind_view = False, False, math.inf, None
    if tracks is not None:
        if fault == OK:
            view, known, evading_status = scan.ranges, tracks, EVADING
        else:
            # It cannot see (frozen or blind) and stands, but still evades
            # what it tracked: each mover predicted on at its last
            # velocity, the last good scan carried to where it is now.
            blind_view = _blind_view(memory, robot_state)
            v_x = v_y = 0.0
            view, known, evading_status = (blind_view, coast(tracks, now,
                                                             p.tracking.blind_growth),
                                           EVADING_BLIND)
        evasion = None if view is None or live is None else _evasion(
            p, known, robot_state, view, theta, v_x, v_y, directions,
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
            aside = (None if live is None
                     else _room_step(p, live, robot_state, scan, p_RG_rotation, keep))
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
    coast_R = ((c * v_x_W + s * v_y_W) * tau, (-s * v_x_W + c * v_y_W) * tau)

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
                stopped_steps = float(memory.stopped_steps[0]) + 1.0
                slide = None
                if stopped_steps * p.control_period >= JAM_TIME:
                    slide = _slide(p, scan.ranges, direction, math.hypot(v_x, v_y),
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
        "translational_command": as_vector(TranslationalCommand(
            v_x=scale * v_x, v_y=scale * v_y, phi_out=direction, v_out=translational.v_out,
            direction=wrap_angle(theta + direction))),
        "translational_safety": as_vector(SafetyStatus(status=float(status), scale=scale)),
        # A seized-wheel robot's roller move (the wheel step lets only that through).
        "roller_move": evasive_move and seized is not None and scale > 0.0,
    }
    if fault == OK:
        values["last_sight"] = np.concatenate([scan.X_WR[:3], scan.ranges])

    # Passage alignment (ours), from the same translational decision.
    held_a = AlignmentStatus(*memory.alignment)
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
    values["alignment"] = as_vector(AlignmentStatus(
        aligning=float(new.aligning), side=float(new.side),
        narrow_direction=(wrap_angle(theta + alignment.narrow_direction)
                          if math.isfinite(alignment.narrow_direction) else math.nan),
        target_heading=(math.nan if alignment.target_R is None
                        else wrap_angle(theta + alignment.target_R)),
        entry_x=entry[0], entry_y=entry[1]))

    # Rotation, eqs. (16)–(20), then the governor; the desired heading
    # passage alignment's where the heading plan admits it, else the
    # plan's, else the usual one.
    held_r = RotationalCommand(*memory.rotational_command)
    target_R = alignment.target_R
    # A mover in sight (not another robot): the map the plan was made on does
    # not show it, and the heading is the reactive laws' (eqs. 16-20).
    mover_near = live is not None and movers_in_sight(
        live, robot_state, p.tracking, p.translational.sensing_range, robots=False)
    if observation.planned_heading is not None and not mover_near:
        planned_R = _in_robot_frame(observation.planned_heading,
                                    theta)
        if planned_R is not None and (
                target_R is None or not observation.admissible_headings[
                    heading_bin(theta + target_R)]):
            target_R = planned_R
    if passing:
        # Side-on to the way, where the plan admits that heading.
        side_on = _side_on(p_RG_rotation)
        if (observation.admissible_headings is None
                or observation.admissible_headings[heading_bin(theta + side_on)]):
            target_R = side_on
    rotational = rotational_decision(p, scan.ranges, p_RG_rotation, goal_heading_R,
                                     _in_robot_frame(held_r.target_heading, theta),
                                     target_R, float(held_r.omega))
    omega, status = rotational.omega, OK
    if evading and omega != 0.0:
        # The evasive direction was chosen for the capsule at its current
        # heading; a turn now would sweep its ends toward the mover (the
        # governor judges the scan as if it stood still).
        omega, status = 0.0, ROTATION_HELD
    elif boxed_in and omega != 0.0 and _turn_toward_mover(p, tracks, robot_state,
                                                               omega, v_x, v_y, risk):
        omega, status = 0.0, ROTATION_HELD
    if p.safety.enabled and omega != 0.0:
        status = fault
        # This step's turn and move and the coast after them.
        turn = omega * p.control_period + float(state.omega) * tau
        if status == OK and not rotation_allowed(p.capsule, scan.ranges, turn, p.safety,
                                                 step_R(scale), returns):
            status = ROTATION_HELD
        if status != OK:
            omega = 0.0
    values["rotational_command"] = as_vector(RotationalCommand(
        omega=omega, phi_ori=rotational.phi_ori,
        target_heading=wrap_angle(theta + rotational.phi_ori),
        desired_heading=wrap_angle(theta + rotational.heading)))
    values["rotational_safety"] = as_vector(SafetyStatus(
        status=float(status), scale=1.0 if omega == rotational.omega else 0.0))
    values["decision"] = FpmDecision(translational, rotational, alignment)
    if memory.translational_mu_mix is not None:
        for name, pmf in zip(PMF_OUTPUTS, (
                translational.mu_goal, translational.mu_obstacle, translational.mu_mix,
                rotational.mu_goal, rotational.mu_obstacle, rotational.mu_mix,
                rotational.h)):
            values[name] = pmf
    return values


def _seized_wheel(memory: ControllerMemory) -> int | None:
    """The index of the wheel found seized (the robot stopped), or None."""
    status = ActuatorStatus(*memory.actuator_status)
    if int(status.response) != STOPPED or int(status.failed_wheel) == 0:
        return None
    return int(status.failed_wheel) - 1


def _roller_directions(wheels: OmniWheelParams, wheel: int) -> np.ndarray:
    """The two robot-frame directions of translation that leave ``wheel``
    still (eq. 23's row of that wheel is zero along them): along its
    rollers."""
    row = _wheel_row(wheels, wheel)
    along = math.atan2(row[0], -row[1])
    return np.array([along, wrap_angle(along + math.pi)])


def _wheel_row(wheels: OmniWheelParams, wheel: int) -> np.ndarray:
    """The Jacobian's row of ``wheel`` (eq. 23's for the paper's layout): its
    speed per unit of twist."""
    return wheels.jacobian[wheel]


def _turn_toward_mover(params: FpmParams, tracks, robot_state, omega: float, v_x: float,
                       v_y: float, now: float) -> bool:
    """Whether turning at ``omega`` for the evasion horizon, while moving at
    (v_x, v_y) (robot frame), brings the capsule nearer a mover than
    ``now``, the least predicted clearance without turning
    (:func:`fpm_drake.fpm.tracking.strike_risk` at the turned heading)."""
    p = params
    theta = float(robot_state[2])
    v_W = vectors_to_world((v_x, v_y), theta)
    turned = (float(robot_state[0]), float(robot_state[1]),
              theta + omega * p.tracking.evade_horizon)
    after, _ = strike_risk(p.capsule, tracks, turned, v_W, p.tracking)
    return after < now


def _blind_view(memory: ControllerMemory, robot_state) -> np.ndarray | None:
    """The last scan seen without a sensor fault as it would read from
    ``robot_state``'s pose (:func:`fpm_drake.fpm.planar_scene.ranges_seen_from`);
    None before the first."""
    sight = memory.last_sight
    if not math.isfinite(sight[0]):
        return None
    return ranges_seen_from(sight[3:], sight[:3], robot_state[:3])


def _evasion(params: FpmParams, tracks, robot_state, ranges, theta: float, v_x: float, v_y: float,
             directions=EVASION_DIRECTIONS, less_room: bool = False) -> tuple | None:
    """None if no mover is predicted to come within ``evade_margin`` of the
    capsule moving at the FPM's velocity; else (direction, speed) of the
    evasive move (robot frame), or (None, the least predicted clearance at
    the FPM's velocity) when no move beats standing still (``less_room``:
    see :func:`fpm_drake.fpm.tracking.evasive_direction`)."""
    p = params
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


def _slide(params: FpmParams, ranges, direction: float, speed: float, coast_R, returns=None):
    """(direction, speed, scale) of the move nearest ``direction`` (robot
    frame, SLIDE_OFFSETS either way) that the governor lets through — its
    sector clear of the stop clearance (:func:`fpm_drake.fpm.safety.translation_scale`)
    and the exact swept test of the step and the coast ``coast_R`` after it
    passed (:func:`fpm_drake.fpm.safety.motion_allowed`; ``returns``, the
    ranges' :func:`fpm_drake.fpm.safety.scan_returns`, if made) — at the
    FPM's speed and that sector's scale; None if none."""
    p = params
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


def _room_step(params: FpmParams, tracks, robot_state, scan, p_RG, keep: float
               ) -> tuple[float, float] | None:
    """(direction, speed), robot frame: the step aside to the right of the
    way to ``p_RG`` when another robot is met too close across the way to
    pass (:func:`fpm_drake.fpm.tracking.room_to_pass`) and there is room
    on the right (the capsule's clearance there beyond ``keep`` [m] and
    ``room_margin``, :func:`fpm_drake.fpm.safety.sector_clearance`); else
    None. Both robots keep right: each makes half the room."""
    p = params
    met = met_agent(tracks, robot_state, p_RG, p.tracking)
    d_s = p.translational.safety_distance
    if met is None or room_to_pass(p.capsule, met, p_RG, d_s) <= 0.0:
        return None
    right, room = _room_on_the_right(p, scan, p_RG, keep)
    if room < MAKE_ROOM_MIN:
        return None
    return right, min(p.translational.v_max, room / MAKE_ROOM_TIME)


def _passing_safety_distance(params: FpmParams, tracks, robot_state, scan, p_RG
                             ) -> float | None:
    """[m] the d_s kept while passing another robot side-on, or None.

    Another robot met on the way to ``p_RG`` or being passed beside it
    (:func:`fpm_drake.fpm.tracking.met_agent`) that the capsule could not
    pass broadside keeping d_s (:func:`fpm_drake.fpm.tracking.room_to_pass`
    with the long axis across the way) is passed side-on, each robot
    stepping to its right. The d_s then kept is the largest d for which the
    room across the way holds three gaps of d (wall, the two robots, wall):
    the room on the robot's right side-on (its sector clearance, less
    ``room_margin``), the same taken for the other, and the gap between
    them now — at least ``passing_share``·d_s. None where d_s itself fits,
    or while a mover (not another robot) is in sight: its notch keeps d_s."""
    if tracks is None:
        return None
    p, capsule = params, params.capsule
    d_s = p.translational.safety_distance
    met = met_agent(tracks, robot_state, p_RG, p.tracking, beside=capsule.reach)
    if met is None:
        return None
    if room_to_pass(capsule, met, p_RG, d_s, broadside=True) <= 0.0:
        return None  # passed broadside
    if movers_in_sight(tracks, robot_state, p.tracking, p.translational.sensing_range,
                       robots=False):
        return None
    _, free = _free_on_the_right(p, scan, p_RG)
    if free is None:
        return None
    # Side-on the capsule's near side is max(CL, CR)·|u_x| further from the wall.
    across = abs(p_RG[0]) / math.hypot(p_RG[0], p_RG[1])
    room = free + max(capsule.left, capsule.right) * across - p.tracking.room_margin
    shared = (2.0 * room + lateral_distance(met, p_RG) - capsule.radius - met[1]) / 3.0
    if shared >= d_s:
        return None
    return max(shared, p.tracking.passing_share * d_s)


def _side_on(p_RG) -> float:
    """The smaller turn (robot frame) that brings the capsule's long axis
    along the way to ``p_RG``: its least extent across the way
    (:func:`fpm_drake.fpm.tracking.room_to_pass`)."""
    way = math.atan2(p_RG[1], p_RG[0])
    first, second = wrap_angle(way - 0.5 * math.pi), wrap_angle(way + 0.5 * math.pi)
    return first if abs(first) <= abs(second) else second


def _room_on_the_right(params: FpmParams, scan, p_RG, keep: float) -> tuple[float, float]:
    """(the direction at right angles to the right of the way to ``p_RG``,
    robot frame; how far [m] the robot can step that way keeping ``keep``
    [m] and ``room_margin``: the capsule's sector clearance there
    (:func:`fpm_drake.fpm.safety.sector_clearance`) less both, −inf where
    it cannot see)."""
    right, free = _free_on_the_right(params, scan, p_RG)
    if free is None:
        return right, -math.inf
    return right, free - keep - params.tracking.room_margin


def _free_on_the_right(params: FpmParams, scan, p_RG) -> tuple[float, float | None]:
    """(the direction at right angles to the right of the way to ``p_RG``,
    robot frame; the capsule's sector clearance [m] that way,
    :func:`fpm_drake.fpm.safety.sector_clearance`, None where it cannot see)."""
    right = wrap_angle(math.atan2(p_RG[1], p_RG[0]) - 0.5 * math.pi)
    return right, sector_clearance(params.capsule, scan.ranges, right,
                                   params.safety.sector_half_width)


def _wheel_step(params: FpmParams, wheels: OmniWheelParams, tau: float,
                memory: ControllerMemory, now: float, translational_command,
                rotational_command, measured, roller_move: bool = False) -> dict:
    """The memory's wheel fields after :func:`fpm_drake.fpm.wheel_step.wheel_step`
    for the step's commands (``roller_move``: the translational command is a
    seized-wheel robot's evasive move along that wheel's rollers)."""
    status = ActuatorStatus(*memory.actuator_status)
    translational = TranslationalCommand(*translational_command)
    wheels_now = wheel_step(
        wheels.jacobian, wheels.max_wheel_speed, params.control_period, tau, now,
        int(status.failed_wheel), int(status.response), memory.suspect_counts,
        memory.last_measured, memory.last_command, memory.command_before_last, measured,
        (translational.v_x, translational.v_y, RotationalCommand(*rotational_command).omega),
        roller_move)
    return {"wheel_speeds": wheels_now.wheel_speeds, "twist": wheels_now.twist,
            "saturation_scale": [wheels_now.scale],
            "actuator_status": as_vector(ActuatorStatus(failed_wheel=wheels_now.failed_wheel,
                                                        response=wheels_now.response)),
            "suspect_counts": wheels_now.suspect_counts,
            "last_command": wheels_now.wheel_speeds,
            "command_before_last": np.array(memory.last_command),
            "last_measured": np.array(measured)}


def _in_robot_frame(angle_W: float, theta: float) -> float | None:
    """A world-frame angle in the robot frame at heading ``theta``, or None if it
    is NaN (no previous decision, for the hysteresis)."""
    return None if math.isnan(angle_W) else wrap_angle(float(angle_W) - theta)
