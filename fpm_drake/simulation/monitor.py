"""The run monitor: ends a run when the robots are at their goals, one touches
something, or none makes progress (stuck)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import EventStatus

from fpm_drake.fpm.directions import wrap_angle
from fpm_drake.fpm.planar_scene import vectors_to_world
from fpm_drake.fpm.step import goal_reached
from fpm_drake.signals import (
    Closest,
    GuidanceStatus,
    RobotState,
)
from fpm_drake.simulation.builder import ClosedLoop

OUTCOMES = ("reached_goal", "collided", "stuck", "timeout")
"""The values of summary.json's ``outcome`` (a run that has not ended otherwise
is a "timeout")."""


EXACT_CLEARANCE = 0.2
"""[m] the monitor evaluates the clearance after every step whenever it could be
below this; farther away, only as often as the fastest possible approach
(:func:`closing_speed_bound`) requires. The first contact is never missed and
the minimum clearance is exact whenever it is below this."""


CONTACT_SPEED_THRESHOLD = 0.02
"""[m/s, rad/s] below this the robot counts as at rest / not driving into a contact."""


HEADING_PROGRESS_WEIGHT = 0.5
"""[m/rad]: the stuck detector's progress measure is the distance to the goal
plus this times the heading error, so turning on the spot at the goal counts."""


@dataclass(frozen=True)
class ProgressReference:
    """What the stuck check keeps of the guidance's plans: the plan last seen
    (``plan``: its count and whether it had a path; None before the first),
    the distance to the goal measured then, and ``offset``, what the jumps
    of that distance at new plans add up to."""

    plan: tuple | None = None
    distance: float = 0.0
    offset: float = 0.0


def progress_along_plans(reference: ProgressReference, distance: float, plan: tuple
                         ) -> tuple[ProgressReference, float]:
    """(the reference after this check, the progress measure): ``distance``
    less the jumps it made at new plans.

    A new plan (a replan, a penalty, a path found or lost) is neither
    progress nor a lack of it: the measure goes on from where the old plan
    left it, so it never restarts, and a robot held in place is stuck
    whatever the guidance replans or penalises meanwhile; moving along a
    plan (a detour round a wall too) is progress."""
    offset = reference.offset
    if reference.plan is not None and plan != reference.plan:
        offset += distance - reference.distance
    return ProgressReference(plan, distance, offset), distance - offset


@dataclass(frozen=True)
class ProgressRecord:
    """The stuck check's last progress: the best measure, when it was made
    and the robot's pose (x, y, θ) then (None before the first)."""

    best: float = math.inf
    time: float = 0.0
    pose: tuple | None = None


def record_progress(record: ProgressRecord, t: float, measure: float, pose, step: float,
                    heading_weight: float | None) -> ProgressRecord:
    """The record after a check at time ``t``: new progress where the
    ``measure`` fell ``step`` below the best *and* the robot stands ``step``
    from where it last made progress (its distance plus ``heading_weight``
    times its turn; the turn not counted for None).

    The second condition is what keeps a robot rocking in place stuck: the
    measure's offsets at new plans (:func:`progress_along_plans`) take in
    the robot's own motion between two checks, so replans that come as it
    backs off ratchet the measure down while it goes nowhere. Without
    guidance the measure cannot fall by more than that motion (the same
    weight), so there the condition changes nothing."""
    x, y, theta = map(float, pose[:3])
    moved = math.inf
    if record.pose is not None:
        moved = math.hypot(x - record.pose[0], y - record.pose[1])
        if heading_weight is not None:
            moved += heading_weight * abs(wrap_angle(theta - record.pose[2]))
    if measure < record.best - step and moved >= step:
        return ProgressRecord(measure, t, (x, y, theta))
    return record


def closing_speed_bound(loop: ClosedLoop) -> float:
    """[m/s] an upper bound on how fast any point of the robot's body and any
    obstacle can approach each other: the fastest body speed the wheels allow
    (for eq. 23, v_max over the smaller of sin δ and cos δ), plus the fastest
    spin times the body's reach, plus the fastest other robot (the
    same bound with its own wheels) or moving obstacle."""

    def fastest_point(robot) -> float:
        wheels = robot.wheels
        reach = float(np.max(np.hypot(*robot.footprint.T)))
        return wheels.max_body_speed() + wheels.max_turn_rate() * reach

    robots = loop.world.robots
    movers = [max(math.hypot(*m.velocity), m.speed if m.waypoints else 0.0)
              for m in loop.scenario.world.moving_cylinders]
    others = [fastest_point(robot) for robot in robots[1:]]
    return fastest_point(robots[0]) + max(movers + others + [0.0])


_SUCCEEDED = EventStatus.Succeeded()


class RunMonitor:
    """The Simulator monitor: stops a run on goal, contact or lack of progress.

    The goal counts as reached within the goal's position and heading
    tolerances; for a method without rotation control (Method I) on position
    alone. Called after every simulator step. It records the minimum clearance seen
    at any step (the true body against the world, from Drake's signed
    distances), when the goal was reached, and why the run ended.
    """

    def __init__(self, loop: ClosedLoop):
        self._loop = loop
        self._state_port = loop.diagram.GetOutputPort("robot_state")
        self._clearance_port = loop.diagram.GetOutputPort("robot_clearance")
        self._goal_port = loop.diagram.GetOutputPort("goal")
        self._patrol = bool(loop.scenario.patrol)
        goal = loop.scenario.goal
        self._goal = goal.as_array()
        self._position_tolerance = goal.position_tolerance
        self._heading_tolerance = goal.heading_tolerance
        # Without rotation control (Method I) the heading cannot be steered:
        # the goal is then reached on position alone.
        self._controls_heading = loop.params.rotational.enabled
        simulation = loop.scenario.simulation
        self._stuck_time = simulation.stuck_time
        self._stuck_progress = simulation.stuck_progress
        self.outcome = "timeout"
        self.contact = None  # the first contact
        self.contacts = []  # every contact (a new one after the clearance was positive)
        self._in_contact = False
        self._stop_on_contact = simulation.stop_on_contact
        self.time_to_goal = None
        self.min_clearance = math.inf
        self._progress = ProgressRecord()
        self._reference = ProgressReference()  # the guidance's plans, for the measure
        # Contact is checked after every step; goal and progress at the
        # control rate (they change no faster).
        self._check_period = loop.params.control_period
        self._next_check = 0.0
        self._next_clearance_check = 0.0
        self._closing_speed = closing_speed_bound(loop)
        # The other robots (each with its own goal): the run is a success when
        # every robot has reached its goal; until then the robots at theirs wait.
        names = loop.scenario.robot_names()[1:]  # defaults filled in, as the world names them
        self._others = [(name, loop.diagram.GetOutputPort(f"{name}_state"),
                         loop.diagram.GetOutputPort(f"{name}_clearance"), spec.goal,
                         scenario_controls_heading(spec, loop))
                        for name, spec in zip(names, loop.scenario.other_robots)]
        self.others_time_to_goal = {name: None for name in names}
        # Whether each stood at its goal at the last check.
        self.others_at_end = {name: False for name in names}
        # Their contacts (with anything, the main robot included), counted at
        # the control checks: success means no contact of any robot.
        self.others_contacts = {name: 0 for name in names}
        self._others_in_contact = {name: False for name in names}

    def classify_contact(self, root_context) -> dict:
        """Who caused a contact: the velocity toward the obstacle, along the
        contact normal, of the robot's point nearest it — the capsule's point
        farthest along the normal, carried by the robot's translation and its
        rotation — decides. Above CONTACT_SPEED_THRESHOLD the robot drove or
        turned into it ("robot"); otherwise it was struck, at rest or while
        moving away ("struck_at_rest", "struck_moving_away")."""
        state = RobotState(self._state_port.Eval(root_context))
        closest = Closest(self._loop.diagram.GetOutputPort("robot_closest").Eval(root_context))
        u = np.array([closest.u_x, closest.u_y])
        capsule = self._loop.params.capsule
        ends_W = vectors_to_world(np.array([[0.0, capsule.left], [0.0, -capsule.right]]),
                                  float(state.theta))
        p_RC = ends_W[int(np.argmax(ends_W @ u))] + capsule.radius * u  # toward the contact
        v_C = (float(state.v_x) - float(state.omega) * p_RC[1],
               float(state.v_y) + float(state.omega) * p_RC[0])
        toward = float(v_C[0] * u[0] + v_C[1] * u[1])
        speed = float(math.hypot(state.v_x, state.v_y))
        moving = speed > CONTACT_SPEED_THRESHOLD or abs(state.omega) > CONTACT_SPEED_THRESHOLD
        if toward > CONTACT_SPEED_THRESHOLD:
            cause = "robot"
        elif moving:
            cause = "struck_moving_away"
        else:
            cause = "struck_at_rest"
        return {"cause": cause, "time_s": root_context.get_time(),
                "speed_toward_obstacle_m_s": toward, "speed_m_s": speed,
                "omega_rad_s": float(state.omega),
                "normal": [float(closest.u_x), float(closest.u_y)]}

    def progress_measure(self, state, root_context=None) -> float:
        """Distance to the goal — along the planned path when there is one (a
        detour round a wall is progress), its jumps at new plans left out
        (:func:`progress_along_plans`) — plus HEADING_PROGRESS_WEIGHT times
        the heading error for a method that controls the heading."""
        distance = math.hypot(self._goal[0] - state[0], self._goal[1] - state[1])
        guidance = self._loop.guidance
        if guidance is not None and root_context is not None and not self._patrol:
            status = GuidanceStatus(guidance.status_output.Eval(
                guidance.GetMyContextFromRoot(root_context)))
            along = bool(status.has_path and status.remaining >= 0.0)
            if along:
                distance = float(status.remaining)
            self._reference, distance = progress_along_plans(
                self._reference, distance, (float(status.replans), along))
        if not self._controls_heading:
            return distance
        return distance + HEADING_PROGRESS_WEIGHT * abs(wrap_angle(self._goal[2] - state[2]))

    def __call__(self, root_context):
        t = root_context.get_time()
        if t < self._next_clearance_check and t < self._next_check:
            # (Most plant steps: nothing is due.)
            self._in_contact = False
            return _SUCCEEDED
        system = self._loop.diagram
        clearance = math.inf
        if t >= self._next_clearance_check:
            clearance = float(self._clearance_port.Eval(root_context)[0])
            if clearance < self.min_clearance:
                self.min_clearance = clearance
            # Nothing can come closer than EXACT_CLEARANCE before the next check.
            self._next_clearance_check = t + max(0.0, clearance - EXACT_CLEARANCE) / \
                self._closing_speed - 1e-12
        if clearance <= 0.0:
            if not self._in_contact:
                contact = self.classify_contact(root_context)
                self.contacts.append(contact)
                self.contact = self.contact or contact
            self._in_contact = True
            if self._stop_on_contact:
                self.outcome = "collided"
                return EventStatus.ReachedTermination(system, f"contact at t = {t:.2f} s")
        else:
            self._in_contact = False
        if t < self._next_check:
            return EventStatus.Succeeded()
        self._next_check = t + self._check_period - 1e-9
        others_there = self._others_at_goals(root_context, t)
        state = self._state_port.Eval(root_context).tolist()
        if self._patrol:
            goal = self._goal_port.Eval(root_context)
            if not np.array_equal(goal, self._goal):  # the next waypoint: progress anew
                self._goal = np.array(goal)
                self._progress = ProgressRecord(time=t)
        elif goal_reached(state, self._goal, self._position_tolerance, self._heading_tolerance,
                          self._controls_heading):
            self.time_to_goal = t if self.time_to_goal is None else self.time_to_goal
            if others_there:
                self.outcome = "reached_goal"
                return EventStatus.ReachedTermination(system, f"goal reached at t = {t:.2f} s")
            # At its goal, waiting for the others: not stuck.
            self._progress = dataclasses.replace(self._progress, time=t)
            return EventStatus.Succeeded()
        self._progress = record_progress(
            self._progress, t, self.progress_measure(state, root_context), state,
            self._stuck_progress, HEADING_PROGRESS_WEIGHT if self._controls_heading else None)
        if self._stuck_time > 0.0 and t - self._progress.time > self._stuck_time:
            self.outcome = "stuck"
            return EventStatus.ReachedTermination(system, f"no progress for {self._stuck_time} s")
        return EventStatus.Succeeded()

    def _others_at_goals(self, root_context, t: float) -> bool:
        """Whether every other robot stands at its goal now (recording, at every
        check, when each first got there, and counting its contacts)."""
        for name, port, clearance, goal, controls_heading in self._others:
            touching = float(clearance.Eval(root_context)[0]) <= 0.0
            if touching and not self._others_in_contact[name]:
                self.others_contacts[name] += 1
            self._others_in_contact[name] = touching
            at = goal_reached(port.Eval(root_context), goal.as_array(), goal.position_tolerance,
                              goal.heading_tolerance, controls_heading)
            self.others_at_end[name] = at
            if at and self.others_time_to_goal[name] is None:
                self.others_time_to_goal[name] = t
        return all(self.others_at_end.values())


def scenario_controls_heading(spec, loop: ClosedLoop) -> bool:
    """Whether another robot's method steers its heading (not Method I), by
    that robot's own method, whatever the main robot's."""
    return loop.scenario.fpm_params(loop.params.capsule, spec.method).rotational.enabled
