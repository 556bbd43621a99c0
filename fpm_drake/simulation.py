"""The closed loop: world + sensors + FPM controllers + wheel kinematics + base.

:func:`make_closed_loop` builds the Diagram (systems named, ports exported);
:func:`simulate` runs it with Drake's Simulator until the goal is reached, the
robot touches something, it makes no progress ("stuck") or the time limit,
and returns (and optionally writes) the trajectory and a summary.

    from fpm_drake.scenario import load_named_scenario
    from fpm_drake.simulation import make_closed_loop, simulate

    loop = make_closed_loop(load_named_scenario("paper_gap_method_2"))
    simulator = Simulator(loop.diagram)  # … or:
    result = simulate(load_named_scenario("paper_gap_method_2"), out_dir="out/gap")
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from fpm_drake.controllers import FpmController, GoalSequencer
from fpm_drake.export import RunResult, save_run, scenario_hash, scenario_yaml
from fpm_drake.fpm import backend
from fpm_drake.fpm.directions import wrap_angle
from fpm_drake.fpm.heading_plan import plans_headings
from fpm_drake.fpm.planar_scene import vectors_to_world
from fpm_drake.fpm.step import PMF_OUTPUTS, goal_reached
from fpm_drake.output.run_folder import RUN, check_file_target, check_target, is_own_replay
from fpm_drake.signals import (
    ACTUATOR_STATUS,
    ALIGNMENT_STATUS,
    GOAL,
    GUIDANCE_STATUS,
    ROBOT_STATE,
    ROTATIONAL_COMMAND,
    SAFETY_STATUS,
    TRANSLATIONAL_COMMAND,
    WHEEL_SPEEDS,
    Closest,
    GuidanceStatus,
    RobotState,
)
from fpm_drake.visualization import write_replay
from fpm_drake.world import make_world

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


@dataclass
class ClosedLoop:
    """A built closed loop and handles to its parts.

    Attributes:
        diagram: the Diagram named ``closed_loop``. Exported outputs:
            ``robot_state``, ``goal`` (the current goal), ``robot_clearance``,
            ``robot_closest`` (clearance and direction to the nearest
            geometry), ``wheel_speeds`` (the controller's commands),
            ``query_object``, and ``waypoints_reached`` on a patrol.
        world: the :class:`fpm_drake.world.World` inside it.
        controller: the main robot's :class:`fpm_drake.controllers.FpmController`.
        guidance: its :class:`fpm_drake.guidance.PathGuidance` (None without).
        loggers: name → VectorLogSink (see :data:`LOG_CHANNELS`).
        scenario: the scenario (with the method and mode it was built for).
        params: the FPM parameters the controller uses.
        visualizer: the MeshcatVisualizer, if built with a Meshcat.
        mapper: the guidance's :class:`fpm_drake.guidance.OccupancyMapper`
            (None without guidance).
        tracker: the main robot's :class:`fpm_drake.sensors.ObstacleTracker`
            (None without tracking).
    """

    diagram: object
    world: object
    controller: FpmController
    guidance: object
    loggers: dict
    scenario: object
    params: object
    visualizer: object = None
    mapper: object = None
    tracker: object = None


LOG_CHANNELS = {
    "robot_state": ("", ROBOT_STATE),
    "wheel_speeds": ("", WHEEL_SPEEDS),
    "clearance": ("", ("clearance",)),
    "translational_command": ("cmd_", TRANSLATIONAL_COMMAND),
    "rotational_command": ("cmd_", ROTATIONAL_COMMAND),
    "saturation_scale": ("", ("saturation_scale",)),
    "translational_safety": ("translational_safety_", SAFETY_STATUS),
    "rotational_safety": ("rotational_safety_", SAFETY_STATUS),
    "actuator_status": ("actuator_", ACTUATOR_STATUS),
    "alignment": ("alignment_", ALIGNMENT_STATUS),
}
GUIDANCE_CHANNELS = {
    "carrot": ("carrot_", GOAL),
    "guidance": ("guidance_", GUIDANCE_STATUS),
}
"""What the trajectory log holds: channel → (column prefix, the vector's fields
from :mod:`fpm_drake.signals`). The CSV's columns after ``t`` are the prefixed
fields in this order (:func:`log_columns`), then, with path guidance, those of
GUIDANCE_CHANNELS (the carrot the FPM heads for and the planner's status).
Wheel speeds are the motors' actual surface speeds [m/s], eq. (23) order."""
PMF_CHANNELS = PMF_OUTPUTS


def log_columns(channel: str) -> list[str]:
    """The trajectory columns of a :data:`LOG_CHANNELS` or
    :data:`GUIDANCE_CHANNELS` channel."""
    prefix, fields = {**LOG_CHANNELS, **GUIDANCE_CHANNELS}[channel]
    return [prefix + name for name in fields]


def scenario_for(scenario, method: str | None = None, mode: str | None = None,
                 duration: float | None = None):
    """A copy of ``scenario`` with the method, simulation mode or duration
    replaced (:meth:`fpm_drake.scenario.Scenario.replaced`)."""
    return scenario.replaced(method=method, mode=mode, duration=duration)


@dataclass
class RobotControllers:
    """One robot's controller systems (see :func:`add_fpm_controllers`): the
    goal source and its ``goal`` output (the real goal), the FPM controller,
    and — with path guidance — the mapper and the planner whose carrot is the
    controller's goal."""

    goal: object
    goal_output: object
    controller: FpmController
    mapper: object = None
    guidance: object = None
    tracker: object = None


def make_closed_loop(scenario, method: str | None = None, mode: str | None = None,
                     log_pmfs: bool = True, meshcat=None) -> ClosedLoop:
    """Builds the closed loop for ``scenario`` as a Diagram named ``closed_loop``.

    Args:
        scenario: a :class:`fpm_drake.scenario.Scenario`.
        method: "capsule" or "circle" (default: the scenario's).
        mode: "plant" or "kinematic" (default: the scenario's).
        log_pmfs: also log every PMF at the control rate (for the decision
            figures); off for batch runs.
        meshcat: a Meshcat to draw the run in live (see
            :mod:`fpm_drake.visualization`; the offline replay is built from
            the log after the run, :func:`fpm_drake.visualization.write_replay`).
    """
    backend.note_fallback()
    scenario = scenario_for(scenario, method=method, mode=mode)
    builder = DiagramBuilder()

    # Add the world: plant, scene graph, obstacles, drives and sensors.
    world = make_world(scenario)
    world_system = builder.AddNamedSystem("world", world.diagram)

    # Add each robot's FPM controllers, wheel kinematics and goal.
    params = scenario.fpm_params(world.robots[0].capsule)
    robot = add_fpm_controllers(builder, world_system, world.robots[0], "", params,
                                scenario, scenario.goal, scenario.robot.drive, scenario.patrol,
                                publish_pmfs=log_pmfs)
    for other, spec in zip(world.robots[1:], scenario.other_robots):
        name = other.setup.name
        add_fpm_controllers(builder, world_system, other, f"{name}_",
                            scenario.fpm_params(other.capsule, spec.method), scenario,
                            spec.goal, spec.drive)

    # Add the loggers.
    state = world_system.GetOutputPort("robot_state")
    loggers = _add_loggers(builder, world, world_system, robot, scenario, params, log_pmfs)

    # Add the visualization.
    visualizer = None
    if meshcat is not None:
        from fpm_drake.visualization import add_meshcat_visualization, look_at_scene

        look_at_scene(meshcat, scenario)
        visualizer = add_meshcat_visualization(
            builder, world_system.GetOutputPort("query_object"), state,
            robot.controller.GetOutputPort("translational_command"),
            robot.controller.GetOutputPort("rotational_command"), params.capsule, meshcat)

    # Export the ports.
    builder.ExportOutput(state, "robot_state")
    builder.ExportOutput(robot.goal_output, "goal")
    if scenario.patrol:
        builder.ExportOutput(robot.goal.count_output, "waypoints_reached")
    builder.ExportOutput(world_system.GetOutputPort("robot_clearance"), "robot_clearance")
    builder.ExportOutput(world_system.GetOutputPort("robot_closest"), "robot_closest")
    builder.ExportOutput(robot.controller.GetOutputPort("wheel_speeds"), "wheel_speeds")
    builder.ExportOutput(world_system.GetOutputPort("query_object"), "query_object")
    for other in world.robots[1:]:
        name = other.setup.name
        builder.ExportOutput(world_system.GetOutputPort(f"{name}_state"), f"{name}_state")
        builder.ExportOutput(world_system.GetOutputPort(f"{name}_clearance"),
                             f"{name}_clearance")
    diagram = builder.Build()
    diagram.set_name("closed_loop")
    return ClosedLoop(diagram, world, robot.controller, robot.guidance, loggers, scenario,
                      params, visualizer, robot.mapper, robot.tracker)


def _add_loggers(builder, world, world_system, robot: RobotControllers, scenario, params,
                 log_pmfs: bool) -> dict:
    """Loggers of :data:`LOG_CHANNELS` (the main robot), the other robots'
    states, the moving obstacles and, with ``log_pmfs``, every PMF."""
    period = scenario.simulation.log_period
    sources = {
        "robot_state": world_system.GetOutputPort("robot_state"),
        "wheel_speeds": world_system.GetOutputPort("robot_wheel_speeds"),
        "clearance": world_system.GetOutputPort("robot_clearance"),
        "translational_command": robot.controller.GetOutputPort("translational_command"),
        "rotational_command": robot.controller.GetOutputPort("rotational_command"),
        "saturation_scale": robot.controller.GetOutputPort("saturation_scale"),
        "translational_safety": robot.controller.GetOutputPort("translational_safety"),
        "rotational_safety": robot.controller.GetOutputPort("rotational_safety"),
        "actuator_status": robot.controller.GetOutputPort("actuator_status"),
        "alignment": robot.controller.GetOutputPort("alignment"),
    }
    if robot.guidance is not None:
        sources["carrot"] = robot.guidance.carrot_output
        sources["guidance"] = robot.guidance.status_output
    loggers = {name: LogVectorOutput(port, builder, publish_period=period)
               for name, port in sources.items()}
    for other in world.robots[1:]:
        name = other.setup.name
        loggers[f"{name}_state"] = LogVectorOutput(world_system.GetOutputPort(f"{name}_state"),
                                                   builder, period)
    if world.diagram.HasOutputPort("moving_obstacle_positions"):
        loggers["moving_obstacles"] = LogVectorOutput(
            world_system.GetOutputPort("moving_obstacle_positions"), builder, period)
    if log_pmfs:
        for name in PMF_CHANNELS:
            loggers[name] = LogVectorOutput(robot.controller.GetOutputPort(name),
                                            builder, params.control_period)
    for system_name, logger in loggers.items():
        logger.set_name(f"log_{system_name}")
    return loggers


def add_fpm_controllers(builder, world_system, robot, prefix: str, params, scenario,
                        goal_spec, drive, patrol=(), publish_pmfs: bool = False
                        ) -> RobotControllers:
    """The FPM controller, the goal source and, unless
    ``controller.guidance.mode`` is none, the path guidance of one robot
    (a :class:`fpm_drake.world.WorldRobot`), connected to the world's ports
    ``<robot name>_…``; systems named ``<prefix>…``. The goal source is a
    constant, or a :class:`GoalSequencer` for a patrol."""
    robot_name = robot.setup.name
    state = world_system.GetOutputPort(f"{robot_name}_state")
    scan = world_system.GetOutputPort(f"{robot_name}_range_scan")
    obstacles = world_system.GetOutputPort(f"{robot_name}_obstacles")

    # Add the goal source.
    if patrol:
        goal = builder.AddNamedSystem(f"{prefix}goal", GoalSequencer(
            [goal_spec.as_array(), *patrol], goal_spec.position_tolerance,
            goal_spec.heading_tolerance, params.rotational.enabled, params.control_period))
        builder.Connect(state, goal.robot_state_input)
        goal_output = goal.goal_output
    else:
        goal = builder.AddNamedSystem(f"{prefix}goal",
                                      ConstantVectorSource(goal_spec.as_array()))
        goal_output = goal.get_output_port()

    # Add the path guidance: its carrot is the FPM's goal.
    mapper, guidance, fpm_goal = _add_guidance(builder, robot, prefix, params, scenario,
                                               goal_spec, patrol, scan, state, goal_output)

    # Add the FPM controller (both halves, the governor, eq. 23).
    heading_plan = guidance is not None and guidance.heads
    controller = builder.AddNamedSystem(f"{prefix}fpm_controller", FpmController(
        params, robot.wheels, drive.motor_time_constant, publish_pmfs=publish_pmfs,
        planned_heading=heading_plan))
    builder.Connect(scan, controller.scan_input)
    builder.Connect(obstacles, controller.obstacles_input)
    builder.Connect(state, controller.robot_state_input)
    builder.Connect(fpm_goal, controller.goal_input)
    if heading_plan:
        builder.Connect(guidance.planned_heading_output, controller.planned_heading_input)
        builder.Connect(guidance.admissible_headings_output,
                        controller.admissible_headings_input)
    builder.Connect(world_system.GetOutputPort(f"{robot_name}_wheel_speeds"),
                    controller.measured_input)
    builder.Connect(controller.GetOutputPort("wheel_speeds"),
                    world_system.GetInputPort(f"{robot_name}_wheel_speed_command"))

    # Add the tracker of moving obstacles (ours): the controller and the map
    # read its tracks.
    tracker = None
    if params.tracking.enabled:
        from fpm_drake.sensors import ObstacleTracker

        tracker = builder.AddNamedSystem(f"{prefix}obstacle_tracker", ObstacleTracker(
            params.tracking, params.num_directions, params.translational.sensing_range,
            params.control_period,
            params.safety.min_valid_fraction if params.safety.enabled else 0.0))
        builder.Connect(obstacles, tracker.obstacles_input)
        builder.Connect(scan, tracker.scan_input)
        builder.Connect(tracker.tracks_output, controller.tracks_input)
        if mapper is not None and mapper.tracks_input is not None:
            builder.Connect(tracker.tracks_output, mapper.tracks_input)
        if guidance is not None and guidance.tracks_input is not None:
            builder.Connect(tracker.tracks_output, guidance.tracks_input)
    return RobotControllers(goal, goal_output, controller, mapper, guidance, tracker)


def _add_guidance(builder, robot, prefix: str, params, scenario, goal_spec, patrol, scan,
                  state, goal_output):
    """(mapper, guidance, the FPM's goal port): the :class:`OccupancyMapper` and
    :class:`PathGuidance` of one robot, or (None, None, the goal) without
    guidance (``controller.guidance.mode: none``, or a method without rotation
    control, whose circle cannot use what the planner's narrow inflation opens)."""
    guidance_params = scenario.controller.guidance
    if guidance_params.mode == "none":
        return None, None, goal_output
    from fpm_drake.fpm.planner import cost_model_for
    from fpm_drake.guidance import (
        OccupancyMapper,
        PathGuidance,
        guidance_grid,
        known_grid,
        known_map,
    )

    waypoints = [robot.setup.start[:2], goal_spec.as_array()[:2]] + [w[:2] for w in patrol]
    known = guidance_params.mode == "known"
    grid = guidance_grid(np.asarray(waypoints, dtype=float), guidance_params)
    static = scenario.world.planar_scene(0.0, moving=False) if known else None
    if known:
        # A known map covers the static obstacles too (a sensed map grows as the
        # robot sees them): the way may leave the start and goal's surroundings.
        grid = known_grid(grid, static, guidance_params)
    prior = known_map(static, grid) if known else None
    translational = params.translational
    mapper = builder.AddNamedSystem(f"{prefix}occupancy_mapper", OccupancyMapper(
        grid, prior, sensed=not known, period=guidance_params.map_period,
        num_beams=params.num_directions, max_range=translational.sensing_range,
        tracking=params.tracking, guidance=guidance_params))
    heading_capsule = params.capsule if (guidance_params.heading_plan
                                         and plans_headings(params)) else None
    planner = builder.AddNamedSystem(f"{prefix}path_guidance", PathGuidance(
        guidance_params, cost_model_for(params.capsule, translational.safety_distance,
                                        guidance_params),
        params.control_period, goal_spec.as_array(), heading_capsule,
        translational.safety_distance, tracks=params.tracking.enabled,
        sensing_range=translational.sensing_range))
    builder.Connect(scan, mapper.scan_input)
    builder.Connect(mapper.occupancy_output, planner.occupancy_input)
    builder.Connect(state, planner.robot_state_input)
    builder.Connect(goal_output, planner.goal_input)
    return mapper, planner, planner.carrot_output


def closing_speed_bound(loop: ClosedLoop) -> float:
    """[m/s] an upper bound on how fast any point of the robot's body and any
    obstacle can approach each other: the wheels' speed limit over the
    smaller of sin δ and cos δ (the fastest body speed eq. 23 allows), plus the
    fastest spin times the body's reach, plus the fastest other robot (the
    same bound with its own wheels) or moving obstacle."""
    from fpm_drake.robot_model import model_footprint

    def fastest_point(robot) -> float:
        wheels = robot.wheels
        body = wheels.max_wheel_speed / min(math.sin(wheels.gradient_angle),
                                            math.cos(wheels.gradient_angle))
        reach = float(np.max(np.hypot(*model_footprint(robot.setup.arm).T)))
        return body + wheels.max_wheel_speed / wheels.half_diagonal * reach

    robots = loop.world.robots
    movers = [max(math.hypot(*m.velocity), m.speed if m.waypoints else 0.0)
              for m in loop.scenario.world.moving_cylinders]
    others = [fastest_point(robot) for robot in robots[1:]]
    return fastest_point(robots[0]) + max(movers + others + [0.0])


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
        self._best_progress = math.inf
        self._best_time = 0.0
        self._penalties = 0.0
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
        detour round a wall is progress; what replans added to the path where
        the robot stood, ``news``, is left out) — plus HEADING_PROGRESS_WEIGHT
        times the heading error for a method that controls the heading."""
        distance = math.hypot(self._goal[0] - state[0], self._goal[1] - state[1])
        guidance = self._loop.guidance
        if guidance is not None and root_context is not None and not self._patrol:
            status = GuidanceStatus(guidance.status_output.Eval(
                guidance.GetMyContextFromRoot(root_context)))
            if status.penalties != self._penalties:
                # The planner gave up a route (it penalised where the robot was
                # held): progress is measured anew along the new one.
                self._penalties = float(status.penalties)
                self._best_progress = math.inf
            if status.has_path and status.remaining >= 0.0:
                # Along the path, less what replans added to it where the robot
                # stood (the map's news is neither progress nor a lack of it).
                distance = float(status.remaining) - float(status.news)
        if not self._controls_heading:
            return distance
        return distance + HEADING_PROGRESS_WEIGHT * abs(wrap_angle(self._goal[2] - state[2]))

    def __call__(self, root_context):
        t = root_context.get_time()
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
        state = self._state_port.Eval(root_context)
        if self._patrol:
            goal = self._goal_port.Eval(root_context)
            if not np.array_equal(goal, self._goal):  # the next waypoint: progress anew
                self._goal = np.array(goal)
                self._best_progress, self._best_time = math.inf, t
        elif goal_reached(state, self._goal, self._position_tolerance, self._heading_tolerance,
                          self._controls_heading):
            self.time_to_goal = t if self.time_to_goal is None else self.time_to_goal
            if others_there:
                self.outcome = "reached_goal"
                return EventStatus.ReachedTermination(system, f"goal reached at t = {t:.2f} s")
            self._best_time = t  # at its goal, waiting for the others: not stuck
            return EventStatus.Succeeded()
        progress = self.progress_measure(state, root_context)
        if progress < self._best_progress - self._stuck_progress:
            self._best_progress, self._best_time = progress, t
        elif self._stuck_time > 0.0 and t - self._best_time > self._stuck_time:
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


def _collect(loop: ClosedLoop, root_context) -> tuple[dict, dict]:
    logs = {name: logger.FindLog(root_context) for name, logger in loop.loggers.items()}
    times = logs["robot_state"].sample_times()
    trajectory = {"t": times}
    for name in [*LOG_CHANNELS, *(c for c in GUIDANCE_CHANNELS if c in logs)]:
        data = logs[name].data()
        for row, column in enumerate(log_columns(name)):
            trajectory[column] = data[row]
    for name in logs:
        if name.endswith("_state") and name != "robot_state":
            data = logs[name].data()
            robot = name.removesuffix("_state")
            for row, column in enumerate(("x", "y", "theta")):
                trajectory[f"{robot}_{column}"] = data[row]
    if "moving_obstacles" in logs:
        data = logs["moving_obstacles"].data()
        for i in range(data.shape[0] // 2):
            trajectory[f"moving_{i}_x"], trajectory[f"moving_{i}_y"] = data[2 * i], data[2 * i + 1]
    pmfs = {}
    if PMF_CHANNELS[0] in logs:
        pmfs["pmf_t"] = logs[PMF_CHANNELS[0]].sample_times()
        for name in PMF_CHANNELS:
            pmfs[name] = logs[name].data().T
    return trajectory, pmfs


def goal_errors(robot_state, goal_spec) -> dict:
    """How far the final pose is from the goal: distance [m], heading error
    [rad] and whether the robot stands at the goal *position* (within its
    tolerance) — a run can end "stuck" there, held off the goal heading."""
    state = RobotState(robot_state)
    distance = math.hypot(goal_spec.x - state.x, goal_spec.y - state.y)
    return {"goal_distance_m": float(distance),
            "goal_heading_error_rad": float(wrap_angle(goal_spec.theta - float(state.theta))),
            "at_goal_position": bool(distance <= goal_spec.position_tolerance)}


def path_length(x, y) -> float:
    return float(np.sum(np.hypot(np.diff(x), np.diff(y))))


def run_closed_loop(loop: ClosedLoop, progress_callback=None) -> RunResult:
    """Simulates a built closed loop until the monitor stops it or time runs out.

    Args:
        loop: from :func:`make_closed_loop`.
        progress_callback: called as ``f(t, duration)`` about every simulated
            second (e.g. to drive a progress bar).
    """
    scenario = loop.scenario
    duration = scenario.simulation.duration
    simulator = Simulator(loop.diagram)
    monitor = RunMonitor(loop)
    simulator.set_monitor(monitor)
    start = time.perf_counter()
    simulator.Initialize()
    t = 0.0
    while t < duration and monitor.outcome == "timeout":
        t = min(duration, t + 1.0)
        status = simulator.AdvanceTo(t)
        if progress_callback is not None:
            progress_callback(simulator.get_context().get_time(), duration)
        if status.reason() == status.ReturnReason.kReachedTerminationCondition:
            break
    wall_time = time.perf_counter() - start
    root_context = simulator.get_context()
    # One last log sample at the final time, so the trajectory ends where the run did.
    loop.diagram.ForcedPublish(root_context)
    trajectory, pmfs = _collect(loop, root_context)
    sim_time = root_context.get_time()
    final = loop.diagram.GetOutputPort("robot_state").Eval(root_context)
    text = scenario_yaml(scenario)
    summary = {
        "scenario": scenario.name,
        "scenario_sha256": scenario_hash(scenario, text),
        "method": scenario.method,
        "mode": scenario.simulation.mode,
        # Which implementation ran the FPM's kernels: "numpy" or "compiled"
        # (fpm_drake.fpm.backend); the trajectory is the same either way.
        "backend": backend.backend(),
        "outcome": monitor.outcome,
        "reached_goal": monitor.outcome == "reached_goal",
        "collided": bool(monitor.contacts),
        "stuck": monitor.outcome == "stuck",
        "timeout": monitor.outcome == "timeout",
        "time_to_goal_s": monitor.time_to_goal,
        "sim_time_s": sim_time,
        "wall_time_s": wall_time,
        "real_time_factor": sim_time / wall_time if wall_time > 0 else None,
        "path_length_m": path_length(trajectory["x"], trajectory["y"]),
        "min_clearance_m": monitor.min_clearance,
        "final_pose": [float(final[0]), float(final[1]), float(final[2])],
        "goal": scenario.goal.as_array().tolist(),
        **goal_errors(final, scenario.goal),
        "time_step_s": scenario.time_step(),
        "control_period_s": scenario.controller.control_period,
        "capsule": dataclasses.asdict(loop.params.capsule),
        "contact": monitor.contact,
        "waypoints_reached": (int(loop.diagram.GetOutputPort("waypoints_reached").Eval(
            root_context)[0]) if loop.scenario.patrol else None),
        "contact_cause": None if monitor.contact is None else monitor.contact["cause"],
        "contacts": len(monitor.contacts),
        "contacts_caused_by_robot": sum(c["cause"] == "robot" for c in monitor.contacts),
        # [s] when each other robot reached its goal (null: it did not).
        "other_robots_time_to_goal_s": monitor.others_time_to_goal,
        # The other robots away from their goals when the run ended (the main
        # robot may have waited at its own: then time_to_goal_s is set while
        # the outcome is not reached_goal).
        "other_robots_not_at_goal": [name for name, at in monitor.others_at_end.items()
                                     if not at],
        # Contacts of each other robot (with anything), counted at the control rate.
        "other_robots_contacts": monitor.others_contacts,
    }
    summary.update(_metrics(loop, summary, trajectory, root_context))
    return RunResult(summary, trajectory, pmfs, scenario, text)


def updates_at_control_steps(controller, others, period: float):
    """Per update of the controller (a :class:`fpm_drake.timing.StepTiming`),
    the summed durations [s] of the ``others``' updates (StepTimings, None for
    a system not there) made at the same control step: the rest of the
    robot's work then (the tracker's, the planner's, the map's every
    map_period). Matched by time, and at one time in order: the
    initialization updates at t = 0 go with each other, the first periodic
    ones with each other. None if there are no others."""

    def steps(times):
        count = {}
        for t in times:
            k = int(round(t / period))
            count[k] = count.get(k, -1) + 1
            yield k, count[k]

    index = {step: i for i, step in enumerate(steps(controller.times))}
    rest = None
    for recorded in others:
        if recorded is None:
            continue
        rest = [0.0] * len(controller.durations) if rest is None else rest
        for step, duration in zip(steps(recorded.times), recorded.durations):
            if step in index:
                rest[index[step]] += duration
    return rest


def _metrics(loop: ClosedLoop, summary: dict, trajectory: dict, root_context) -> dict:
    from fpm_drake.metrics import run_metrics
    from fpm_drake.robot_model import body_half_depth

    def timing(system):
        return system.step_timing(system.GetMyContextFromRoot(root_context))

    controller = timing(loop.controller)
    others = updates_at_control_steps(
        controller, [None if system is None else timing(system)
                     for system in (loop.tracker, loop.guidance, loop.mapper)],
        loop.scenario.controller.control_period)
    half_depth = body_half_depth(loop.scenario.robot.arm)
    return run_metrics(summary, trajectory, loop.scenario, controller.durations, half_depth,
                       others)


def simulate(scenario, out_dir=None, method: str | None = None, mode: str | None = None,
             duration: float | None = None, log_pmfs: bool = True,
             progress_callback=None, meshcat=None, html_path=None) -> RunResult:
    """Builds and runs a scenario; writes the run to ``out_dir`` if given.

    Args:
        scenario: a :class:`fpm_drake.scenario.Scenario`.
        out_dir: folder for trajectory.csv, trajectory.npz, summary.json and
            scenario.yaml (:func:`fpm_drake.export.save_run`): new, empty or a
            run folder the tool wrote, checked before the run.
        method, mode, duration: override the scenario's.
        log_pmfs: log every PMF (for the decision figure).
        progress_callback: ``f(t, duration)``, about once per simulated second.
        meshcat: show the run live in this Meshcat.
        html_path: write the offline replay page there, built from the log
            after the run (:func:`fpm_drake.visualization.write_replay`).
    """
    if out_dir is not None:
        check_target(out_dir, RUN)
    if html_path is not None:
        check_file_target(html_path, "html_path", is_own_replay)
    loop = make_closed_loop(scenario_for(scenario, method=method, mode=mode, duration=duration),
                            log_pmfs=log_pmfs, meshcat=meshcat)
    result = run_closed_loop(loop, progress_callback=progress_callback)
    if out_dir is not None:
        save_run(result, out_dir)
    if html_path is not None:
        write_replay(result, html_path)
    return result
