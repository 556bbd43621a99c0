"""One robot's navigation software in a Diagram: :func:`add_fpm_controllers`.

The goal source (a constant or a patrol's :class:`fpm_drake.controllers.GoalSequencer`),
the path guidance (:class:`fpm_drake.guidance.OccupancyMapper` and
:class:`fpm_drake.guidance.PathGuidance`, whose carrot is the FPM's goal), the FPM
controller (:class:`fpm_drake.controllers.FpmController`: both halves, the governor,
eq. 23) and the tracker of moving obstacles, wired to the ports of a robot's hardware
(:class:`RobotPorts`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.primitives import ConstantVectorSource, Demultiplexer

from fpm_drake.controllers import FpmController, GoalSequencer
from fpm_drake.fpm.heading_plan import plans_headings
from fpm_drake.fpm.parameters import FpmParams, GuidanceParams
from fpm_drake.fpm.planar_scene import PlanarScene
from fpm_drake.fpm.planner import cost_model_for
from fpm_drake.guidance import OccupancyMapper, PathGuidance, guidance_grid, known_grid, known_map
from fpm_drake.scenario import GoalSpec
from fpm_drake.sensors import ObstacleTracker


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
        builder.Connect(guidance.planned_clearance_output, controller.planned_clearance_input)
    builder.Connect(ports.wheel_speeds, controller.measured_input)
    builder.Connect(held_output(builder, controller, "wheel_speeds", f"{prefix}wheel_command"),
                    ports.wheel_speed_command)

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


def held_output(builder, controller: FpmController, name: str, system_name: str):
    """The controller's held output ``name`` cut from its ``held`` state port by
    a Demultiplexer named ``system_name``: the same values as the output port
    of that name, read by C++ systems (the motors, at every step) without a
    Python call."""
    part = controller.held_layout[name]
    held = controller.GetOutputPort("held")
    sizes = [part.start, part.stop - part.start, held.size() - part.stop]
    cut = builder.AddNamedSystem(system_name, Demultiplexer([size for size in sizes if size]))
    builder.Connect(held, cut.get_input_port())
    return cut.get_output_port(1 if part.start else 0)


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
        translational.safety_distance, tracking=params.tracking,
        sensing_range=translational.sensing_range))
    builder.Connect(scan, mapper.scan_input)
    builder.Connect(mapper.occupancy_output, planner.occupancy_input)
    builder.Connect(state, planner.robot_state_input)
    builder.Connect(goal_output, planner.goal_input)
    return mapper, planner, planner.carrot_output
