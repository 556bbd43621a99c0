"""FPM as a component of your own Drake diagram: :func:`add_fpm_navigation`.

Build a MultibodyPlant and SceneGraph in a ``DiagramBuilder`` yourself — your
robot's URDF or SDFormat model on a PlanarJoint, your obstacles as collision
geometry — finalize the plant, and add one robot's navigation with one call,
in the style of Drake's ``Apply*Config(config=…, builder=…)`` builders::

    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.005), builder)
    (robot,) = Parser(plant).AddModels("my_base.urdf")
    plant.AddJoint(PlanarJoint("base", plant.world_frame(), chassis_frame))
    ...  # obstacles
    plant.Finalize()
    navigation = add_fpm_navigation(builder=builder, plant=plant, scene_graph=scene_graph,
                                    model_instance=robot,
                                    config=FpmNavigationConfig(goal=GoalSpec(x=5.0)))

It adds what :func:`fpm_drake.simulation.make_closed_loop` builds for a robot
of a scenario, with the same builders: the wheel interface (wheel motors with
their lag, the base drive that turns wheel speeds into the force on the
PlanarJoint), the sensors (a range scan, the obstacle detector and a
clearance monitor, all reading SceneGraph's query object), the FPM
controller (both halves, the governor, the wheel kinematics), the path
guidance and the tracker of moving obstacles. The wheels, capsule,
footprint and mass come from the model (:mod:`fpm_drake.robot_model`: its
convention). Example: ``examples/own_robot.py``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from fpm_drake.fpm.capsule import Capsule
from fpm_drake.fpm.parameters import ControllerParams, FpmParams, method_params
from fpm_drake.fpm.validation import ParameterError, require_choice, require_range
from fpm_drake.navigation.robot_controllers import (
    NavigationConfig,
    RobotControllers,
    RobotPorts,
    add_fpm_controllers,
)
from fpm_drake.robot_model import RobotModel, chassis_and_wheels
from fpm_drake.scenario import DriveSpec, GoalSpec, SensorSpec
from fpm_drake.world import RobotSetup, World, add_robot_hardware, connect_bases, world_robot


@dataclass(frozen=True)
class FpmNavigationConfig:
    """What :func:`add_fpm_navigation` builds for one robot.

    Attributes:
        goal: the goal pose and its tolerances.
        controller: the FPM settings (a scenario's ``controller`` block,
            guidance included; ``guidance.mode: known`` needs ``known_scene``).
        method: "capsule" (Method II) or "circle" (Method I).
        capsule: the capsule case, or None to fit it to the model's collision
            geometry (a given one is checked to contain it).
        sensors: the range sensor's noise and faults (its seed seeds the noise).
        drive: the wheel-speed limit, motor lag and base tracking.
        name: the prefix of the added systems' names.
        known_scene: the static obstacles as a
            :class:`fpm_drake.fpm.planar_scene.PlanarScene`, for a known map.
        patrol: waypoints (x, y, θ) after the goal, visited round and round.
        base: "plant": the drive's force moves the robot in the stepped plant;
            "kinematic": a :class:`fpm_drake.world.KinematicOmniBase` integrates
            the wheel speeds and poses the geometry of a plant that is not
            stepped (one that is not in the builder).
        kinematic_time_step: [s] the kinematic base's and the motors' step
            (a plant base steps with the plant).
        publish_pmfs: the controller outputs its PMFs (for the decision figure).
    """

    goal: GoalSpec
    controller: ControllerParams = field(default_factory=ControllerParams)
    method: str = "capsule"
    capsule: Capsule | None = None
    sensors: SensorSpec = field(default_factory=SensorSpec)
    drive: DriveSpec = field(default_factory=DriveSpec)
    name: str = "robot"
    known_scene: object = None
    patrol: tuple = ()
    base: str = "plant"
    kinematic_time_step: float = 0.05
    publish_pmfs: bool = False


@dataclass
class FpmNavigation:
    """The systems :func:`add_fpm_navigation` added, and its ports.

    Attributes:
        robot: the :class:`fpm_drake.world.WorldRobot` (model handles, the
            capsule, the wheel layout, the footprint).
        params: the FPM parameters the controller runs with.
        controllers: the goal source, FPM controller, mapper, guidance and
            tracker (:class:`fpm_drake.navigation.RobotControllers`).
        ports: the robot's state, scan, obstacles, wheel speeds and command.
        base_output: with a plant base the drive's generalized force on the
            plant, with a kinematic one the base's positions (x, y, θ, wheel
            angles); connected to the plant unless asked otherwise.
        sensors: every sensor output by name (``ranges``, ``range_scan``,
            ``obstacles``, ``clearance``: the true body clearance [m] from
            Drake's signed distances, ``closest``).
        base: "plant" or "kinematic" (:attr:`FpmNavigationConfig.base`).
    """

    robot: object
    params: FpmParams
    controllers: RobotControllers
    ports: RobotPorts
    base_output: object
    sensors: dict
    base: str

    @property
    def clearance_output(self):
        """The true body clearance [m] output."""
        return self.sensors["clearance"]


def add_fpm_navigation(*, builder, plant, scene_graph, model_instance,
                       config: FpmNavigationConfig, connect_base: bool = True
                       ) -> FpmNavigation:
    """Adds one robot's navigation to ``builder`` for ``model_instance`` of a
    finalized ``plant`` (see the module docstring).

    The instance's root link is the chassis, attached to the world by a
    PlanarJoint; its wheels follow :mod:`fpm_drake.robot_model`'s convention.
    With ``connect_base`` the base drives the plant at once: the drive's force
    goes into the plant's applied generalized force input, or a kinematic
    base's positions pose the plant's geometry in SceneGraph. For several
    robots in one plant leave it False and connect them all with
    :func:`connect_fpm_navigations`.

    Raises:
        ParameterError: the plant is not finalized or does not fit the base,
            the model has no chassis on a PlanarJoint or no holonomic wheels,
            the capsule does not contain the body, or a setting is out of range.
    """
    require_choice("base", config.base, ("plant", "kinematic"))
    require_choice("method", config.method, ("capsule", "circle"))
    require_range("kinematic_time_step", config.kinematic_time_step, 0.0, 1.0,
                  low_inclusive=False)
    _check_plant(builder, plant, scene_graph, config.base, connect_base)
    step = plant.time_step() if config.base == "plant" else config.kinematic_time_step
    period = config.controller.control_period
    if step > period:
        key = "the plant's time_step" if config.base == "plant" else "kinematic_time_step"
        raise ParameterError(f"add_fpm_navigation: {key} must be <= controller.control_period "
                             f"= {period:g} s (got {step:g})")
    if config.controller.guidance.mode == "known" and config.known_scene is None:
        raise ParameterError("add_fpm_navigation: guidance.mode 'known' needs known_scene (the "
                             "static obstacles as a PlanarScene); or use mode 'sensed'")
    model = _robot_model(plant, model_instance)
    if not plant.GetCollisionGeometriesForBody(model.chassis):
        raise ParameterError(f"model '{plant.GetModelInstanceName(model_instance)}': its chassis "
                             f"'{model.chassis.name()}' has no collision geometry (the capsule "
                             f"and the sensors' own body are fitted to it)")
    pose = [*model.base_joint.get_default_translation(), model.base_joint.get_default_rotation()]
    # The model is the caller's, already in the plant: no file to name.
    setup = RobotSetup(config.name, pose, "none", config.capsule, config.drive, model="")
    robot = world_robot(plant, scene_graph, setup, model)
    params = method_params(config.method, FpmParams.of(config.controller, robot.capsule))
    world = World(None, plant, scene_graph, [robot], None, config.base)

    # Add the wheel interface (motors, base) and the sensors.
    hardware = add_robot_hardware(builder, world, robot, config.sensors,
                                  params.num_directions, params.translational.sensing_range,
                                  config.sensors.seed, step)
    if connect_base:
        connect_bases(builder, world, [hardware.base_output])

    # Add the FPM controllers and the guidance.
    ports = RobotPorts(hardware.state, hardware.sensors["range_scan"],
                       hardware.sensors["obstacles"], hardware.wheel_speeds,
                       hardware.wheel_speed_command)
    controllers = add_fpm_controllers(
        builder=builder, ports=ports, robot=robot, prefix=f"{config.name}_",
        config=NavigationConfig(params, config.controller.guidance, config.goal,
                                config.drive.motor_time_constant, tuple(config.patrol),
                                config.known_scene, config.publish_pmfs))
    return FpmNavigation(robot, params, controllers, ports, hardware.base_output,
                         hardware.sensors, config.base)


def connect_fpm_navigations(*, builder, plant, scene_graph, navigations) -> None:
    """Connects the bases of several robots in one ``plant`` (each added by
    :func:`add_fpm_navigation` with ``connect_base=False``): their drives'
    forces summed into the plant's applied generalized force input, or their
    kinematic bases' positions assembled into the plant's q and posed in
    SceneGraph (:func:`fpm_drake.world.connect_bases`).

    Raises:
        ParameterError: no navigation, the navigations mix plant and
            kinematic bases, one model instance comes twice, or the plant's
            force input (pose input) is connected already (a navigation added
            with ``connect_base=True``).
    """
    navigations = list(navigations)
    if not navigations:
        raise ParameterError("connect_fpm_navigations: no navigation to connect")
    bases = sorted({navigation.base for navigation in navigations})
    if len(bases) != 1:
        raise ParameterError(f"connect_fpm_navigations: the robots of one plant share one base "
                             f"kind (got {', '.join(bases)})")
    instances = [navigation.robot.model.instance for navigation in navigations]
    if len(set(instances)) != len(instances):
        raise ParameterError("connect_fpm_navigations: a model instance is given twice")
    if builder.IsConnectedOrExported(_base_input(plant, scene_graph, bases[0])):
        raise ParameterError("connect_fpm_navigations: the plant's "
                             f"{_BASE_INPUT[bases[0]]} is connected already: add every robot "
                             "with connect_base=False")
    world = World(None, plant, scene_graph, [navigation.robot for navigation in navigations],
                  None, bases[0])
    connect_bases(builder, world, [navigation.base_output for navigation in navigations])


_BASE_INPUT = {"plant": "applied generalized force input",
               "kinematic": "geometry pose input in SceneGraph"}
"""What a robot's base drives in the plant, by base kind."""


def _base_input(plant, scene_graph, base: str):
    """The input port a ``base`` base connects to: the plant's applied
    generalized force, or SceneGraph's pose input of the plant's geometry."""
    if base == "plant":
        return plant.get_applied_generalized_force_input_port()
    return scene_graph.get_source_pose_port(plant.get_source_id())


def _check_plant(builder, plant, scene_graph, base: str, connect_base: bool) -> None:
    """Raises ParameterError where ``plant`` cannot carry a ``base`` base."""
    if not plant.is_finalized():
        raise ParameterError("add_fpm_navigation: finalize the plant first")
    if not plant.geometry_source_is_registered():
        raise ParameterError("add_fpm_navigation: the plant is not registered with a "
                             "SceneGraph (use AddMultibodyPlant)")
    stepped = any(system is plant for system in builder.GetSystems())
    if base == "plant":
        if not stepped or plant.time_step() <= 0.0:
            raise ParameterError("add_fpm_navigation: base 'plant' needs a discrete plant "
                                 "(time_step > 0) in the builder (AddMultibodyPlant)")
    elif stepped:
        raise ParameterError("add_fpm_navigation: base 'kinematic' poses a plant that is not "
                             "stepped: register the plant with SceneGraph without adding it "
                             "to the builder, or use base 'plant'")
    if connect_base and builder.IsConnectedOrExported(_base_input(plant, scene_graph, base)):
        raise ParameterError(
            f"add_fpm_navigation: the plant's {_BASE_INPUT[base]} is connected already (a "
            "second robot?): pass connect_base=False and connect all robots with "
            "connect_fpm_navigations")


def _robot_model(plant, model_instance) -> RobotModel:
    """The handles of a robot model already in ``plant``: chassis, wheels and
    the PlanarJoint that carries the chassis."""
    name = plant.GetModelInstanceName(model_instance)
    chassis, wheels = chassis_and_wheels(plant, model_instance, name, free=False)
    planar = [plant.get_joint(j) for j in plant.GetJointIndices()
              if plant.get_joint(j).type_name() == "planar"
              and plant.get_joint(j).child_body().index() == chassis.index()]
    if not planar:
        raise ParameterError(f"model '{name}': its chassis '{chassis.name()}' must ride a "
                             f"PlanarJoint from the world (x, y, yaw)")
    return RobotModel(model_instance, None, chassis, wheels, planar[0], "none", name)
