"""The closed-loop Diagram of a scenario: the world, each robot's navigation
(:func:`fpm_drake.navigation.add_fpm_navigation`: hardware, controllers,
guidance), and the trajectory loggers."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from fpm_drake.controllers import FpmController
from fpm_drake.fpm import backend
from fpm_drake.fpm.step import PMF_OUTPUTS
from fpm_drake.navigation import (
    FpmNavigationConfig,
    add_fpm_navigation,
    connect_fpm_navigations,
)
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
from fpm_drake.world import add_world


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
        loggers: name → VectorLogSink: ``robot_state``, ``wheel_speeds``
            (measured), ``clearance``, ``held`` (the controller's held
            outputs, one vector: its ``held_layout`` slices the other
            :data:`LOG_CHANNELS` out), ``carrot`` and ``guidance`` with
            guidance, ``held_pmfs`` with PMF logging (``pmf_layout``), the
            other robots' ``NAME_state`` and ``moving_obstacles``.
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

    # Add the world: plant, scene graph, the robots' models, the obstacles.
    world = add_world(builder, scenario)

    # Add each robot's navigation: hardware, FPM controllers, guidance, goal.
    navigations = [add_fpm_navigation(
        builder=builder, plant=world.plant, scene_graph=world.scene_graph,
        model_instance=robot.model.instance,
        config=navigation_config(scenario, i, publish_pmfs=log_pmfs and i == 0),
        connect_base=False) for i, robot in enumerate(world.robots)]
    connect_fpm_navigations(builder=builder, plant=world.plant, scene_graph=world.scene_graph,
                            navigations=navigations)
    main = navigations[0]
    robot, params = main.controllers, main.params

    # Add the loggers.
    loggers = _add_loggers(builder, world, navigations, scenario, log_pmfs)

    # Add the visualization.
    query_object = world.scene_graph.get_query_output_port()
    visualizer = None
    if meshcat is not None:

        look_at_scene(meshcat, scenario)
        visualizer = add_meshcat_visualization(
            builder, query_object, main.ports.state,
            robot.controller.GetOutputPort("translational_command"),
            robot.controller.GetOutputPort("rotational_command"), params.capsule, meshcat)

    # Export the ports.
    builder.ExportOutput(main.ports.state, "robot_state")
    builder.ExportOutput(robot.goal_output, "goal")
    if scenario.patrol:
        builder.ExportOutput(robot.goal.count_output, "waypoints_reached")
    builder.ExportOutput(main.sensors["clearance"], "robot_clearance")
    builder.ExportOutput(main.sensors["closest"], "robot_closest")
    builder.ExportOutput(robot.controller.GetOutputPort("wheel_speeds"), "wheel_speeds")
    builder.ExportOutput(query_object, "query_object")
    for other in navigations[1:]:
        name = other.robot.setup.name
        builder.ExportOutput(other.ports.state, f"{name}_state")
        builder.ExportOutput(other.sensors["clearance"], f"{name}_clearance")
    diagram = builder.Build()
    diagram.set_name("closed_loop")
    return ClosedLoop(diagram, world, robot.controller, robot.guidance, loggers, scenario,
                      params, visualizer, robot.mapper, robot.tracker)


def navigation_config(scenario, index: int, publish_pmfs: bool = False) -> FpmNavigationConfig:
    """The :class:`fpm_drake.navigation.FpmNavigationConfig` of robot
    ``index`` of ``scenario`` (0: the main robot, then ``other_robots``); its
    sensor noise is seeded by ``sensors.seed + index``."""
    spec = scenario.robot if index == 0 else scenario.other_robots[index - 1]
    method = scenario.method if index == 0 else (spec.method or scenario.method)
    guidance = scenario.controller.guidance
    known = (scenario.world.planar_scene(0.0, moving=False) if guidance.mode == "known"
             else None)
    return FpmNavigationConfig(
        goal=scenario.goal if index == 0 else spec.goal, controller=scenario.controller,
        method=method, capsule=spec.capsule,
        sensors=dataclasses.replace(scenario.sensors, seed=scenario.sensors.seed + index),
        drive=spec.drive, name=scenario.robot_names()[index], known_scene=known,
        patrol=tuple(scenario.patrol) if index == 0 else (),
        base=scenario.simulation.mode,
        kinematic_time_step=scenario.simulation.kinematic_time_step,
        publish_pmfs=publish_pmfs)


def _add_loggers(builder, world, navigations, scenario, log_pmfs: bool) -> dict:
    """Loggers of :data:`LOG_CHANNELS` (the main robot), the other robots'
    states, the moving obstacles and, with ``log_pmfs``, every PMF."""
    period = scenario.simulation.log_period
    main = navigations[0]
    robot, params = main.controllers, main.params
    # The controller's channels are slices of its ``held`` state output:
    # one logger, no Python call per channel and sample.
    sources = {
        "robot_state": main.ports.state,
        "wheel_speeds": main.ports.wheel_speeds,
        "clearance": main.sensors["clearance"],
        "held": robot.controller.GetOutputPort("held"),
    }
    if robot.guidance is not None:
        sources["carrot"] = robot.guidance.carrot_output
        sources["guidance"] = robot.guidance.status_output
    loggers = {name: LogVectorOutput(port, builder, publish_period=period)
               for name, port in sources.items()}
    for other in navigations[1:]:
        name = other.robot.setup.name
        loggers[f"{name}_state"] = LogVectorOutput(other.ports.state, builder, period)
    if world.moving_obstacles.geometry_ids:
        loggers["moving_obstacles"] = LogVectorOutput(
            world.moving_obstacles.positions_output, builder, period)
    if log_pmfs:
        loggers["held_pmfs"] = LogVectorOutput(robot.controller.GetOutputPort("held_pmfs"),
                                               builder, params.control_period)
    for system_name, logger in loggers.items():
        logger.set_name(f"log_{system_name}")
    return loggers
