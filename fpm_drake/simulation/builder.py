"""The closed-loop Diagram of a scenario: the world, each robot's sensors,
controllers and guidance, and the trajectory loggers."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from fpm_drake.controllers import FpmController, GoalSequencer
from fpm_drake.fpm import backend
from fpm_drake.fpm.heading_plan import plans_headings
from fpm_drake.fpm.parameters import FpmParams, GuidanceParams
from fpm_drake.fpm.planar_scene import PlanarScene
from fpm_drake.fpm.planner import cost_model_for
from fpm_drake.fpm.step import PMF_OUTPUTS
from fpm_drake.guidance import OccupancyMapper, PathGuidance, guidance_grid, known_grid, known_map
from fpm_drake.scenario import DriveSpec, GoalSpec
from fpm_drake.sensors import ObstacleTracker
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
    wheel_speed_names,
)
from fpm_drake.visualization import add_meshcat_visualization, look_at_scene
from fpm_drake.world import make_world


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


def log_columns(channel: str, num_wheels: int = len(WHEEL_SPEEDS)) -> list[str]:
    """The trajectory columns of a :data:`LOG_CHANNELS` or
    :data:`GUIDANCE_CHANNELS` channel (``wheel_speeds``: one per wheel)."""
    prefix, fields = {**LOG_CHANNELS, **GUIDANCE_CHANNELS}[channel]
    if channel == "wheel_speeds":
        fields = wheel_speed_names(num_wheels)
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
    robot = add_fpm_controllers(
        builder=builder, ports=RobotPorts.of_world(world_system, "robot"), robot=world.robots[0],
        config=NavigationConfig.of(scenario, params, scenario.goal, scenario.robot.drive,
                                   scenario.patrol, publish_pmfs=log_pmfs))
    for other, spec in zip(world.robots[1:], scenario.other_robots):
        add_fpm_controllers(
            builder=builder, ports=RobotPorts.of_world(world_system, other.setup.name),
            robot=other,
            prefix=f"{other.setup.name}_",
            config=NavigationConfig.of(scenario, scenario.fpm_params(other.capsule, spec.method),
                                       spec.goal, spec.drive))

    # Add the loggers.
    state = world_system.GetOutputPort("robot_state")
    loggers = _add_loggers(builder, world, world_system, robot, scenario, params, log_pmfs)

    # Add the visualization.
    visualizer = None
    if meshcat is not None:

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


@dataclass(frozen=True)
class NavigationConfig:
    """What one robot's navigation is built from.

    Attributes:
        params: its FPM parameters (with its capsule).
        guidance: the path guidance's parameters (``mode: none``: no guidance).
        goal: its goal.
        motor_time_constant: [s] its drive's first-order lag τ.
        patrol: waypoints (x, y, θ) after the goal, visited round and round.
        known_scene: the static obstacles, for ``guidance.mode: known``.
        publish_pmfs: the controller outputs its PMFs (for the decision figure).
    """

    params: FpmParams
    guidance: GuidanceParams
    goal: GoalSpec
    motor_time_constant: float = 0.0
    patrol: tuple = ()
    known_scene: PlanarScene | None = None
    publish_pmfs: bool = False

    @classmethod
    def of(cls, scenario, params: FpmParams, goal: GoalSpec, drive: DriveSpec, patrol=(),
           publish_pmfs: bool = False) -> NavigationConfig:
        """A robot's configuration in ``scenario``."""
        guidance = scenario.controller.guidance
        known = (scenario.world.planar_scene(0.0, moving=False) if guidance.mode == "known"
                 else None)
        return cls(params, guidance, goal, drive.motor_time_constant, tuple(patrol), known,
                   publish_pmfs)


@dataclass(frozen=True)
class RobotPorts:
    """The ports one robot's navigation reads and drives.

    Attributes:
        state: the base state [x, y, θ, ẋ, ẏ, θ̇] (world frame; signals.ROBOT_STATE).
        range_scan: the :class:`fpm_drake.fpm.planar_scene.RangeScan` output.
        obstacles: the detected obstacles output.
        wheel_speeds: the measured wheel speeds (one per wheel) output.
        wheel_speed_command: the wheel-speed command input.
    """

    state: object
    range_scan: object
    obstacles: object
    wheel_speeds: object
    wheel_speed_command: object

    @classmethod
    def of_world(cls, world_system, robot_name: str) -> RobotPorts:
        """A world diagram's ports ``<robot_name>_…`` (:func:`fpm_drake.world.make_world`)."""
        return cls(world_system.GetOutputPort(f"{robot_name}_state"),
                   world_system.GetOutputPort(f"{robot_name}_range_scan"),
                   world_system.GetOutputPort(f"{robot_name}_obstacles"),
                   world_system.GetOutputPort(f"{robot_name}_wheel_speeds"),
                   world_system.GetInputPort(f"{robot_name}_wheel_speed_command"))


def add_fpm_controllers(*, builder, ports: RobotPorts, robot, config: NavigationConfig,
                        prefix: str = "") -> RobotControllers:
    """The FPM controller, the goal source and, unless ``config.guidance.mode``
    is none, the path guidance of one robot (a :class:`fpm_drake.world.WorldRobot`),
    connected to its ``ports``; systems named ``<prefix>…``. The goal source
    is a constant, or a :class:`GoalSequencer` for a patrol."""
    params, goal_spec, patrol = config.params, config.goal, config.patrol
    state, scan, obstacles = ports.state, ports.range_scan, ports.obstacles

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
    mapper, guidance, fpm_goal = _add_guidance(builder, robot, prefix, config, scan, state,
                                               goal_output)

    # Add the FPM controller (both halves, the governor, eq. 23).
    heading_plan = guidance is not None and guidance.heads
    controller = builder.AddNamedSystem(f"{prefix}fpm_controller", FpmController(
        params, robot.wheels, config.motor_time_constant, publish_pmfs=config.publish_pmfs,
        planned_heading=heading_plan))
    builder.Connect(scan, controller.scan_input)
    builder.Connect(obstacles, controller.obstacles_input)
    builder.Connect(state, controller.robot_state_input)
    builder.Connect(fpm_goal, controller.goal_input)
    if heading_plan:
        builder.Connect(guidance.planned_heading_output, controller.planned_heading_input)
        builder.Connect(guidance.admissible_headings_output,
                        controller.admissible_headings_input)
    builder.Connect(ports.wheel_speeds, controller.measured_input)
    builder.Connect(controller.GetOutputPort("wheel_speeds"), ports.wheel_speed_command)

    # Add the tracker of moving obstacles (ours): the controller and the map
    # read its tracks.
    tracker = None
    if params.tracking.enabled:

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


def _add_guidance(builder, robot, prefix: str, config: NavigationConfig, scan, state,
                  goal_output):
    """(mapper, guidance, the FPM's goal port): the :class:`OccupancyMapper` and
    :class:`PathGuidance` of one robot, or (None, None, the goal) without
    guidance (``controller.guidance.mode: none``, or a method without rotation
    control, whose circle cannot use what the planner's narrow inflation opens)."""
    params, goal_spec, guidance_params = config.params, config.goal, config.guidance
    if guidance_params.mode == "none":
        return None, None, goal_output

    waypoints = ([robot.setup.start[:2], goal_spec.as_array()[:2]]
                 + [w[:2] for w in config.patrol])
    known = guidance_params.mode == "known"
    grid = guidance_grid(np.asarray(waypoints, dtype=float), guidance_params)
    static = config.known_scene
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
