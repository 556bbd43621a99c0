"""The Drake world: the omni-wheel robot in a MultibodyPlant, obstacles, sensors.

:func:`make_world` turns a scenario into a Diagram named ``world`` holding the
plant, the scene graph, the moving obstacles, the omni base drive and the
sensors, with these ports exported (for the robot named ``robot``):

=============================  =====================================================
``robot_wheel_speed_command``  input, 4 wheel surface speeds [m/s] (eq. 23 order)
``robot_state``                output [x, y, θ, v_x, v_y, ω], world frame
``robot_wheel_speeds``         output, the motors' actual wheel speeds [m/s]
``robot_ranges``               output, the range scan d(ψ) [m] on the direction grid
``robot_range_scan``           output, the scan as a RangeScan (abstract)
``robot_obstacles``            output, detected obstacles (abstract DetectedObstacles)
``robot_clearance``            output, min signed distance body ↔ world [m]
``robot_closest``              output, [clearance, u_x, u_y]: u toward the nearest geometry
``query_object``               output, SceneGraph's query object
``moving_obstacle_positions``  output, [x, y] of each moving cylinder (if any)
=============================  =====================================================

Modes: ``plant`` — the chassis rides a PlanarJoint (x, y, yaw) driven by a
velocity-tracking force on the plant's applied-generalized-force input, with
contact against the obstacles; ``kinematic`` — no dynamics: the base pose is
integrated from the wheels' twist and posed in SceneGraph through
``MultibodyPositionToGeometryPose``; the sensors and ports are the same.
Roller contact is not simulated in either mode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    Box,
    CollisionFilterDeclaration,
    Cylinder,
    FramePoseVector,
    GeometryFrame,
    GeometryInstance,
    GeometrySet,
    MakePhongIllustrationProperties,
    PerceptionProperties,
    ProximityProperties,
    Rgba,
    SceneGraph,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlant,
)
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Adder, LinearSystem, MatrixGain, Saturation
from tqdm import tqdm

from fpm_drake import interrupt
from fpm_drake.fpm.capsule import Capsule
from fpm_drake.fpm.kinematics import forward_kinematics, integrate_body_twist, passive_wheel_speed
from fpm_drake.fpm.parameters import OmniWheelParams
from fpm_drake.robot_model import (
    RobotModel,
    add_wide_robot,
    capsule_for,
    model_outlines,
    robot_collision_vertices,
    robot_footprint,
    wheel_layout,
)
from fpm_drake.sensors import ClearanceMonitor, ObstacleDetector, RangeSensor, SceneReader

POINT_STIFFNESS = 2e5
"""Point-contact stiffness of the obstacles [N/m], used where hydroelastic
contact falls back to point contact; the robot model's SDFormat files state
the same values for its collision geometry."""
HYDROELASTIC_MODULUS = 5e6
"""Compliant-hydroelastic modulus of the obstacles and the robot [Pa]. Box–box
point contact reduces a flat face pushed on a wall to one corner that jumps
between corners and chatters (measured: 2.4 cm penetration and a ±0.02 m/s
oscillation under a 300 N push); hydroelastic contact gives a pressure patch
(0.03 mm, at rest)."""
MESH_RESOLUTION_HINT = 0.1
HUNT_CROSSLEY_DISSIPATION = 2.0
FRICTION = CoulombFriction(0.5, 0.5)
OBSTACLE_COLOUR = Rgba(0.55, 0.55, 0.6, 1.0)
MOVING_COLOUR = Rgba(0.9, 0.55, 0.15, 1.0)


def contact_properties(hydroelastic: bool = True) -> ProximityProperties:
    """Contact material of the obstacles. Without ``hydroelastic`` (kinematic
    mode: nothing is in contact dynamics) no pressure-field mesh is built,
    which costs ~2 ms per obstacle."""
    properties = ProximityProperties()
    AddContactMaterial(dissipation=HUNT_CROSSLEY_DISSIPATION, point_stiffness=POINT_STIFFNESS,
                       friction=FRICTION, properties=properties)
    if hydroelastic:
        AddCompliantHydroelasticProperties(MESH_RESOLUTION_HINT, HYDROELASTIC_MODULUS,
                                           properties)
    return properties


@dataclass
class RobotSetup:
    """What the world needs to know about one robot.

    Attributes:
        name: model instance name, also the port prefix.
        start: (x, y, θ) start pose.
        arm: "none", "left" or "right".
        capsule: the controller's capsule, or None to fit it to the model.
        drive: a :class:`fpm_drake.scenario.DriveSpec`.
    """

    name: str
    start: np.ndarray
    arm: str
    capsule: Capsule | None
    drive: object


@dataclass
class World:
    """A built world.

    Attributes:
        diagram: the Diagram named ``world`` (ports: see the module docstring).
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
    wheels: OmniWheelParams
    geometry_ids: list


class MovingObstacles(LeafSystem):
    """Moving cylinders as SceneGraph geometry whose poses this system sets.

    .. pydrake_system::

        name: MovingObstacles
        output_ports:
        - geometry_pose
        - positions

    Each :class:`fpm_drake.scenario.MovingCylinderSpec` gets a frame and a
    cylinder with proximity, illustration and perception roles. The plant
    never touches these (it only handles its own geometry; the world filters
    robot ↔ moving-obstacle contact), but sensors and the clearance monitor
    see them.

    Outputs: ``geometry_pose`` (to SceneGraph) and ``positions`` ([x, y] each).
    """

    def __init__(self, scene_graph: SceneGraph, specs, height_offset: float = 0.0):
        super().__init__()
        self._specs = list(specs)
        self.source_id = scene_graph.RegisterSource("moving_obstacles")
        self.frame_ids, self.geometry_ids = [], []
        properties = contact_properties(hydroelastic=False)  # never in the plant's contact
        for i, spec in enumerate(self._specs):
            name = spec.name or f"moving_{i}"
            frame_id = scene_graph.RegisterFrame(self.source_id, GeometryFrame(name))
            instance = GeometryInstance(RigidTransform([0.0, 0.0, 0.5 * spec.height]),
                                        Cylinder(spec.radius, spec.height), name)
            instance.set_proximity_properties(properties)
            instance.set_illustration_properties(MakePhongIllustrationProperties(
                MOVING_COLOUR.rgba))
            instance.set_perception_properties(PerceptionProperties())
            self.geometry_ids.append(scene_graph.RegisterGeometry(self.source_id, frame_id,
                                                                  instance))
            self.frame_ids.append(frame_id)
        self.geometry_pose_output = self.DeclareAbstractOutputPort(
            "geometry_pose", lambda: _make_pose_vector(), self._calc_poses)
        self.positions_output = self.DeclareVectorOutputPort(
            "positions", 2 * len(self._specs), self._calc_positions)

    def positions(self, t: float) -> np.ndarray:
        return np.array([spec.position(t) for spec in self._specs]).reshape(-1, 2)

    def _calc_poses(self, context, output):
        poses = output.get_mutable_value()
        for frame_id, (x, y) in zip(self.frame_ids, self.positions(context.get_time())):
            poses.set_value(frame_id, RigidTransform([x, y, 0.0]))

    def _calc_positions(self, context, output):
        output.SetFromVector(self.positions(context.get_time()).reshape(-1))


def _make_pose_vector():
    from pydrake.common.value import AbstractValue

    return AbstractValue.Make(FramePoseVector())


def _robot_mass_and_inertia(plant, model: RobotModel) -> tuple[float, float]:
    """Total mass [kg] and yaw inertia about the chassis origin [kg m²]."""
    context = plant.CreateDefaultContext()
    bodies = [body.index() for body in model.bodies()]
    spatial = plant.CalcSpatialInertia(context, model.chassis.body_frame(), bodies)
    return spatial.get_mass(), spatial.CalcRotationalInertia().get_moments()[2]


def _forward_matrix(wheels: OmniWheelParams) -> np.ndarray:
    """The 3×4 least-squares inverse of eq. (23) (forward kinematics)."""
    return forward_kinematics(np.eye(4), wheels.gradient_angle, wheels.half_diagonal).T


def add_wheel_motors(builder, name: str, wheels: OmniWheelParams, drive, time_step: float):
    """The wheel-motor model as Drake primitives: the command clamped to the
    speed limit (``Saturation``), then an exactly discretised first-order lag
    (a discrete ``LinearSystem``, x ← a·x + (1 − a)·u with a = e^{−Δt/τ}).

    The same model as :func:`fpm_drake.fpm.kinematics.motor_response`, in C++
    so that it costs nothing per step. Returns (input port, output port): the
    wheel-speed command in, the motors' actual speeds out [m/s].
    """
    limit = np.full(4, wheels.max_wheel_speed)
    clamp = builder.AddNamedSystem(f"{name}_motor_limits", Saturation(-limit, limit))
    tau = drive.motor_time_constant
    a = math.exp(-time_step / tau) if tau > 0.0 else 0.0
    lag = builder.AddNamedSystem(f"{name}_motors", LinearSystem(
        A=a * np.eye(4), B=(1.0 - a) * np.eye(4), C=np.eye(4), D=np.zeros((4, 4)),
        time_period=time_step))
    builder.Connect(clamp.get_output_port(), lag.get_input_port())
    if drive.failed_wheel == 0:
        return clamp.get_input_port(), lag.get_output_port()
    fault = builder.AddNamedSystem(f"{name}_wheel_fault", WheelFault(
        wheels, drive.failed_wheel - 1, drive.failure_time, drive.failure_mode))
    builder.Connect(lag.get_output_port(), fault.get_input_port())
    return clamp.get_input_port(), fault.get_output_port()


class WheelFault(LeafSystem):
    """An injected wheel failure between the motors and the base.

    .. pydrake_system::

        name: WheelFault
        input_ports:
        - motor_speeds
        output_ports:
        - wheel_speeds

    From ``failure_time`` on, wheel ``failed`` (0-based) either rolls freely
    ("free": its speed is what the other three impose,
    :func:`fpm_drake.fpm.kinematics.passive_wheel_speed`) or is seized ("locked":
    speed 0, and the base follows the least-squares twist of the four). The
    output is what the wheels actually do — the base follows it and the
    encoders report it.
    """

    def __init__(self, wheels: OmniWheelParams, failed: int, failure_time: float, mode: str):
        super().__init__()
        self._wheels, self._failed, self._time, self._mode = wheels, failed, failure_time, mode
        self.DeclareVectorInputPort("motor_speeds", 4)
        self.DeclareVectorOutputPort("wheel_speeds", 4, self._calc)

    def _calc(self, context, output):
        speeds = np.array(self.get_input_port().Eval(context))
        if context.get_time() >= self._time:
            speeds[self._failed] = (0.0 if self._mode == "locked" else passive_wheel_speed(
                speeds, self._failed, self._wheels.gradient_angle, self._wheels.half_diagonal))
        output.SetFromVector(speeds)


class OmniBaseDrive(LeafSystem):
    """Motor speeds → base twist → velocity-tracking force on the plant.

    .. pydrake_system::

        name: OmniBaseDrive
        input_ports:
        - wheel_speeds
        - plant_state
        output_ports:
        - generalized_force

    The motors' speeds give the body twist by forward kinematics (eq. 23's
    least-squares inverse), rotated into the world; the force on the
    PlanarJoint's generalized coordinates is ``M·((v_des − v)/τ + ω × v_des)``
    (the second term feeds forward the turning of the desired world velocity;
    xy force limited to ``max_force``), the yaw torque ``I/τ·(ω_des − ω)``
    (limited to ``max_torque``); the wheel joints spin at the motor speeds.
    With no friction on the joints the tracking error vanishes in steady state.

    Inputs: ``wheel_speeds`` (4, the motors' speeds), ``plant_state``.
    Output: ``generalized_force`` (the plant's nv).
    """

    def __init__(self, plant, model: RobotModel, wheels: OmniWheelParams, drive):
        super().__init__()
        self._wheels = wheels
        self._drive = drive
        self._nv = plant.num_velocities()
        nx = plant.num_positions() + plant.num_velocities()
        nq = plant.num_positions()
        base = model.base_joint
        self._q_theta = base.position_start() + 2
        self._v_base = nq + base.velocity_start()
        self._base_v_index = base.velocity_start()
        self._wheel_v = np.array([j.velocity_start() for j in model.wheel_joints])
        self._mass, self._inertia = _robot_mass_and_inertia(plant, model)
        wheel_body = model.wheel_joints[0].child_body()
        wheel_inertia = wheel_body.default_rotational_inertia().get_moments()[2]
        self._wheel_gain = wheel_inertia / drive.tracking_time_constant
        self._wheel_v_in_state = (nq + self._wheel_v).tolist()
        self._forward_rows = _forward_matrix(wheels).tolist()
        self.wheel_speeds_input = self.DeclareVectorInputPort("wheel_speeds", 4)
        self.state_input = self.DeclareVectorInputPort("plant_state", nx)
        self.force_output = self.DeclareVectorOutputPort("generalized_force", self._nv,
                                                         self._calc_force)

    def _calc_force(self, context, output):
        # Evaluated after every plant step: plain floats rather than small
        # numpy operations.
        x = self.state_input.Eval(context).tolist()
        motors = self.wheel_speeds_input.Eval(context).tolist()
        v_x, v_y, omega = (sum(a * m for a, m in zip(row, motors)) for row in self._forward_rows)
        theta = x[self._q_theta]
        c, s = math.cos(theta), math.sin(theta)
        desired_x, desired_y = c * v_x - s * v_y, s * v_x + c * v_y
        k = self._v_base
        tau = self._drive.tracking_time_constant
        # Feedback on the velocity error plus the feedforward of the desired
        # world velocity's rotation (d/dt R(θ)v_R = ω × v_W), so that a body
        # twist with ω ≠ 0 is tracked without lag in steady state.
        f_x = self._mass * ((desired_x - x[k]) / tau - omega * desired_y)
        f_y = self._mass * ((desired_y - x[k + 1]) / tau + omega * desired_x)
        norm = math.hypot(f_x, f_y)
        if norm > self._drive.max_force:
            f_x, f_y = f_x * self._drive.max_force / norm, f_y * self._drive.max_force / norm
        torque = min(max(self._inertia / tau * (omega - x[k + 2]), -self._drive.max_torque),
                     self._drive.max_torque)
        generalized = [0.0] * self._nv
        base = self._base_v_index
        generalized[base:base + 3] = (f_x, f_y, torque)
        radius = self._wheels.wheel_radius
        for wheel, index in enumerate(self._wheel_v.tolist()):
            generalized[index] = self._wheel_gain * (motors[wheel] / radius
                                                     - x[self._wheel_v_in_state[wheel]])
        output.SetFromVector(generalized)


class KinematicOmniBase(LeafSystem):
    """The base without dynamics: the motors' speeds → body twist (forward
    kinematics) → the pose, integrated exactly over each step (constant body
    twist, :func:`fpm_drake.fpm.kinematics.integrate_body_twist`).

    .. pydrake_system::

        name: KinematicOmniBase
        input_ports:
        - wheel_speeds
        output_ports:
        - robot_state
        - positions

    Input: ``wheel_speeds`` (4, the motors' speeds). Outputs: ``robot_state``
    [x, y, θ, v_x, v_y, ω] (world frame) and ``positions`` (x, y, θ and the
    four wheel angles, for ``MultibodyPositionToGeometryPose``).
    """

    def __init__(self, wheels: OmniWheelParams, time_step: float, start):
        super().__init__()
        self._wheels = wheels
        self._dt = time_step
        self._forward = _forward_matrix(wheels)
        initial = np.zeros(7)
        initial[:3] = start
        self._state = self.DeclareDiscreteState(initial)  # pose, wheel angles
        self.wheel_speeds_input = self.DeclareVectorInputPort("wheel_speeds", 4)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self.robot_state_output = self.DeclareVectorOutputPort(
            "robot_state", 6, self._calc_robot_state)
        self.positions_output = self.DeclareStateOutputPort("positions", self._state)

    def set_pose(self, context, pose, wheel_angles) -> None:
        """Sets the base's state in ``context``: pose (x, y, θ), four wheel angles."""
        context.get_mutable_discrete_state(self._state).SetFromVector(
            np.concatenate([np.asarray(pose, float), np.asarray(wheel_angles, float)]))

    def _update(self, context, discrete_state):
        state = context.get_discrete_state(self._state).get_value()
        motors = self.wheel_speeds_input.Eval(context)
        new = np.empty(7)
        new[:3] = integrate_body_twist(state[:3], self._forward @ motors, self._dt)
        new[3:] = state[3:] + motors * (self._dt / self._wheels.wheel_radius)
        discrete_state.get_mutable_vector(self._state).SetFromVector(new)

    def _calc_robot_state(self, context, output):
        state = context.get_discrete_state(self._state).get_value()
        v_x, v_y, omega = self._forward @ self.wheel_speeds_input.Eval(context)
        c, s = math.cos(state[2]), math.sin(state[2])
        output.SetFromVector([state[0], state[1], state[2], c * v_x - s * v_y,
                              s * v_x + c * v_y, omega])


class PositionsAssembler(LeafSystem):
    """Concatenates each robot's positions into the plant's full q vector.

    .. pydrake_system::

        name: PositionsAssembler
        input_ports:
        - positions_0
        - ...
        output_ports:
        - positions
    """

    def __init__(self, num_positions: int, index_sets):
        super().__init__()
        self._index_sets = [np.asarray(indices) for indices in index_sets]
        self._inputs = [self.DeclareVectorInputPort(f"positions_{i}", len(indices))
                        for i, indices in enumerate(self._index_sets)]
        self.DeclareVectorOutputPort("positions", num_positions, self._calc)

    def _calc(self, context, output):
        q = np.zeros(output.size())
        for port, indices in zip(self._inputs, self._index_sets):
            q[indices] = port.Eval(context)
        output.SetFromVector(q)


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
    setups = [RobotSetup("robot", spec.start.as_array(), spec.arm, spec.capsule, spec.drive)]
    for name, other in zip(scenario.robot_names()[1:], scenario.other_robots):
        setups.append(RobotSetup(name, other.start.as_array(), other.arm, other.capsule,
                                 other.drive))
    return setups


def make_world(scenario) -> World:
    """Builds the world of ``scenario`` as a Diagram named ``world``.

    The scenario's ``simulation.mode`` decides how the bases move: ``plant``
    (a MultibodyPlant configured by ``plant_config``) or ``kinematic``.

    Args:
        scenario: a :class:`fpm_drake.scenario.Scenario`; its start and goal
            poses are checked to be free of obstacles first.

    Returns:
        A :class:`World`: the Diagram and handles to what is inside, with a
        :class:`WorldRobot` per robot (capsule, wheel layout and geometry, for
        the controllers).
    """
    check_free_space(scenario)
    mode = scenario.simulation.mode
    time_step = scenario.time_step()
    builder = DiagramBuilder()

    # Add the plant and the scene graph.
    plant, scene_graph = _add_plant(builder, scenario)

    # Add the robots and the static obstacles, then finalize the plant.
    setups = robot_setups(scenario)
    models = [_add_robot(plant, scene_graph, setup) for setup in setups]
    _register_static_obstacles(plant, scenario.world, hydroelastic=mode == "plant")
    plant.Finalize()
    robots = [_world_robot(plant, scene_graph, setup, model)
              for setup, model in zip(setups, models)]

    # Add the moving obstacles.
    moving = _add_moving_obstacles(builder, scene_graph, plant, scenario.world)

    # Add each robot's wheel motors and base.
    state_ports, wheel_ports, command_ports = _add_bases(builder, plant, scene_graph, robots,
                                                        mode, time_step)

    # Add each robot's sensors.
    for i, robot in enumerate(robots):
        sensors = _add_sensors(builder, plant, scene_graph, robot, scenario, i,
                               moving.geometry_ids)
        name = robot.setup.name

        # Export the robot's ports.
        builder.ExportInput(command_ports[i], f"{name}_wheel_speed_command")
        builder.ExportOutput(state_ports[i], f"{name}_state")
        builder.ExportOutput(wheel_ports[i], f"{name}_wheel_speeds")
        for port_name, port in sensors.items():
            builder.ExportOutput(port, f"{name}_{port_name}")

    # Export the world's ports.
    builder.ExportOutput(scene_graph.get_query_output_port(), "query_object")
    if moving.geometry_ids:
        builder.ExportOutput(moving.positions_output, "moving_obstacle_positions")
    diagram = builder.Build()
    diagram.set_name("world")
    return World(diagram, plant, scene_graph, robots, moving, mode)


def check_free_space(scenario) -> None:
    """Raises ScenarioError if a start or goal pose puts a robot's body (the
    shipped model's collision geometry) inside an obstacle at t = 0."""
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
    model = add_wide_robot(plant, arm=setup.arm, name=setup.name, scene_graph=scene_graph)
    model.base_joint.set_default_translation(setup.start[:2])
    model.base_joint.set_default_rotation(float(setup.start[2]))
    return model


def _world_robot(plant, scene_graph, setup: RobotSetup, model: RobotModel) -> WorldRobot:
    """The robot's capsule (given and checked, or fitted), wheel layout and
    collision geometry, read back from the finalized plant."""
    capsule = capsule_for(robot_footprint(plant, model, scene_graph), setup.capsule,
                          where=f"{setup.name}.capsule")
    wheels = wheel_layout(plant, model, scene_graph, setup.drive.max_wheel_speed)
    return WorldRobot(setup, model, capsule, wheels, model.collision_geometries())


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


def _add_bases(builder, plant, scene_graph, robots, mode: str, time_step: float):
    """Each robot's wheel motors and base: in plant mode an
    :class:`OmniBaseDrive` force on the plant and the base state picked from
    the plant's; in kinematic mode a :class:`KinematicOmniBase` whose pose goes
    to SceneGraph through ``MultibodyPositionToGeometryPose``. Returns the
    state, wheel-speed and wheel-command ports, one per robot."""
    state_ports, wheel_ports, command_ports, forces, positions = [], [], [], [], []
    for robot in robots:
        name = robot.setup.name
        command_port, wheel_port = add_wheel_motors(builder, name, robot.wheels,
                                                    robot.setup.drive, time_step)
        if mode == "plant":
            drive = builder.AddNamedSystem(f"{name}_drive", OmniBaseDrive(
                plant, robot.model, robot.wheels, robot.setup.drive))
            builder.Connect(plant.get_state_output_port(), drive.state_input)
            builder.Connect(wheel_port, drive.wheel_speeds_input)
            forces.append(drive.force_output)
            selector = builder.AddNamedSystem(f"{name}_state_estimator", MatrixGain(
                _base_state_selector(plant, robot.model)))
            builder.Connect(plant.get_state_output_port(), selector.get_input_port())
            state_ports.append(selector.get_output_port())
        else:
            base = builder.AddNamedSystem(f"{name}_base", KinematicOmniBase(
                robot.wheels, time_step, robot.setup.start))
            builder.Connect(wheel_port, base.wheel_speeds_input)
            positions.append(base.positions_output)
            state_ports.append(base.robot_state_output)
        wheel_ports.append(wheel_port)
        command_ports.append(command_port)
    if mode == "plant":
        _connect_forces(builder, plant, forces)
    else:
        _connect_kinematic_poses(builder, plant, scene_graph, robots, positions)
    return state_ports, wheel_ports, command_ports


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
    from pydrake.systems.rendering import MultibodyPositionToGeometryPose

    to_pose = builder.AddNamedSystem("positions_to_poses",
                                     MultibodyPositionToGeometryPose(plant))
    builder.Connect(to_pose.get_output_port(),
                    scene_graph.get_source_pose_port(plant.get_source_id()))
    index_sets = [_position_indices(plant, robot.model) for robot in robots]
    if len(index_sets) == 1 and np.array_equal(index_sets[0], np.arange(plant.num_positions())):
        builder.Connect(positions[0], to_pose.get_input_port())
        return
    assembler = builder.AddNamedSystem("positions_assembler", PositionsAssembler(
        plant.num_positions(), index_sets))
    builder.Connect(assembler.get_output_port(), to_pose.get_input_port())
    for i, port in enumerate(positions):
        builder.Connect(port, assembler.get_input_port(i))


def _add_sensors(builder, plant, scene_graph, robot: WorldRobot, scenario, index: int,
                 moving_geometry_ids) -> dict:
    """The robot's range sensor, obstacle detector and clearance monitor, all
    reading SceneGraph's query object. Returns their outputs by port name."""
    name = robot.setup.name
    sensors = scenario.sensors
    num_beams = scenario.controller.num_directions
    sensing_range = scenario.controller.translational.sensing_range
    frame_id = plant.GetBodyFrameIdOrThrow(robot.model.chassis.index())
    heights = robot_collision_vertices(plant, robot.model, scene_graph)[:, 2]
    reader = SceneReader(scene_graph.model_inspector(), robot.geometry_ids,
                         (heights.min(), heights.max()))
    ranges = builder.AddNamedSystem(f"{name}_range_sensor", RangeSensor(
        reader, frame_id, num_beams, sensing_range, sensors.range_noise_std,
        sensors.dropout_probability, sensors.seed + index, sensors.freeze_at,
        sensors.blackout_at))
    detector = builder.AddNamedSystem(f"{name}_obstacle_detector", ObstacleDetector(
        reader, frame_id, num_beams, sensing_range, sensors.freeze_at))
    clearance = builder.AddNamedSystem(f"{name}_clearance_monitor", ClearanceMonitor(
        robot.geometry_ids, moving_geometry_ids, sensors.clearance_max_distance))
    for system in (ranges, detector, clearance):
        builder.Connect(scene_graph.get_query_output_port(), system.query_object_input)
    builder.Connect(ranges.scan_output, detector.scan_input)
    return {"ranges": ranges.ranges_output, "range_scan": ranges.scan_output,
            "obstacles": detector.obstacles_output, "clearance": clearance.clearance_output,
            "closest": clearance.closest_output}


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
