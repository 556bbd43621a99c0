"""The scenario dataclasses: the world, the robot, the goal, the controller
and the run.

The schema has one source: the comment above each field of these dataclasses
(and of the parameter dataclasses in :mod:`fpm_drake.fpm.parameters` and
:class:`fpm_drake.fpm.capsule.Capsule`); ``docs/scenario_schema.md`` is
generated from them (:mod:`fpm_drake.schema`; a test keeps it current). Each
field's :func:`~fpm_drake.fpm.validation.bounded` metadata is its allowed range;
:meth:`Scenario.validate` checks what one field cannot check alone.

This module does not use ``from __future__ import annotations``: the YAML
loader reads the field types at run time, and string annotations would hide
them.
"""

import collections
import dataclasses
import math
import re
import typing
from dataclasses import dataclass, field

import numpy as np
from pydrake.multibody.plant import MultibodyPlantConfig

from fpm_drake.fpm.capsule import Capsule
from fpm_drake.fpm.parameters import METHODS, ControllerParams, FpmParams, method_params
from fpm_drake.fpm.planar_scene import (
    PlanarScene,
    convex_overlap,
    overlapping_obstacles,
    robot_to_world,
)
from fpm_drake.fpm.validation import (
    Bounds,
    ParameterError,
    bounded,
    check_fields,
    flag,
    require_range,
    shown,
)
from fpm_drake.scenario.limits import (
    ANGLE_LIMIT,
    DURATION_LIMIT,
    OBSTACLE_GROUPS,
    SIZE_LIMIT,
    SPEED_LIMIT,
    WORLD_LIMIT,
    ScenarioError,
    require_coordinate,
    require_point,
    require_safe_name,
    require_world_size,
)


@dataclass
class Pose2d:
    """A planar pose in the world frame."""

    # [m] position along the world x axis.
    x: float = bounded(0.0, low=-WORLD_LIMIT, high=WORLD_LIMIT)
    # [m] position along the world y axis.
    y: float = bounded(0.0, low=-WORLD_LIMIT, high=WORLD_LIMIT)
    # [rad] heading, counter-clockwise from +x.
    theta: float = bounded(0.0, low=-ANGLE_LIMIT, high=ANGLE_LIMIT)

    def validate(self, prefix: str) -> None:
        check_fields(self, prefix)

    def as_array(self) -> np.ndarray:
        return np.array([self.x, self.y, self.theta])


@dataclass
class CylinderSpec:
    """A static upright cylinder (a column)."""

    REQUIRED_KEYS: typing.ClassVar[tuple] = ('x', 'y', 'radius')

    # Optional name (shown in messages and in the scene).
    name: str = ""
    # [m] centre x.
    x: float = bounded(0.0, low=-WORLD_LIMIT, high=WORLD_LIMIT)
    # [m] centre y.
    y: float = bounded(0.0, low=-WORLD_LIMIT, high=WORLD_LIMIT)
    # [m] radius
    radius: float = bounded(0.3, low=0.0, low_inclusive=False, high=SIZE_LIMIT)
    # [m] height
    height: float = bounded(1.0, low=0.0, low_inclusive=False, high=SIZE_LIMIT)

    def validate(self, prefix: str) -> None:
        check_fields(self, prefix)


@dataclass
class BoxSpec:
    """A static upright box."""

    REQUIRED_KEYS: typing.ClassVar[tuple] = ('x', 'y', 'length', 'width')

    # Optional name (shown in messages and in the scene).
    name: str = ""
    # [m] centre x.
    x: float = bounded(0.0, low=-WORLD_LIMIT, high=WORLD_LIMIT)
    # [m] centre y.
    y: float = bounded(0.0, low=-WORLD_LIMIT, high=WORLD_LIMIT)
    # [rad] rotation about the vertical, counter-clockwise.
    yaw: float = bounded(0.0, low=-ANGLE_LIMIT, high=ANGLE_LIMIT)
    # [m] size along the box's own x axis
    length: float = bounded(1.0, low=0.0, low_inclusive=False, high=SIZE_LIMIT)
    # [m] size along the box's own y axis
    width: float = bounded(1.0, low=0.0, low_inclusive=False, high=SIZE_LIMIT)
    # [m] height
    height: float = bounded(1.0, low=0.0, low_inclusive=False, high=SIZE_LIMIT)

    def validate(self, prefix: str) -> None:
        check_fields(self, prefix)


@dataclass
class WallSpec:
    """A straight wall between two points; a box in the world and in sensing."""

    REQUIRED_KEYS: typing.ClassVar[tuple] = ('start', 'end')

    # Optional name (shown in messages and in the scene).
    name: str = ""
    # [m] [x, y] of one end.
    start: list[float] = field(default_factory=lambda: [0.0, 0.0])
    # [m] [x, y] of the other end, not equal to start.
    end: list[float] = field(default_factory=lambda: [1.0, 0.0])
    # [m] thickness
    thickness: float = bounded(0.1, low=0.0, low_inclusive=False, high=SIZE_LIMIT)
    # [m] height
    height: float = bounded(1.0, low=0.0, low_inclusive=False, high=SIZE_LIMIT)

    def validate(self, prefix: str) -> None:
        require_point(f"{prefix}.start", self.start)
        require_point(f"{prefix}.end", self.end)
        if math.dist(self.start, self.end) <= 0.0:
            raise ScenarioError(f"{prefix}: start and end must differ (a wall of length > 0)")
        check_fields(self, prefix)

    def as_box(self) -> BoxSpec:
        (x0, y0), (x1, y1) = self.start, self.end
        return BoxSpec(name=self.name, x=0.5 * (x0 + x1), y=0.5 * (y0 + y1),
                       yaw=math.atan2(y1 - y0, x1 - x0), length=math.hypot(x1 - x0, y1 - y0),
                       width=self.thickness, height=self.height)


@dataclass
class MovingCylinderSpec:
    """A cylinder that moves in the plane: from ``start`` with a constant
    ``velocity`` or, if ``waypoints`` are given, along start → waypoints at
    ``speed`` (then back to start and round again if ``loop``)."""

    REQUIRED_KEYS: typing.ClassVar[tuple] = ('start',)

    # Optional name (shown in messages and in the scene).
    name: str = ""
    # [m] radius
    radius: float = bounded(0.3, low=0.0, low_inclusive=False, high=SIZE_LIMIT)
    # [m] height
    height: float = bounded(1.0, low=0.0, low_inclusive=False, high=SIZE_LIMIT)
    # [m] [x, y] at t = 0.
    start: list[float] = field(default_factory=lambda: [0.0, 0.0])
    # [m/s] [vx, vy], constant; used when there are no waypoints.
    velocity: list[float] = field(default_factory=lambda: [0.0, 0.0])
    # [m] [[x, y], ...] visited in order after start; empty: constant velocity.
    waypoints: list[list[float]] = field(default_factory=list)
    # [m/s] speed along the waypoints
    speed: float = bounded(0.3, low=0.0, low_inclusive=False, high=SPEED_LIMIT)
    # Back to start and round again (true) or stop at the last waypoint.
    loop: bool = flag(True)

    def validate(self, prefix: str) -> None:
        check_fields(self, prefix)
        require_point(f"{prefix}.start", self.start)
        if not isinstance(self.velocity, (list, tuple)) or len(self.velocity) != 2:
            raise ScenarioError(f"{prefix}.velocity must be a list [vx, vy] of two numbers "
                                f"(got {shown(self.velocity)})")
        for axis, value in zip("xy", self.velocity):
            require_range(f"{prefix}.velocity.{axis}", value, low=-SPEED_LIMIT,
                          high=SPEED_LIMIT)
        for i, point in enumerate(self.waypoints):
            require_point(f"{prefix}.waypoints[{i}]", point)

    def position(self, t) -> np.ndarray:
        """Centre [x, y] at time(s) ``t`` [s]; shape (..., 2)."""
        t = np.asarray(t, dtype=float)
        start = np.asarray(self.start, dtype=float)
        if not self.waypoints:
            return start + t[..., None] * np.asarray(self.velocity, dtype=float)
        path = np.vstack([start, np.asarray(self.waypoints, dtype=float)])
        if self.loop:
            path = np.vstack([path, start])
        segment = np.linalg.norm(np.diff(path, axis=0), axis=1)
        arc = np.concatenate([[0.0], np.cumsum(segment)])
        s = t * self.speed
        s = np.mod(s, arc[-1]) if self.loop and arc[-1] > 0 else np.minimum(s, arc[-1])
        return np.stack([np.interp(s, arc, path[:, 0]), np.interp(s, arc, path[:, 1])], axis=-1)

    def max_speed(self) -> float:
        """[m/s] the fastest this cylinder moves."""
        return self.speed if self.waypoints else math.hypot(*self.velocity)


@dataclass
class WorldSpec:
    """The obstacles. Everything is upright and stands on the floor."""

    # Static columns.
    cylinders: list[CylinderSpec] = field(default_factory=list)
    # Static upright boxes.
    boxes: list[BoxSpec] = field(default_factory=list)
    # Straight walls.
    walls: list[WallSpec] = field(default_factory=list)
    # Cylinders moving at a constant velocity or along waypoints.
    moving_cylinders: list[MovingCylinderSpec] = field(default_factory=list)

    def validate(self, prefix: str = "world") -> None:
        require_world_size(prefix, {group: len(getattr(self, group)) for group in OBSTACLE_GROUPS})
        for group in OBSTACLE_GROUPS:
            for i, item in enumerate(getattr(self, group)):
                item.validate(f"{prefix}.{group}[{i}]")
        names = [item.name for group in OBSTACLE_GROUPS for item in getattr(self, group)
                 if item.name]
        repeated = sorted(n for n, count in collections.Counter(names).items() if count > 1)
        if repeated:
            raise ScenarioError(f"{prefix}: obstacle names must be unique; repeated: "
                                f"{', '.join(repeated)}")

    def all_boxes(self) -> list[BoxSpec]:
        """Boxes and walls (walls converted to boxes)."""
        return list(self.boxes) + [wall.as_box() for wall in self.walls]

    def planar_scene(self, t: float = 0.0, moving: bool = True) -> PlanarScene:
        """The obstacles at time ``t`` cut by the sensing plane (world frame);
        without the moving cylinders if ``moving`` is False."""
        circles = [[c.x, c.y, c.radius] for c in self.cylinders]
        if moving:
            circles += [[*m.position(t), m.radius] for m in self.moving_cylinders]
        boxes = [[b.x, b.y, b.yaw, 0.5 * b.length, 0.5 * b.width] for b in self.all_boxes()]
        return PlanarScene(circles=circles, boxes=boxes)


ARM_SIDES = ("none", "left", "right")
ROBOT_MODEL_URL = "package://fpm_drake/wide_robot.urdf"
"""The shipped wide robot (:data:`fpm_drake.robot_model.ROBOT_URL`)."""
MAX_WHEELS = 12
"""The most wheels a robot.drive.failed_wheel can name."""


@dataclass
class DriveSpec:
    """The omni base's actuation (the wheel layout itself comes from the model)."""

    # [m/s] wheel surface-speed limit; the IK scales the whole twist to respect
    # it (eq. 23).
    max_wheel_speed: float = bounded(1.0, low=0.0, low_inclusive=False)
    # [s] first-order lag of each wheel motor.
    motor_time_constant: float = bounded(0.05, low=0.0)
    # [s] time constant of the force that makes the base follow the wheels'
    # twist (plant mode).
    tracking_time_constant: float = bounded(0.05, low=0.0, low_inclusive=False)
    # [N] limit of that force.
    max_force: float = bounded(400.0, low=0.0, low_inclusive=False)
    # [N m] limit of the yaw torque.
    max_torque: float = bounded(100.0, low=0.0, low_inclusive=False)
    # Inject a wheel failure: 1-n in the model's wheel order (the shipped
    # robot's is eq. (23)'s: front-right, front-left, back-left, back-right);
    # 0 for none. At most the model's number of wheels (checked when the
    # world is built).
    failed_wheel: int = bounded(0, integer=True, low=0, high=MAX_WHEELS)
    # [s] when the wheel fails.
    failure_time: float = bounded(0.0, low=0.0, high=DURATION_LIMIT)
    # free (the motor stops driving, the wheel rolls freely) | locked (it seizes).
    failure_mode: str = bounded("free", choices=("free", "locked"))

    def validate(self, prefix: str = "robot.drive") -> None:
        check_fields(self, prefix)


@dataclass
class RobotSpec:
    """The wide robot."""

    # Its initial pose.
    start: Pose2d = field(default_factory=Pose2d)
    # The controller's capsule case (Ca, CL, CR); null fits it to the robot
    # model's collision geometry (fpm_drake.robot_model). A given capsule must
    # contain that geometry (checked), and its reach Ca + max(CL, CR) must be
    # shorter than controller.translational.sensing_range.
    capsule: Capsule | None = None
    # none | left | right: an arm held out to that side (paper Fig. 1), which
    # makes the body, and its capsule, asymmetric.
    arm: str = bounded("none", choices=ARM_SIDES)
    # The robot's model: a URDF or SDFormat file (relative to the scenario
    # file) or a package:// URL (Drake's PackageMap; ROS_PACKAGE_PATH is read
    # for other packages than fpm_drake). Its wheels, capsule, footprint and
    # mass are read from it (docs/robots.md: the convention). Shipped:
    # package://fpm_drake/wide_robot.urdf (1.0 x 0.4 m, four omni wheels),
    # mecanum_cart.urdf (1.4 x 0.6 m, four mecanum wheels),
    # three_omni_base.urdf (0.9 x 0.45 m, three omni wheels).
    model: str = ROBOT_MODEL_URL
    # Wheel-speed limit, motor lag, base tracking and injected wheel faults.
    drive: DriveSpec = field(default_factory=DriveSpec)

    def validate(self, prefix: str = "robot") -> None:
        self.start.validate(f"{prefix}.start")
        if self.capsule is not None:
            self.capsule.validate(f"{prefix}.capsule")
        check_fields(self, prefix)
        self.drive.validate(f"{prefix}.drive")


@dataclass
class GoalSpec:
    """The goal pose and when it counts as reached."""

    REQUIRED_KEYS: typing.ClassVar[tuple] = ('x', 'y')

    # [m] goal x.
    x: float = bounded(0.0, low=-WORLD_LIMIT, high=WORLD_LIMIT)
    # [m] goal y.
    y: float = bounded(0.0, low=-WORLD_LIMIT, high=WORLD_LIMIT)
    # [rad] the goal heading.
    theta: float = bounded(0.0, low=-ANGLE_LIMIT, high=ANGLE_LIMIT)
    # [m] reached within this distance.
    position_tolerance: float = bounded(0.05, low=0.0, low_inclusive=False, high=SIZE_LIMIT)
    # [rad] and within this heading error (methods that control the heading).
    heading_tolerance: float = bounded(0.05, low=0.0, low_inclusive=False, high=math.pi)

    def validate(self, prefix: str = "goal") -> None:
        check_fields(self, prefix)

    def as_array(self) -> np.ndarray:
        return np.array([self.x, self.y, self.theta])


@dataclass
class OtherRobotSpec:
    """Another wide robot, running its own FPM controllers with the scenario's
    controller settings. The robots see each other only through their sensors
    (a chassis is a box to the detector and the range scan)."""

    REQUIRED_KEYS: typing.ClassVar[tuple] = ('start', 'goal')

    # Model instance name and port prefix: snake_case, unique, not "robot";
    # default robot_<i+1>.
    name: str = ""
    # Its start pose.
    start: Pose2d = field(default_factory=Pose2d)
    # Its goal.
    goal: GoalSpec = field(default_factory=GoalSpec)
    # capsule | circle.
    method: str = bounded("capsule", choices=METHODS)
    # none | left | right, as for the main robot.
    arm: str = bounded("none", choices=ARM_SIDES)
    # As for the main robot: null fits it to the model.
    capsule: Capsule | None = None
    # As for the main robot: its own model (a robot of another size).
    model: str = ROBOT_MODEL_URL
    # As for the main robot.
    drive: DriveSpec = field(default_factory=DriveSpec)

    def validate(self, prefix: str) -> None:
        self.start.validate(f"{prefix}.start")
        self.goal.validate(f"{prefix}.goal")
        check_fields(self, prefix)
        if self.capsule is not None:
            self.capsule.validate(f"{prefix}.capsule")
        self.drive.validate(f"{prefix}.drive")
        if self.name and not re.fullmatch(r"[a-z][a-z0-9_]*", self.name):
            raise ScenarioError(f"{prefix}.name must be snake_case (a-z, 0-9, _), starting "
                                f"with a letter (got {shown(self.name)})")


@dataclass
class SensorSpec:
    """Sensor imperfections and injected sensor faults (all off by default)."""

    # [m] sigma of Gaussian noise added to every beam.
    range_noise_std: float = bounded(0.0, low=0.0, high=SIZE_LIMIT)
    # Chance that a beam has no valid return (reads NaN).
    dropout_probability: float = bounded(0.0, low=0.0, high=1.0)
    # Seeds the noise: the same seed gives the same scans.
    seed: int = bounded(0, integer=True, low=0, high=2**32 - 1)
    # [m] the clearance monitor reports at most this (farther pairs are pruned).
    clearance_max_distance: float = bounded(1.0, low=0.0, low_inclusive=False, high=SIZE_LIMIT)
    # [s] from this time on the sensors repeat their last frame (a frozen
    # driver); < 0: never.
    freeze_at: float = bounded(-1.0, low=-DURATION_LIMIT, high=DURATION_LIMIT)
    # [s] from this time on every beam reads NaN and nothing is detected
    # (blind sensors); < 0: never.
    blackout_at: float = bounded(-1.0, low=-DURATION_LIMIT, high=DURATION_LIMIT)

    def validate(self, prefix: str = "sensors") -> None:
        check_fields(self, prefix)


MIN_LOG_PERIOD = 1e-3
"""[s] the shortest log period accepted."""


MAX_LOG_SAMPLES = 1e6
"""The most log samples a run may keep (memory: every channel is kept)."""


SIMULATION_MODES = ("plant", "kinematic")


@dataclass
class SimulationSpec:
    """How a scenario is simulated (the plant's own settings: ``plant_config``)."""

    # plant (MultibodyPlant dynamics and contact) | kinematic (the base
    # integrates the wheels' twist; the same systems otherwise).
    mode: str = bounded("plant", choices=SIMULATION_MODES)
    # [s] the kinematic base's step; without dynamics nothing is gained below
    # the control period, so that is the default. In kinematic mode at most
    # controller.control_period.
    kinematic_time_step: float = bounded(0.05, low=0.0, low_inclusive=False, high=1.0)
    # [s] the time limit.
    duration: float = bounded(60.0, low="controller.control_period", high=DURATION_LIMIT)
    # [s] stop and flag "stuck" when the robot has not come closer to the goal
    # (along the planned path, with guidance) by stuck_progress within this
    # time; 0 disables.
    stuck_time: float = bounded(15.0, low=0.0, high=DURATION_LIMIT)
    # [m] the progress that counts (distance + 0.5 m/rad x heading error).
    stuck_progress: float = bounded(0.1, low=0.0, low_inclusive=False, high=SIZE_LIMIT)
    # [s] period of the trajectory log; also at least duration / 1e6 (a log
    # keeps at most a million samples).
    log_period: float = bounded(0.05, low=MIN_LOG_PERIOD, high="duration")
    # End the run at the first contact ("collided"); false: count (and
    # classify) contacts and go on.
    stop_on_contact: bool = flag(True)

    def validate(self, prefix: str = "simulation", root=None) -> None:
        check_fields(self, prefix, root)


def default_plant_config() -> MultibodyPlantConfig:
    """The plant settings used unless a scenario gives ``plant_config``: a
    1e-2 s discrete step, hydroelastic contact with a point-contact fallback
    (box–box point contact chatters, see :mod:`fpm_drake.world`) and the
    lagged contact approximation."""
    return MultibodyPlantConfig(time_step=0.01, contact_model="hydroelastic_with_fallback",
                                discrete_contact_approximation="lagged")


CONTACT_MODELS = ("point", "hydroelastic", "hydroelastic_with_fallback")


CONTACT_APPROXIMATIONS = ("tamsi", "sap", "similar", "lagged")


PLANT_CONFIG_BOUNDS = {
    "time_step": Bounds(low=0.0, low_inclusive=False, high="controller.control_period"),
    "use_sampled_output_ports": Bounds(choices=(True, False)),
    "penetration_allowance": Bounds(low=0.0, low_inclusive=False, high=SIZE_LIMIT),
    "stiction_tolerance": Bounds(low=0.0, low_inclusive=False, high=SPEED_LIMIT),
    "contact_model": Bounds(choices=CONTACT_MODELS),
    "discrete_contact_approximation": Bounds(choices=CONTACT_APPROXIMATIONS),
    "sap_near_rigid_threshold": Bounds(low=0.0, high=SIZE_LIMIT),
    "contact_surface_representation": Bounds(choices=("triangle", "polygon")),
    "adjacent_bodies_collision_filters": Bounds(choices=(True, False)),
}
"""What the scenario accepts in Drake's MultibodyPlantConfig (in the
simulation mode that uses them: the time step is checked in plant mode)."""


@dataclass
class Scenario:
    """A whole scenario."""

    REQUIRED_KEYS: typing.ClassVar[tuple] = ('name',)

    # Identifier and the default output folder name: 1-100 letters, digits
    # and _ . + - (no separators, no '..').
    name: str = "unnamed"
    # Free text.
    description: str = ""
    # capsule (Method II, the paper's proposal) | circle (Method I: a 0.6 m
    # circle, no rotation control).
    method: str = bounded("capsule", choices=METHODS)
    # The wide robot.
    robot: RobotSpec = field(default_factory=RobotSpec)
    # The goal pose and its tolerances.
    goal: GoalSpec = field(default_factory=GoalSpec)
    # The obstacles.
    world: WorldSpec = field(default_factory=WorldSpec)
    # The FPM controllers.
    controller: ControllerParams = field(default_factory=ControllerParams)
    # Sensor noise and injected sensor faults.
    sensors: SensorSpec = field(default_factory=SensorSpec)
    # How the run is simulated and when it stops.
    simulation: SimulationSpec = field(default_factory=SimulationSpec)
    # Drake's MultibodyPlantConfig for plant mode (time step, contact model,
    # ...); the values it accepts are listed with its table below.
    plant_config: MultibodyPlantConfig = field(default_factory=default_plant_config)
    # More wide robots, each running its own FPM.
    other_robots: list[OtherRobotSpec] = field(default_factory=list)
    # Waypoints [x, y, theta] visited after the goal, round and round (the
    # goal's tolerances apply): reaching one does not end the run.
    patrol: list[list[float]] = field(default_factory=list)

    def validate(self) -> "Scenario":
        """Checks every value (no Drake system is built); returns self. The
        obstacle-free start and goal poses need the robot's body: see
        :meth:`check_free_space`."""
        require_safe_name("name", self.name)
        check_fields(self)
        self.robot.validate("robot")
        self.goal.validate("goal")
        self.world.validate("world")
        self.sensors.validate("sensors")
        try:
            self.controller.validate()
            self.fpm_params(self.robot.capsule or Capsule())
        except ParameterError as error:
            raise ScenarioError(f"controller.{error}") from None
        self.simulation.validate("simulation", root=self)
        self._check_time_steps()
        for name, bounds in PLANT_CONFIG_BOUNDS.items():
            if name != "time_step":
                bounds.check(f"plant_config.{name}", getattr(self.plant_config, name))
        for i, other in enumerate(self.other_robots):
            other.validate(f"other_robots[{i}]")
        for i, waypoint in enumerate(self.patrol):
            if not isinstance(waypoint, (list, tuple)) or len(waypoint) != 3:
                raise ScenarioError(f"patrol[{i}] must be [x, y, theta] (got {shown(waypoint)})")
            require_coordinate(f"patrol[{i}].x", waypoint[0])
            require_coordinate(f"patrol[{i}].y", waypoint[1])
            require_range(f"patrol[{i}].theta", waypoint[2], low=-ANGLE_LIMIT, high=ANGLE_LIMIT)
        names = self.robot_names()
        duplicated = sorted(n for n, count in collections.Counter(names).items() if count > 1)
        if duplicated:
            raise ScenarioError(f"other_robots: robot names must be unique; repeated: "
                                f"{', '.join(duplicated)}")
        require_range("simulation.log_period", self.simulation.log_period,
                      low=self.simulation.duration / MAX_LOG_SAMPLES)
        sensing_range = self.controller.translational.sensing_range
        for where, capsule in [("robot.capsule", self.robot.capsule)] + [
                (f"other_robots[{i}].capsule", o.capsule)
                for i, o in enumerate(self.other_robots)]:
            if capsule is not None:
                reach = capsule.reach
                if reach >= sensing_range:
                    raise ScenarioError(
                        f"{where} reaches {reach:g} m from the centre, beyond "
                        f"controller.translational.sensing_range = {sensing_range:g} m: "
                        f"the robot could not sense past its own body; make the capsule "
                        f"smaller or the range larger")
        return self

    def _check_time_steps(self) -> None:
        """The simulation mode's step is at most the control period; a step
        left at its default is named as such, with what can be changed."""
        period = self.controller.control_period
        if self.simulation.mode == "plant":
            key, step, default = ("plant_config.time_step", self.plant_config.time_step,
                                  default_plant_config().time_step)
        else:
            key, step, default = ("simulation.kinematic_time_step",
                                  self.simulation.kinematic_time_step,
                                  SimulationSpec().kinematic_time_step)
        require_range(key, step, low=0.0, low_inclusive=False)
        if step > period:
            given = "its default" if step == default else "as given"
            raise ScenarioError(f"{key} = {step:g} s ({given}) is longer than "
                                f"controller.control_period = {period:g} s; set {key} to at "
                                f"most {period:g} s, or a longer control period")

    def time_step(self) -> float:
        """[s] the discrete step of the simulation mode: the plant's
        (``plant_config.time_step``) or the kinematic base's."""
        if self.simulation.mode == "plant":
            return self.plant_config.time_step
        return self.simulation.kinematic_time_step

    def replaced(self, method: str | None = None, mode: str | None = None,
                 duration: float | None = None) -> "Scenario":
        """A validated copy with the method, simulation mode or duration
        replaced; the scenario itself (validated when it was loaded) where
        nothing is replaced."""
        if method is None and mode is None and duration is None:
            return self
        simulation = self.simulation
        if mode is not None or duration is not None:
            simulation = dataclasses.replace(simulation, mode=mode or simulation.mode,
                                             duration=duration or simulation.duration)
        return dataclasses.replace(self, method=method or self.method,
                                   simulation=simulation).validate()

    def obstacle_name(self, kind: str, index: int) -> str:
        """The scenario path of the index-th circle or box of planar_scene()."""
        world = self.world
        if kind == "circle":
            if index < len(world.cylinders):
                spec, path = world.cylinders[index], f"world.cylinders[{index}]"
            else:
                j = index - len(world.cylinders)
                spec, path = world.moving_cylinders[j], f"world.moving_cylinders[{j}]"
        elif index < len(world.boxes):
            spec, path = world.boxes[index], f"world.boxes[{index}]"
        else:
            j = index - len(world.boxes)
            spec, path = world.walls[j], f"world.walls[{j}]"
        return f"{path}{f' ({spec.name})' if spec.name else ''}"

    def robot_poses(self) -> list[tuple[str, np.ndarray, object]]:
        """Every pose a robot must be able to stand at: (where, pose, the
        robot's spec) for the start and goal of each robot and the patrol
        waypoints."""
        poses = [("robot.start", self.robot.start.as_array(), self.robot),
                 ("goal", self.goal.as_array(), self.robot)]
        poses += [(f"patrol[{i}]", np.asarray(w, dtype=float), self.robot)
                  for i, w in enumerate(self.patrol)]
        for i, other in enumerate(self.other_robots):
            poses += [(f"other_robots[{i}].start", other.start.as_array(), other),
                      (f"other_robots[{i}].goal", other.goal.as_array(), other)]
        return poses

    def check_free_space(self, outlines) -> None:
        """Raises ScenarioError if a robot's body overlaps an obstacle at any of
        :meth:`robot_poses` (moving obstacles at t = 0, for the starts), or two
        robots' bodies overlap at their starts.

        Args:
            outlines: ``outlines(arm, model)`` → the body's convex floor
                outlines in the robot frame
                (:func:`fpm_drake.robot_model.model_outlines`).
        """
        scene_at_start = self.world.planar_scene(0.0)
        static = self.world.planar_scene(0.0, moving=False)
        placed = []
        for where, pose, spec in self.robot_poses():
            polygons = [robot_to_world(outline, pose)
                        for outline in outlines(spec.arm, spec.model)]
            starting = where.endswith("start")
            hits = overlapping_obstacles(scene_at_start if starting else static, polygons)
            if hits:
                x, y, theta = pose
                raise ScenarioError(
                    f"{where} ({x:g}, {y:g}, {theta:g}) puts the robot's body inside "
                    f"{', '.join(self.obstacle_name(*h) for h in hits)}; move it to free space")
            if starting:
                placed.append((where, polygons))
        for i, (where_a, a) in enumerate(placed):
            for where_b, b in placed[i + 1:]:
                if any(convex_overlap(p, q) for p in a for q in b):
                    raise ScenarioError(f"{where_a} and {where_b} put two robots' bodies "
                                        f"on top of each other; move one")

    def robot_names(self) -> list[str]:
        """The main robot's name ("robot") and the others' (defaults filled in)."""
        return ["robot"] + [other.name or f"robot_{i + 1}"
                            for i, other in enumerate(self.other_robots)]

    def fpm_params(self, capsule: Capsule, method: str | None = None) -> FpmParams:
        """The controller parameters for this scenario's method.

        ``capsule`` is the robot's capsule (the scenario's, or one fitted to
        the model); Method I replaces it by its circle. ``method`` defaults to
        the scenario's (other robots pass their own).
        """
        try:
            base = FpmParams.of(self.controller, capsule)
        except ParameterError as error:
            raise ScenarioError(f"controller.{error}") from None
        return method_params(method or self.method, base)
