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
from fpm_drake.fpm.validation import ParameterError, require_choice
from fpm_drake.robot_model import RobotModel, chassis_and_wheels
from fpm_drake.scenario import DriveSpec, GoalSpec, SensorSpec
from fpm_drake.simulation.builder import (
    NavigationConfig,
    RobotControllers,
    RobotPorts,
    add_fpm_controllers,
)
from fpm_drake.world import RobotSetup, add_plant_drive, add_robot_sensors, world_robot
from fpm_drake.world.drive import add_wheel_motors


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
        sensors: the range sensor's noise and faults.
        drive: the wheel-speed limit, motor lag and base tracking.
        name: the prefix of the added systems' names.
        known_scene: the static obstacles as a
            :class:`fpm_drake.fpm.planar_scene.PlanarScene`, for a known map.
    """

    goal: GoalSpec
    controller: ControllerParams = field(default_factory=ControllerParams)
    method: str = "capsule"
    capsule: Capsule | None = None
    sensors: SensorSpec = field(default_factory=SensorSpec)
    drive: DriveSpec = field(default_factory=DriveSpec)
    name: str = "robot"
    known_scene: object = None


@dataclass
class FpmNavigation:
    """The systems :func:`add_fpm_navigation` added, and its ports.

    Attributes:
        robot: the :class:`fpm_drake.world.WorldRobot` (model handles, the
            capsule, the wheel layout, the footprint).
        params: the FPM parameters the controller runs with.
        controllers: the goal source, FPM controller, mapper, guidance and
            tracker (:class:`fpm_drake.simulation.RobotControllers`).
        ports: the robot's state, scan, obstacles, wheel speeds and command.
        force_output: the drive's generalized force on the plant (connected
            to the plant's applied-force input unless asked otherwise).
        clearance_output: the true body clearance [m] (Drake's signed distances).
    """

    robot: object
    params: FpmParams
    controllers: RobotControllers
    ports: RobotPorts
    force_output: object
    clearance_output: object


def add_fpm_navigation(*, builder, plant, scene_graph, model_instance,
                       config: FpmNavigationConfig, connect_force: bool = True
                       ) -> FpmNavigation:
    """Adds one robot's navigation to ``builder`` for ``model_instance`` of a
    finalized, stepped ``plant`` (see the module docstring).

    The instance's root link is the chassis, attached to the world by a
    PlanarJoint; its wheels follow :mod:`fpm_drake.robot_model`'s convention.
    With ``connect_force`` the drive's force goes straight into the plant's
    applied generalized force input (leave it False to add it to your own
    forces, :attr:`FpmNavigation.force_output`).

    Raises:
        ParameterError: the plant is not finalized, the model has no chassis
            on a PlanarJoint or no holonomic wheels, the capsule does not
            contain the body, or a setting is out of range.
    """
    if not plant.is_finalized():
        raise ParameterError("add_fpm_navigation: finalize the plant first")
    if not plant.geometry_source_is_registered():
        raise ParameterError("add_fpm_navigation: the plant is not registered with a "
                             "SceneGraph (use AddMultibodyPlant)")
    force_input = plant.get_applied_generalized_force_input_port()
    if connect_force and builder.IsConnectedOrExported(force_input):
        raise ParameterError("add_fpm_navigation: the plant's applied generalized force input "
                             "is connected already (a second robot?): pass "
                             "connect_force=False and add the forces (FpmNavigation.force_output)")
    require_choice("method", config.method, ("capsule", "circle"))
    model = _robot_model(plant, model_instance)
    if not plant.GetCollisionGeometriesForBody(model.chassis):
        raise ParameterError(f"model '{plant.GetModelInstanceName(model_instance)}': its chassis "
                             f"'{model.chassis.name()}' has no collision geometry (the capsule "
                             f"and the sensors' own body are fitted to it)")
    start = plant.CreateDefaultContext()
    pose = [*model.base_joint.get_translation(start), model.base_joint.get_rotation(start)]
    # The model is the caller's, already in the plant: no file to name.
    setup = RobotSetup(config.name, pose, "none", config.capsule, config.drive, model="")
    robot = world_robot(plant, scene_graph, setup, model)
    params = method_params(config.method, FpmParams.of(config.controller, robot.capsule))
    time_step = plant.time_step()
    if time_step <= 0.0:
        raise ParameterError("add_fpm_navigation: the plant must be discrete (time_step > 0)")

    # Add the wheel interface: motors, then the drive's force on the base.
    command_port, wheel_port = add_wheel_motors(builder, config.name, robot.wheels,
                                                config.drive, time_step)
    force_port, state_port = add_plant_drive(builder, plant, robot, wheel_port)
    if connect_force:
        builder.Connect(force_port, force_input)

    # Add the sensors.
    sensors = add_robot_sensors(builder, plant, scene_graph, robot, config.sensors,
                                params.num_directions, params.translational.sensing_range,
                                config.sensors.seed)

    # Add the FPM controllers and the guidance.
    ports = RobotPorts(state_port, sensors["range_scan"], sensors["obstacles"], wheel_port,
                       command_port)
    controllers = add_fpm_controllers(
        builder=builder, ports=ports, robot=robot, prefix=f"{config.name}_",
        config=NavigationConfig(params, config.controller.guidance, config.goal,
                                config.drive.motor_time_constant, (), config.known_scene))
    return FpmNavigation(robot, params, controllers, ports, force_port, sensors["clearance"])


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
