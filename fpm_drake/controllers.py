"""The robot's controller and its goal sequencer as Drake LeafSystems.

Both are periodic discrete-update systems (sample and hold at the control
period, no direct feedthrough) whose outputs read only their discrete
state (the controller's: slices of its one memory vector). The
controller is a thin adapter: it reads its ports into an
:class:`~fpm_drake.fpm.step.Observation`, calls
:func:`~fpm_drake.fpm.step.control_step` and writes the
:class:`~fpm_drake.fpm.step.ControllerMemory` it returns into its state.
"""

from __future__ import annotations

import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from fpm_drake.fpm.heading_plan import HEADING_BINS
from fpm_drake.fpm.parameters import FpmParams, OmniWheelParams
from fpm_drake.fpm.step import (
    MEMORY_ONLY,
    PMF_OUTPUTS,
    ControllerMemory,
    Observation,
    control_step,
    goal_reached,
)
from fpm_drake.fpm.tracking import Tracks
from fpm_drake.sensors import declare_obstacles_input, declare_scan_input
from fpm_drake.signals import GOAL, ROBOT_STATE
from fpm_drake.timing import declare_step_timing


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


class FpmController(LeafSystem):
    """The robot's control step (:func:`fpm_drake.fpm.step.control_step`) as a
    periodic discrete update at the control rate.

    .. pydrake_system::

        name: FpmController
        input_ports:
        - range_scan
        - obstacles
        - robot_state
        - goal
        - measured_wheel_speeds
        - tracks (optional)
        - planned_heading (optional)
        - admissible_headings (optional)
        - planned_clearance (optional)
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
        - held
        - translational_mu_goal (optional)
        - translational_mu_obstacle (optional)
        - translational_mu_mix (optional)
        - rotational_mu_goal (optional)
        - rotational_mu_obstacle (optional)
        - rotational_mu_mix (optional)
        - rotational_h (optional)
        - held_pmfs (optional)

    The step's :class:`~fpm_drake.fpm.step.ControllerMemory` is the discrete
    state (one vector, each field a slice, in three state groups); every
    output is one of its fields, held between steps (sample and hold, no
    direct feedthrough), and an initialization event decides at t = 0.
    ``held`` is the held outputs' group as one vector (``held_layout``: each
    output's slice of it), ``held_pmfs`` the PMFs' (``pmf_layout``): state
    output ports, for loggers.
    ``tracks`` exists with ``tracking.enabled``, ``planned_heading``,
    ``admissible_headings`` and ``planned_clearance`` with
    ``planned_heading`` (the path guidance's heading plan; an unconnected
    ``planned_clearance`` leaves d_s as it is), the PMF outputs
    (:data:`~fpm_drake.fpm.step.PMF_OUTPUTS`, grade 1 until the first step)
    with ``publish_pmfs``. The vectors are the
    named vectors of :mod:`fpm_drake.signals`.
    """

    def __init__(self, params: FpmParams, wheels: OmniWheelParams,
                 motor_time_constant: float = 0.0, publish_pmfs: bool = False,
                 planned_heading: bool = False):
        super().__init__()
        self._params = params
        self._wheels = wheels
        self._tau = motor_time_constant
        n = params.num_directions
        self.scan_input = declare_scan_input(self, n)
        self.obstacles_input = declare_obstacles_input(self)
        self.robot_state_input = self.DeclareVectorInputPort("robot_state", len(ROBOT_STATE))
        self.goal_input = self.DeclareVectorInputPort("goal", len(GOAL))
        self.measured_input = self.DeclareVectorInputPort("measured_wheel_speeds",
                                                          wheels.num_wheels)
        self.tracks_input = None
        if params.tracking.enabled:
            self.tracks_input = self.DeclareAbstractInputPort("tracks",
                                                              AbstractValue.Make(Tracks()))
        self.planned_heading_input = self.admissible_headings_input = None
        self.planned_clearance_input = None
        if planned_heading:
            self.planned_heading_input = self.DeclareVectorInputPort("planned_heading", 1)
            self.admissible_headings_input = self.DeclareVectorInputPort("admissible_headings",
                                                                         HEADING_BINS)
            self.planned_clearance_input = self.DeclareVectorInputPort("planned_clearance", 1)
        initial = ControllerMemory.initial(n, keep_pmfs=publish_pmfs,
                                           num_wheels=wheels.num_wheels)
        # The memory is one vector, each field a slice of it, held as three
        # discrete state groups, each a run of whole fields: the held
        # outputs, what only the step reads, the PMFs (if kept). One read and
        # one write per group and step, whatever the number of fields; the
        # first and the last are state output ports too (``held``,
        # ``held_pmfs``), which the loggers read without a Python call.
        vectors = initial.vectors()
        self._memory_size = (n, publish_pmfs, wheels.num_wheels)
        memory_layout = ControllerMemory.layout(*self._memory_size)
        flat = np.concatenate(list(vectors.values()))
        self._groups = []  # (state group index, its slice of the memory vector)
        self.held_layout, self.pmf_layout = {}, {}
        for names, layout in (([f for f in vectors if f not in MEMORY_ONLY + PMF_OUTPUTS],
                               self.held_layout),
                              ([f for f in vectors if f in MEMORY_ONLY], None),
                              ([f for f in vectors if f in PMF_OUTPUTS], self.pmf_layout)):
            if not names:
                continue
            part = slice(memory_layout[names[0]].start, memory_layout[names[-1]].stop)
            assert sum(len(vectors[f]) for f in names) == part.stop - part.start
            group = self.DeclareDiscreteState(flat[part])
            self._groups.append((group, part))
            if layout is None:
                continue
            for name in names:
                field = memory_layout[name]
                layout[name] = slice(field.start - part.start, field.stop - part.start)
                self.DeclareVectorOutputPort(
                    name, field.stop - field.start, self._held_output(group, layout[name]),
                    prerequisites_of_calc={self.discrete_state_ticket(group)})
            self.DeclareStateOutputPort("held" if layout is self.held_layout else "held_pmfs",
                                        group)
        self._timing = declare_step_timing(self)
        self.DeclarePeriodicDiscreteUpdateEvent(params.control_period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)

    @property
    def params(self) -> FpmParams:
        return self._params

    def step_timing(self, context):
        """The :class:`fpm_drake.timing.StepTiming` of the updates made so far
        in ``context`` (this system's context)."""
        return self._timing.Eval(context)

    def observation(self, context) -> Observation:
        """The step's :class:`~fpm_drake.fpm.step.Observation`, from the inputs."""
        def optional(port):  # declared and connected (or fixed)
            return port is not None and port.HasValue(context)

        planned = optional(self.planned_heading_input)
        return Observation(
            time=context.get_time(),
            robot_state=self.robot_state_input.Eval(context),
            goal=self.goal_input.Eval(context),
            scan=self.scan_input.Eval(context),
            obstacles=self.obstacles_input.Eval(context),
            measured_wheel_speeds=self.measured_input.Eval(context),
            tracks=self.tracks_input.Eval(context) if optional(self.tracks_input) else None,
            planned_heading=(float(self.planned_heading_input.Eval(context)[0]) if planned
                             else None),
            admissible_headings=(self.admissible_headings_input.Eval(context) if planned
                                 else None),
            planned_clearance=(float(self.planned_clearance_input.Eval(context)[0])
                               if optional(self.planned_clearance_input) else None))

    def memory(self, context) -> ControllerMemory:
        """The held :class:`~fpm_drake.fpm.step.ControllerMemory`."""
        values = context.get_discrete_state()
        held = np.concatenate([values.value(group) for group, _ in self._groups])
        return ControllerMemory.from_vector(held, *self._memory_size)

    def _held_output(self, group: int, part: slice):
        def calc(context, output):
            output.SetFromVector(context.get_discrete_state().value(group)[part])
        return calc

    def _update(self, context, discrete_state):
        observation, memory = self.observation(context), self.memory(context)
        start = time.perf_counter()
        memory = control_step(self._params, self._wheels, memory, observation, self._tau)
        self._timing.Eval(context).record(context, start)
        held = memory.as_vector()
        for group, part in self._groups:
            discrete_state.set_value(group, held[part])
        return EventStatus.Succeeded()
