"""The world Diagram of a scenario: the MultibodyPlant (``plant_config``) with
the omni bases on planar joints, the static and moving obstacles registered in
SceneGraph, the sensors; and the check that every robot starts in free space."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import (
    Box,
    CollisionFilterDeclaration,
    Cylinder,
    GeometrySet,
    Rgba,
    Role,
    SceneGraph,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    MultibodyPlant,
)
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, MatrixGain
from pydrake.systems.rendering import MultibodyPositionToGeometryPose
from tqdm import tqdm

from fpm_drake import interrupt
from fpm_drake.fpm.capsule import Capsule
from fpm_drake.fpm.parameters import OmniWheelParams, WheelLayout
from fpm_drake.fpm.validation import ParameterError
from fpm_drake.robot_model import (
    ROBOT_URL,
    RobotModel,
    add_robot,
    capsule_for,
    model_outlines,
    robot_collision_vertices,
    robot_footprint,
    wheel_layout,
)
from fpm_drake.sensors import ClearanceMonitor, ObstacleDetector, RangeSensor, SceneReader
from fpm_drake.world.contact import OBSTACLE_COLOUR, contact_properties
from fpm_drake.world.drive import (
    KinematicOmniBase,
    OmniBaseDrive,
    PositionsAssembler,
    add_wheel_motors,
)
from fpm_drake.world.movers import MovingObstacles


@dataclass
class RobotSetup:
    """What the world needs to know about one robot.

    Attributes:
        name: model instance name, also the port prefix.
        start: (x, y, θ) start pose.
        arm: "none", "left" or "right".
        capsule: the controller's capsule, or None to fit it to the model.
        drive: a :class:`fpm_drake.scenario.DriveSpec`.
        model: the robot model's URL or file (:func:`fpm_drake.robot_model.add_robot`).
    """

    name: str
    start: np.ndarray
    arm: str
    capsule: Capsule | None
    drive: object
    model: str = ROBOT_URL


@dataclass
class World:
    """A built world.

    Attributes:
        diagram: the Diagram named ``world`` (:func:`make_world`; None for a
            world added to a caller's builder, :func:`add_world`).
        plant: its MultibodyPlant (in kinematic mode a plant that only holds
            the model and poses its geometry; it is not stepped).
        scene_graph: its SceneGraph.
        robots: one :class:`WorldRobot` per robot.
        moving_obstacles: the :class:`MovingObstacles` system.
        mode: "plant" or "kinematic".
    """

    diagram: object
    plant: object
    scene_graph: object
    robots: list
    moving_obstacles: object
    mode: str


@dataclass
class WorldRobot:
    """Handles to a robot in a built world (for the closed-loop builder)."""

    setup: RobotSetup
    model: RobotModel
    capsule: Capsule
    wheels: OmniWheelParams | WheelLayout
    geometry_ids: list
    footprint: np.ndarray


FLOOR_COLOUR = Rgba(0.97, 0.97, 0.95, 1.0)


def _register_static_obstacles(plant, world_spec, hydroelastic: bool) -> None:
    """Registers the floor (illustration only) and every static obstacle's
    collision and visual geometry on the world body. A large world shows a
    progress bar after two seconds, and Ctrl-C is taken between obstacles
    (:func:`fpm_drake.interrupt.poll`)."""
    properties = contact_properties(hydroelastic)
    world = plant.world_body()
    # The floor: illustration only (no proximity role: distance queries do
    # not support half spaces, and the base rides a PlanarJoint anyway).
    plant.RegisterVisualGeometry(world, RigidTransform([0.0, 0.0, -0.005]), Box(30.0, 30.0, 0.01),
                                 "floor", FLOOR_COLOUR.rgba)
    shapes = [(RigidTransform([c.x, c.y, 0.5 * c.height]), Cylinder(c.radius, c.height),
               c.name or f"cylinder_{i}") for i, c in enumerate(world_spec.cylinders)]
    shapes += [(RigidTransform(RotationMatrix.MakeZRotation(b.yaw), [b.x, b.y, 0.5 * b.height]),
                Box(b.length, b.width, b.height), b.name or f"box_{i}")
               for i, b in enumerate(world_spec.all_boxes())]
    with tqdm(total=len(shapes), unit="obstacle", desc="building the world", delay=2.0,
              leave=False, disable=len(shapes) < 100) as bar:
        for X_WG, shape, name in shapes:
            interrupt.poll()
            plant.RegisterCollisionGeometry(world, X_WG, shape, name, properties)
            plant.RegisterVisualGeometry(world, X_WG, shape, name, OBSTACLE_COLOUR.rgba)
            bar.update(1)


def robot_setups(scenario) -> list[RobotSetup]:
    """The scenario's robots: the main one ("robot") and the others."""
    spec = scenario.robot
    setups = [RobotSetup("robot", spec.start.as_array(), spec.arm, spec.capsule, spec.drive,
                         spec.model)]
    for name, other in zip(scenario.robot_names()[1:], scenario.other_robots):
        setups.append(RobotSetup(name, other.start.as_array(), other.arm, other.capsule,
                                 other.drive, other.model))
    return setups


def make_world(scenario) -> World:
    """Builds the world of ``scenario`` as a Diagram named ``world``: what
    :func:`add_world` adds, and each robot's hardware (:func:`add_robot_hardware`).

    The scenario's ``simulation.mode`` decides how the bases move: ``plant``
    (a MultibodyPlant configured by ``plant_config``) or ``kinematic``.
    Ports, per robot ``<name>``: input ``<name>_wheel_speed_command``;
    outputs ``<name>_state``, ``<name>_wheel_speeds`` and the sensors'
    (``<name>_range_scan``, ``<name>_obstacles``, ``<name>_clearance``, …);
    and ``query_object``, ``moving_obstacle_positions`` (with movers).

    Args:
        scenario: a :class:`fpm_drake.scenario.Scenario`; its start and goal
            poses are checked to be free of obstacles first.

    Returns:
        A :class:`World`: the Diagram and handles to what is inside, with a
        :class:`WorldRobot` per robot (capsule, wheel layout and geometry, for
        the controllers).
    """
    builder = DiagramBuilder()
    world = add_world(builder, scenario)

    # Add each robot's wheel motors, base and sensors.
    hardware = [add_robot_hardware(builder, world, robot, scenario.sensors,
                                   scenario.controller.num_directions,
                                   scenario.controller.translational.sensing_range,
                                   scenario.sensors.seed + i, scenario.time_step())
                for i, robot in enumerate(world.robots)]
    connect_bases(builder, world, [h.base_output for h in hardware])

    # Export each robot's ports.
    for robot, ports in zip(world.robots, hardware):
        name = robot.setup.name
        builder.ExportInput(ports.wheel_speed_command, f"{name}_wheel_speed_command")
        builder.ExportOutput(ports.state, f"{name}_state")
        builder.ExportOutput(ports.wheel_speeds, f"{name}_wheel_speeds")
        for port_name, port in ports.sensors.items():
            builder.ExportOutput(port, f"{name}_{port_name}")

    # Export the world's ports.
    builder.ExportOutput(world.scene_graph.get_query_output_port(), "query_object")
    if world.moving_obstacles.geometry_ids:
        builder.ExportOutput(world.moving_obstacles.positions_output,
                             "moving_obstacle_positions")
    diagram = builder.Build()
    diagram.set_name("world")
    return dataclasses.replace(world, diagram=diagram)


def add_world(builder, scenario) -> World:
    """Adds the world of ``scenario`` to ``builder``: the MultibodyPlant and
    SceneGraph, the robots' models at their start poses, the static obstacles
    (the plant is finalized then) and the moving ones.

    No robot hardware yet: add each robot's with :func:`add_robot_hardware`
    (or its whole navigation, :func:`fpm_drake.navigation.add_fpm_navigation`),
    then :func:`connect_bases`. The returned :class:`World` has no diagram.

    Raises:
        ScenarioError: a start or goal pose is not free (:func:`check_free_space`).
    """
    check_free_space(scenario)
    mode = scenario.simulation.mode

    # Add the plant and the scene graph.
    plant, scene_graph = _add_plant(builder, scenario)

    # Add the robots and the static obstacles, then finalize the plant.
    setups = robot_setups(scenario)
    models = [_add_robot(plant, scene_graph, setup) for setup in setups]
    _register_static_obstacles(plant, scenario.world, hydroelastic=mode == "plant")
    plant.Finalize()
    robots = [world_robot(plant, scene_graph, setup, model)
              for setup, model in zip(setups, models)]

    # Add the moving obstacles.
    moving = _add_moving_obstacles(builder, scene_graph, plant, scenario.world)
    return World(None, plant, scene_graph, robots, moving, mode)


@dataclass
class RobotHardware:
    """One robot's simulated hardware in a builder (:func:`add_robot_hardware`).

    Attributes:
        wheel_speed_command: the wheel-speed command input [m/s], one per wheel.
        wheel_speeds: the motors' actual speeds output [m/s].
        state: the base state [x, y, θ, ẋ, ẏ, θ̇] output (world frame).
        base_output: in plant mode the drive's generalized force on the plant;
            in kinematic mode the base's positions (x, y, θ, wheel angles).
        sensors: the sensors' outputs by name (:func:`add_robot_sensors`).
    """

    wheel_speed_command: object
    wheel_speeds: object
    state: object
    base_output: object
    sensors: dict


def add_robot_hardware(builder, world: World, robot: WorldRobot, sensors, num_beams: int,
                       sensing_range: float, seed: int, time_step: float) -> RobotHardware:
    """Adds one robot's wheel motors, base and sensors to ``builder``.

    In plant mode (``world.mode``) the base is an :class:`OmniBaseDrive`
    force on the plant and the state is picked from the plant's; in kinematic
    mode it is a :class:`KinematicOmniBase` stepped every ``time_step``.
    Connect the bases' outputs of all robots with :func:`connect_bases`.
    """
    plant, name = world.plant, robot.setup.name
    command_port, wheel_port = add_wheel_motors(builder, name, robot.wheels, robot.setup.drive,
                                                time_step)
    if world.mode == "plant":
        base_output, state_port = add_plant_drive(builder, plant, robot, wheel_port)
    else:
        base = builder.AddNamedSystem(f"{name}_base", KinematicOmniBase(
            robot.wheels, time_step, robot.setup.start))
        builder.Connect(wheel_port, base.wheel_speeds_input)
        base_output, state_port = base.positions_output, base.robot_state_output
    ports = add_robot_sensors(builder, plant, world.scene_graph, robot, sensors, num_beams,
                              sensing_range, seed)
    return RobotHardware(command_port, wheel_port, state_port, base_output, ports)


def connect_bases(builder, world: World, base_outputs) -> None:
    """Connects every robot's base to the plant: in plant mode the drives'
    generalized forces (summed for several robots) into its applied-force
    input; in kinematic mode the bases' positions (assembled into the plant's
    q for several robots) posed in SceneGraph through
    ``MultibodyPositionToGeometryPose``. ``base_outputs``: one
    :attr:`RobotHardware.base_output` per robot of ``world.robots``."""
    if world.mode == "plant":
        _connect_forces(builder, world.plant, base_outputs)
    else:
        _connect_kinematic_poses(builder, world.plant, world.scene_graph, world.robots,
                                 base_outputs)


def check_free_space(scenario) -> None:
    """Raises ScenarioError if a start or goal pose puts a robot's body (the
    model's collision geometry) inside an obstacle at t = 0."""
    scenario.check_free_space(model_outlines)


def _add_plant(builder, scenario):
    """The MultibodyPlant and SceneGraph: in plant mode from ``plant_config``
    (added to the builder, stepped); in kinematic mode a plant that only holds
    the models and poses their geometry (not in the builder, never stepped)."""
    if scenario.simulation.mode == "plant":
        return AddMultibodyPlant(scenario.plant_config, builder)
    scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
    plant = MultibodyPlant(0.0)
    plant.set_name("plant")
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    return plant, scene_graph


def _add_robot(plant, scene_graph, setup: RobotSetup) -> RobotModel:
    """The wide robot model at its start pose (the PlanarJoint's default)."""
    model = add_robot(plant, model=setup.model, arm=setup.arm, name=setup.name,
                      scene_graph=scene_graph)
    model.base_joint.set_default_translation(setup.start[:2])
    model.base_joint.set_default_rotation(float(setup.start[2]))
    return model


def world_robot(plant, scene_graph, setup: RobotSetup, model: RobotModel) -> WorldRobot:
    """The robot's capsule (given and checked, or fitted), wheel layout,
    footprint and collision geometry, read back from the finalized plant."""
    footprint = robot_footprint(plant, model, scene_graph)
    capsule = capsule_for(footprint, setup.capsule, where=f"{setup.name}.capsule")
    wheels = wheel_layout(plant, model, scene_graph, setup.drive.max_wheel_speed)
    if setup.drive.failed_wheel > wheels.num_wheels:
        raise ParameterError(f"{setup.name}.drive.failed_wheel must be in [0, "
                             f"{wheels.num_wheels}]: the model has {wheels.num_wheels} wheels "
                             f"(got {setup.drive.failed_wheel})")
    return WorldRobot(setup, model, capsule, wheels, model.collision_geometries(), footprint)


def _add_moving_obstacles(builder, scene_graph, plant, world_spec) -> MovingObstacles:
    """The moving cylinders, filtered out of contact: the plant rejects contact
    with geometry it does not own (sensing and the clearance monitor still see
    them)."""
    moving = builder.AddNamedSystem("moving_obstacles",
                                    MovingObstacles(scene_graph, world_spec.moving_cylinders))
    builder.Connect(moving.geometry_pose_output,
                    scene_graph.get_source_pose_port(moving.source_id))
    if moving.geometry_ids:
        moving_set = GeometrySet(moving.geometry_ids)
        moving_ids = set(moving.geometry_ids)
        plant_geometry = [g for g in scene_graph.model_inspector().GetAllGeometryIds()
                          if g not in moving_ids]
        scene_graph.collision_filter_manager().Apply(
            CollisionFilterDeclaration().ExcludeWithin(moving_set)
            .ExcludeBetween(GeometrySet(plant_geometry), moving_set))
    return moving


def add_plant_drive(builder, plant, robot: WorldRobot, wheel_port):
    """A robot's base in a stepped plant: an :class:`OmniBaseDrive` that turns
    the motors' speeds (``wheel_port``) into the force on its PlanarJoint,
    and the base state [x, y, θ, ẋ, ẏ, θ̇] picked from the plant's. Returns
    (the drive's generalized-force output, the base-state output); systems
    named ``<robot name>_drive``, ``<robot name>_state_estimator``."""
    name = robot.setup.name
    drive = builder.AddNamedSystem(f"{name}_drive", OmniBaseDrive(
        plant, robot.model, robot.wheels, robot.setup.drive))
    builder.Connect(plant.get_state_output_port(), drive.state_input)
    builder.Connect(wheel_port, drive.wheel_speeds_input)
    selector = builder.AddNamedSystem(f"{name}_state_estimator", MatrixGain(
        _base_state_selector(plant, robot.model)))
    builder.Connect(plant.get_state_output_port(), selector.get_input_port())
    return drive.force_output, selector.get_output_port()


def _connect_forces(builder, plant, forces) -> None:
    """The drives' generalized forces (summed for several robots) into the plant."""
    force_input = plant.get_applied_generalized_force_input_port()
    if len(forces) == 1:
        builder.Connect(forces[0], force_input)
        return
    adder = builder.AddNamedSystem("force_adder", Adder(len(forces), plant.num_velocities()))
    for i, port in enumerate(forces):
        builder.Connect(port, adder.get_input_port(i))
    builder.Connect(adder.get_output_port(), force_input)


def _connect_kinematic_poses(builder, plant, scene_graph, robots, positions) -> None:
    """The kinematic bases' positions (assembled into the plant's q for several
    robots) posed in SceneGraph."""

    to_pose = builder.AddNamedSystem("positions_to_poses",
                                     MultibodyPositionToGeometryPose(plant))
    builder.Connect(to_pose.get_output_port(),
                    scene_graph.get_source_pose_port(plant.get_source_id()))
    index_sets = [_position_indices(plant, robot.model) for robot in robots]
    if len(index_sets) == 1 and np.array_equal(index_sets[0], np.arange(plant.num_positions())):
        builder.Connect(positions[0], to_pose.get_input_port())
        return
    assembler = builder.AddNamedSystem("positions_assembler", PositionsAssembler(
        plant.GetDefaultPositions(), index_sets))
    builder.Connect(assembler.get_output_port(), to_pose.get_input_port())
    for i, port in enumerate(positions):
        builder.Connect(port, assembler.get_input_port(i))


def add_robot_sensors(builder, plant, scene_graph, robot: WorldRobot, sensors, num_beams: int,
                      sensing_range: float, seed: int) -> dict:
    """A robot's range sensor, obstacle detector and clearance monitor, all
    reading SceneGraph's query object (``sensors``: a
    :class:`fpm_drake.scenario.SensorSpec`; the noise seeded by ``seed``).
    Returns their outputs by port name: ranges, range_scan, obstacles,
    clearance, closest; systems named ``<robot name>_range_sensor`` and so on."""
    name = robot.setup.name
    frame_id = plant.GetBodyFrameIdOrThrow(robot.model.chassis.index())
    heights = robot_collision_vertices(plant, robot.model, scene_graph)[:, 2]
    reader = SceneReader(scene_graph.model_inspector(), robot.geometry_ids,
                         (heights.min(), heights.max()))
    ranges = builder.AddNamedSystem(f"{name}_range_sensor", RangeSensor(
        reader, frame_id, num_beams, sensing_range, sensors.range_noise_std,
        sensors.dropout_probability, seed, sensors.freeze_at,
        sensors.blackout_at))
    detector = builder.AddNamedSystem(f"{name}_obstacle_detector", ObstacleDetector(
        reader, frame_id, num_beams, sensing_range, sensors.freeze_at))
    clearance = builder.AddNamedSystem(f"{name}_clearance_monitor", ClearanceMonitor(
        robot.geometry_ids, _filtered_from_robot(plant, scene_graph, robot),
        sensors.clearance_max_distance))
    for system in (ranges, detector, clearance):
        builder.Connect(scene_graph.get_query_output_port(), system.query_object_input)
    builder.Connect(ranges.scan_output, detector.scan_input)
    return {"ranges": ranges.ranges_output, "range_scan": ranges.scan_output,
            "obstacles": detector.obstacles_output, "clearance": clearance.clearance_output,
            "closest": clearance.closest_output}


def _filtered_from_robot(plant, scene_graph, robot: WorldRobot) -> list:
    """Proximity geometry of other sources than ``plant`` (moving obstacles)
    whose contact with the robot is filtered out, in the order it was
    registered: the clearance monitor still measures its distance. Only
    geometry registered (and filtered) before the sensors are added counts."""
    inspector = scene_graph.model_inspector()
    source = plant.get_source_id()
    robot_ids = robot.geometry_ids
    others = [g for g in inspector.GetAllGeometryIds(Role.kProximity)
              if not inspector.BelongsToSource(g, source)]
    filtered = [g for g in others
                if any(inspector.CollisionFiltered(r, g) for r in robot_ids)]
    return sorted(filtered, key=lambda g: g.get_value())


def _position_indices(plant, model: RobotModel) -> np.ndarray:
    """The robot's positions in the plant's q: x, y, θ, then the wheel angles."""
    start = model.base_joint.position_start()
    return np.array([start, start + 1, start + 2]
                    + [j.position_start() for j in model.wheel_joints])


def _base_state_selector(plant, model: RobotModel) -> np.ndarray:
    """A 6 × nx matrix picking [x, y, θ, ẋ, ẏ, θ̇] from the plant state.

    PlanarJoint velocities are expressed in the world (its parent frame).
    """
    nq = plant.num_positions()
    q0 = model.base_joint.position_start()
    v0 = nq + model.base_joint.velocity_start()
    selector = np.zeros((6, nq + plant.num_velocities()))
    for row, column in enumerate([q0, q0 + 1, q0 + 2, v0, v0 + 1, v0 + 2]):
        selector[row, column] = 1.0
    return selector
