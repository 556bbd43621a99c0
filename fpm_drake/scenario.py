"""Scenarios: the world, the robot, the goal, the controller and the run.

A scenario is a :class:`Scenario` dataclass. Files in ``diagrams/`` are loaded
with Drake's ``yaml_load_typed``; unknown keys are an error (reported with
their full path), and every value is range-checked after loading. The schema
is documented in ``diagrams/README.md``.
"""


import dataclasses
import importlib.resources
import math
import re
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from fpm_drake.fpm.capsule import Capsule
from fpm_drake.fpm.parameters import (
    METHODS,
    FpmParams,
    RotationalParams,
    SafetyParams,
    TranslationalParams,
    method_params,
)
from fpm_drake.fpm.planar_scene import PlanarScene
from fpm_drake.fpm.validation import ParameterError, require_choice, require_finite, require_range


class ScenarioError(ParameterError):
    """A scenario file or value is invalid (a ``ValueError``)."""


def _require_point(name: str, value) -> None:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ScenarioError(f"{name} must be a list [x, y] of two numbers (got {value!r})")
    require_finite(name, value)


@dataclass
class Pose2d:
    """A planar pose in the world frame: x, y [m], theta [rad, CCW from +x]."""

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0

    def validate(self, prefix: str) -> None:
        for key in ("x", "y", "theta"):
            require_range(f"{prefix}.{key}", getattr(self, key))

    def as_array(self) -> np.ndarray:
        return np.array([self.x, self.y, self.theta])


@dataclass
class CylinderSpec:
    """A static upright cylinder (a column): centre x, y [m], radius, height [m]."""

    REQUIRED_KEYS: typing.ClassVar[tuple] = ('x', 'y', 'radius')

    name: str = ""
    x: float = 0.0
    y: float = 0.0
    radius: float = 0.3
    height: float = 1.0

    def validate(self, prefix: str) -> None:
        require_range(f"{prefix}.x", self.x)
        require_range(f"{prefix}.y", self.y)
        require_range(f"{prefix}.radius", self.radius, low=0.0, low_inclusive=False)
        require_range(f"{prefix}.height", self.height, low=0.0, low_inclusive=False)


@dataclass
class BoxSpec:
    """A static upright box: centre x, y [m], yaw [rad], length (along its own
    x), width (along its own y) and height [m]."""

    REQUIRED_KEYS: typing.ClassVar[tuple] = ('x', 'y', 'length', 'width')

    name: str = ""
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    length: float = 1.0
    width: float = 1.0
    height: float = 1.0

    def validate(self, prefix: str) -> None:
        for key in ("x", "y", "yaw"):
            require_range(f"{prefix}.{key}", getattr(self, key))
        for key in ("length", "width", "height"):
            require_range(f"{prefix}.{key}", getattr(self, key), low=0.0, low_inclusive=False)


@dataclass
class WallSpec:
    """A straight wall from ``start`` to ``end`` ([x, y], m) of a thickness and
    height [m]. It is a box in the world and in sensing."""

    REQUIRED_KEYS: typing.ClassVar[tuple] = ('start', 'end')

    name: str = ""
    start: list[float] = field(default_factory=lambda: [0.0, 0.0])
    end: list[float] = field(default_factory=lambda: [1.0, 0.0])
    thickness: float = 0.1
    height: float = 1.0

    def validate(self, prefix: str) -> None:
        _require_point(f"{prefix}.start", self.start)
        _require_point(f"{prefix}.end", self.end)
        if math.dist(self.start, self.end) <= 0.0:
            raise ScenarioError(f"{prefix}: start and end must differ (a wall of length > 0)")
        require_range(f"{prefix}.thickness", self.thickness, low=0.0, low_inclusive=False)
        require_range(f"{prefix}.height", self.height, low=0.0, low_inclusive=False)

    def as_box(self) -> BoxSpec:
        (x0, y0), (x1, y1) = self.start, self.end
        return BoxSpec(name=self.name, x=0.5 * (x0 + x1), y=0.5 * (y0 + y1),
                       yaw=math.atan2(y1 - y0, x1 - x0), length=math.hypot(x1 - x0, y1 - y0),
                       width=self.thickness, height=self.height)


@dataclass
class MovingCylinderSpec:
    """A cylinder that moves in the plane.

    It starts at ``start`` and either moves with the constant ``velocity``
    ([vx, vy], m/s) or, if ``waypoints`` are given, follows start → waypoints
    at ``speed`` [m/s], then back to start and round again if ``loop``
    (otherwise it stops at the last waypoint).
    """

    REQUIRED_KEYS: typing.ClassVar[tuple] = ('start',)

    name: str = ""
    radius: float = 0.3
    height: float = 1.0
    start: list[float] = field(default_factory=lambda: [0.0, 0.0])
    velocity: list[float] = field(default_factory=lambda: [0.0, 0.0])
    waypoints: list[list[float]] = field(default_factory=list)
    speed: float = 0.3
    loop: bool = True

    def validate(self, prefix: str) -> None:
        require_range(f"{prefix}.radius", self.radius, low=0.0, low_inclusive=False)
        require_range(f"{prefix}.height", self.height, low=0.0, low_inclusive=False)
        _require_point(f"{prefix}.start", self.start)
        _require_point(f"{prefix}.velocity", self.velocity)
        for i, point in enumerate(self.waypoints):
            _require_point(f"{prefix}.waypoints[{i}]", point)
        require_range(f"{prefix}.speed", self.speed, low=0.0, low_inclusive=False)
        require_choice(f"{prefix}.loop", self.loop, (True, False))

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


@dataclass
class WorldSpec:
    """The obstacles. Everything is upright and stands on the floor."""

    cylinders: list[CylinderSpec] = field(default_factory=list)
    boxes: list[BoxSpec] = field(default_factory=list)
    walls: list[WallSpec] = field(default_factory=list)
    moving_cylinders: list[MovingCylinderSpec] = field(default_factory=list)

    def validate(self, prefix: str = "world") -> None:
        for group in ("cylinders", "boxes", "walls", "moving_cylinders"):
            for i, item in enumerate(getattr(self, group)):
                item.validate(f"{prefix}.{group}[{i}]")

    def all_boxes(self) -> list[BoxSpec]:
        """Boxes and walls (walls converted to boxes)."""
        return list(self.boxes) + [wall.as_box() for wall in self.walls]

    def planar_scene(self, t: float = 0.0) -> PlanarScene:
        """The obstacles at time ``t`` cut by the sensing plane (world frame)."""
        circles = [[c.x, c.y, c.radius] for c in self.cylinders]
        circles += [[*m.position(t), m.radius] for m in self.moving_cylinders]
        boxes = [[b.x, b.y, b.yaw, 0.5 * b.length, 0.5 * b.width] for b in self.all_boxes()]
        return PlanarScene(circles=circles, boxes=boxes)


ARM_SIDES = ("none", "left", "right")


@dataclass
class DriveSpec:
    """The omni base's actuation (the wheel layout itself comes from the model).

    Attributes:
        max_wheel_speed: wheel surface-speed limit [m/s]; the IK scales the
            whole twist to respect it (eq. 23). > 0.
        motor_time_constant: first-order lag of each wheel motor [s]. ≥ 0.
        tracking_time_constant: time constant of the force that makes the
            base follow the wheels' twist (plant mode) [s]. > 0.
        max_force: limit of that force [N]. > 0.
        max_torque: limit of the yaw torque [N·m]. > 0.
        failed_wheel: inject a wheel failure: 1–4 (eq. 23's order: front-
            right, front-left, back-left, back-right), 0 for none.
        failure_time: [s] when it fails. ≥ 0.
        failure_mode: "free" (the motor stops driving, the wheel rolls
            freely) or "locked" (the wheel seizes).
    """

    max_wheel_speed: float = 1.0
    motor_time_constant: float = 0.05
    tracking_time_constant: float = 0.05
    max_force: float = 400.0
    max_torque: float = 100.0
    failed_wheel: int = 0
    failure_time: float = 0.0
    failure_mode: str = "free"

    def validate(self, prefix: str = "robot.drive") -> None:
        require_range(f"{prefix}.max_wheel_speed", self.max_wheel_speed, low=0.0,
                      low_inclusive=False)
        require_range(f"{prefix}.motor_time_constant", self.motor_time_constant, low=0.0)
        require_range(f"{prefix}.tracking_time_constant", self.tracking_time_constant,
                      low=0.0, low_inclusive=False)
        require_range(f"{prefix}.max_force", self.max_force, low=0.0, low_inclusive=False)
        require_range(f"{prefix}.max_torque", self.max_torque, low=0.0, low_inclusive=False)
        if self.failed_wheel not in (0, 1, 2, 3, 4) or isinstance(self.failed_wheel, bool):
            raise ScenarioError(f"{prefix}.failed_wheel must be 0 (none) or 1-4 "
                                f"(got {self.failed_wheel!r})")
        require_range(f"{prefix}.failure_time", self.failure_time, low=0.0)
        require_choice(f"{prefix}.failure_mode", self.failure_mode, ("free", "locked"))


@dataclass
class RobotSpec:
    """The wide robot.

    Attributes:
        start: initial pose.
        capsule: the controller's capsule case; null fits it to the robot
            model's collision geometry (see :mod:`fpm_drake.robot_model`).
        arm: "none", or "left"/"right" for an arm held out to that side
            (paper Fig. 1), which makes the body — and its capsule — asymmetric.
        drive: wheel-speed limit, motor lag and base tracking.
    """

    start: Pose2d = field(default_factory=Pose2d)
    capsule: Capsule | None = None
    arm: str = "none"
    drive: DriveSpec = field(default_factory=DriveSpec)

    def validate(self, prefix: str = "robot") -> None:
        self.start.validate(f"{prefix}.start")
        if self.capsule is not None:
            self.capsule.validate(f"{prefix}.capsule")
        require_choice(f"{prefix}.arm", self.arm, ARM_SIDES)
        self.drive.validate(f"{prefix}.drive")


@dataclass
class GoalSpec:
    """The goal pose and when it counts as reached (position [m], heading [rad])."""

    REQUIRED_KEYS: typing.ClassVar[tuple] = ('x', 'y')

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    position_tolerance: float = 0.05
    heading_tolerance: float = 0.05

    def validate(self, prefix: str = "goal") -> None:
        for key in ("x", "y", "theta"):
            require_range(f"{prefix}.{key}", getattr(self, key))
        require_range(f"{prefix}.position_tolerance", self.position_tolerance, low=0.0,
                      low_inclusive=False)
        require_range(f"{prefix}.heading_tolerance", self.heading_tolerance, low=0.0,
                      low_inclusive=False, high=math.pi)

    def as_array(self) -> np.ndarray:
        return np.array([self.x, self.y, self.theta])


@dataclass
class ControllerSpec:
    """FPM settings (see :class:`fpm_drake.fpm.parameters.FpmParams`)."""

    num_directions: int = 360
    control_period: float = 0.05
    translational: TranslationalParams = field(default_factory=TranslationalParams)
    rotational: RotationalParams = field(default_factory=RotationalParams)
    safety: SafetyParams = field(default_factory=SafetyParams)


@dataclass
class OtherRobotSpec:
    """Another wide robot in the world, running its own FPM controllers with the
    scenario's controller settings. The robots see each other only through
    their sensors (a chassis is a box to the detector and the range scan).

    Attributes:
        name: model instance name and port prefix (snake_case, unique, not
            "robot"); default ``robot_<i+1>``.
        start, goal: its start pose and goal.
        method: "capsule" or "circle".
        arm, capsule, drive: as for the main robot.
    """

    REQUIRED_KEYS: typing.ClassVar[tuple] = ('start', 'goal')

    name: str = ""
    start: Pose2d = field(default_factory=Pose2d)
    goal: GoalSpec = field(default_factory=GoalSpec)
    method: str = "capsule"
    arm: str = "none"
    capsule: Capsule | None = None
    drive: DriveSpec = field(default_factory=DriveSpec)

    def validate(self, prefix: str) -> None:
        self.start.validate(f"{prefix}.start")
        self.goal.validate(f"{prefix}.goal")
        require_choice(f"{prefix}.method", self.method, METHODS)
        require_choice(f"{prefix}.arm", self.arm, ARM_SIDES)
        if self.capsule is not None:
            self.capsule.validate(f"{prefix}.capsule")
        self.drive.validate(f"{prefix}.drive")
        if self.name and not re.fullmatch(r"[a-z][a-z0-9_]*", self.name):
            raise ScenarioError(f"{prefix}.name must be snake_case (a-z, 0-9, _), starting "
                                f"with a letter (got {self.name!r})")


@dataclass
class SensorSpec:
    """Sensor imperfections (all off by default).

    Attributes:
        range_noise_std: σ of Gaussian noise added to every beam [m]. ≥ 0.
        dropout_probability: chance that a beam has no valid return (reads
            NaN). In [0, 1].
        seed: seeds the noise; the same seed gives the same scans.
        clearance_max_distance: the clearance monitor reports at most this
            [m] (farther pairs are pruned). > 0.
        freeze_at: [s] from this time on the sensors repeat their last frame
            (a frozen driver); < 0: never.
        blackout_at: [s] from this time on every beam reads NaN and nothing
            is detected (blind sensors); < 0: never.
    """

    range_noise_std: float = 0.0
    dropout_probability: float = 0.0
    seed: int = 0
    clearance_max_distance: float = 1.0
    freeze_at: float = -1.0
    blackout_at: float = -1.0

    def validate(self, prefix: str = "sensors") -> None:
        require_range(f"{prefix}.range_noise_std", self.range_noise_std, low=0.0)
        require_range(f"{prefix}.dropout_probability", self.dropout_probability, low=0.0,
                      high=1.0)
        if not isinstance(self.seed, int) or isinstance(self.seed, bool) or self.seed < 0:
            raise ScenarioError(f"{prefix}.seed must be an integer >= 0 (got {self.seed!r})")
        require_range(f"{prefix}.clearance_max_distance", self.clearance_max_distance, low=0.0,
                      low_inclusive=False)
        require_range(f"{prefix}.freeze_at", self.freeze_at)
        require_range(f"{prefix}.blackout_at", self.blackout_at)


SIMULATION_MODES = ("plant", "kinematic")


@dataclass
class SimulationSpec:
    """How a scenario is simulated.

    Attributes:
        mode: "plant" (MultibodyPlant dynamics, contact) or "kinematic" (the
            base integrates the wheels' twist; the same systems otherwise).
        time_step: the plant's discrete step [s]. In (0, 1].
        kinematic_time_step: the kinematic base's step [s]; without dynamics
            nothing is gained below the control period, so that is the
            default. In (0, 1].
        duration: the time limit [s]. > 0.
        stuck_time: stop and flag "stuck" when the robot has not come closer
            to the goal by ``stuck_progress`` within this time [s]; 0 disables.
        stuck_progress: the progress that counts [m]. > 0.
        log_period: period of the trajectory log [s]. > 0.
        stop_on_contact: end the run at the first contact ("collided"); if
            false, contacts are counted (and classified) and the run goes on.
    """

    mode: str = "plant"
    time_step: float = 0.01
    kinematic_time_step: float = 0.05
    duration: float = 60.0
    stuck_time: float = 15.0
    stuck_progress: float = 0.1
    log_period: float = 0.05
    stop_on_contact: bool = True

    def validate(self, prefix: str = "simulation") -> None:
        require_choice(f"{prefix}.mode", self.mode, SIMULATION_MODES)
        require_range(f"{prefix}.time_step", self.time_step, low=0.0, low_inclusive=False,
                      high=1.0)
        require_range(f"{prefix}.kinematic_time_step", self.kinematic_time_step, low=0.0,
                      low_inclusive=False, high=1.0)
        require_range(f"{prefix}.duration", self.duration, low=0.0, low_inclusive=False)
        require_range(f"{prefix}.stuck_time", self.stuck_time, low=0.0)
        require_range(f"{prefix}.stuck_progress", self.stuck_progress, low=0.0,
                      low_inclusive=False)
        require_range(f"{prefix}.log_period", self.log_period, low=0.0, low_inclusive=False)
        require_choice(f"{prefix}.stop_on_contact", self.stop_on_contact, (True, False))

    def step_for(self, mode: str) -> float:
        """The discrete step of ``mode``."""
        return self.time_step if mode == "plant" else self.kinematic_time_step


@dataclass
class Scenario:
    """A whole scenario.

    Attributes:
        name: identifier, used for the output folder.
        description: free text.
        method: "capsule" (Method II, the paper's proposal) or "circle"
            (Method I: a 0.6 m circle, no rotation control).
        robot, goal, world, controller, sensors, simulation: see their classes.
        other_robots: more wide robots, each running its own FPM.
        patrol: waypoints [x, y, theta] visited after the goal, round and
            round (the goal's tolerances apply): reaching one does not end the
            run, only the time limit, a contact or getting stuck do.
    """

    REQUIRED_KEYS: typing.ClassVar[tuple] = ('name',)

    name: str = "unnamed"
    description: str = ""
    method: str = "capsule"
    robot: RobotSpec = field(default_factory=RobotSpec)
    goal: GoalSpec = field(default_factory=GoalSpec)
    world: WorldSpec = field(default_factory=WorldSpec)
    controller: ControllerSpec = field(default_factory=ControllerSpec)
    sensors: SensorSpec = field(default_factory=SensorSpec)
    simulation: SimulationSpec = field(default_factory=SimulationSpec)
    other_robots: list[OtherRobotSpec] = field(default_factory=list)
    patrol: list[list[float]] = field(default_factory=list)

    def validate(self) -> "Scenario":
        if not isinstance(self.name, str) or not self.name.strip():
            raise ScenarioError(f"name must be a non-empty string (got {self.name!r})")
        require_choice("method", self.method, METHODS)
        self.robot.validate("robot")
        self.goal.validate("goal")
        self.world.validate("world")
        self.sensors.validate("sensors")
        self.simulation.validate("simulation")
        for i, other in enumerate(self.other_robots):
            other.validate(f"other_robots[{i}]")
        for i, waypoint in enumerate(self.patrol):
            if not isinstance(waypoint, (list, tuple)) or len(waypoint) != 3:
                raise ScenarioError(f"patrol[{i}] must be [x, y, theta] (got {waypoint!r})")
            require_finite(f"patrol[{i}]", waypoint)
        names = self.robot_names()
        duplicated = sorted({n for n in names if names.count(n) > 1})
        if duplicated:
            raise ScenarioError(f"other_robots: robot names must be unique; repeated: "
                                f"{', '.join(duplicated)}")
        self._check_free("robot.start", self.robot.start.as_array(), self.robot.arm)
        self._check_free("goal", self.goal.as_array(), self.robot.arm)
        for i, other in enumerate(self.other_robots):
            self._check_free(f"other_robots[{i}].start", other.start.as_array(), other.arm)
        self.fpm_params(self.robot.capsule or Capsule())  # validates the controller block
        return self

    def _obstacle_name(self, kind: str, index: int) -> str:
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

    def _check_free(self, where: str, pose, arm: str) -> None:
        """The robot's footprint at ``pose`` must not overlap an obstacle (at t = 0)."""
        from fpm_drake.fpm.planar_scene import overlapping_obstacles, robot_to_world
        from fpm_drake.robot_model import model_outlines

        x, y, theta = pose
        polygons = [robot_to_world(outline, pose) for outline in model_outlines(arm)]
        hits = overlapping_obstacles(self.world.planar_scene(0.0), polygons)
        if hits:
            raise ScenarioError(
                f"{where} ({x:g}, {y:g}, {theta:g}) puts the robot's body inside "
                f"{', '.join(self._obstacle_name(*h) for h in hits)}; move it to free space")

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
        c = self.controller
        try:
            base = FpmParams(capsule=capsule, num_directions=c.num_directions,
                             translational=c.translational, rotational=c.rotational,
                             control_period=c.control_period, safety=c.safety)
        except ParameterError as error:
            raise ScenarioError(f"controller.{error}") from None
        return method_params(method or self.method, base)


def check_keys(data, schema, path: str) -> None:
    """Rejects YAML keys the schema does not have, mappings that lack a key the
    schema requires (``REQUIRED_KEYS``: e.g. an obstacle's position), and values
    of the wrong kind (a word for a number, a mapping for a list), naming the
    full path."""
    origin = typing.get_origin(schema)
    args = typing.get_args(schema)
    if origin is typing.Union or origin is types.UnionType:  # X | None
        inner = [a for a in args if a is not type(None)]
        if data is not None and len(inner) == 1:
            check_keys(data, inner[0], path)
        return
    if origin is list:
        if not isinstance(data, list):
            raise ScenarioError(f"{path} must be a list (got {data!r})")
        for i, item in enumerate(data):
            check_keys(item, args[0], f"{path}[{i}]")
        return
    if origin is dict:
        if not isinstance(data, dict):
            raise ScenarioError(f"{path} must be a mapping (got {data!r})")
        for key, item in data.items():
            check_keys(item, args[1], f"{path}.{key}")
        return
    if schema is bool:
        if not isinstance(data, bool):
            raise ScenarioError(f"{path} must be true or false (got {data!r})")
        return
    if schema in (int, float):
        kinds = (int,) if schema is int else (int, float)
        if isinstance(data, bool) or not isinstance(data, kinds):
            raise ScenarioError(f"{path} must be {'an integer' if schema is int else 'a number'}"
                                f" (got {data!r})")
        return
    if schema is str:
        if not isinstance(data, str):
            raise ScenarioError(f"{path} must be a string (got {data!r})")
        return
    if dataclasses.is_dataclass(schema):
        if not isinstance(data, dict):
            raise ScenarioError(f"{path or 'scenario'} must be a mapping of "
                                f"{', '.join(f.name for f in dataclasses.fields(schema))} "
                                f"(got {data!r})")
        hints = typing.get_type_hints(schema)
        names = [f.name for f in dataclasses.fields(schema)]
        for key, value in data.items():
            where = f"{path}.{key}" if path else str(key)
            if key not in names:
                raise ScenarioError(f"unknown key '{where}'; allowed keys here: "
                                    f"{', '.join(names)}")
            check_keys(value, hints[key], where)
        for key in getattr(schema, "REQUIRED_KEYS", ()):
            if key not in data:
                where = f"{path}.{key}" if path else key
                raise ScenarioError(f"missing key '{where}' (required; "
                                    f"{schema.__name__} needs {', '.join(schema.REQUIRED_KEYS)})")


def load_scenario(path=None, *, data: str | None = None) -> Scenario:
    """Loads and validates a scenario from a YAML file (or a YAML string).

    Raises:
        ScenarioError: unknown keys, wrong types or values out of range; the
            message names the field.
        FileNotFoundError: no such file.
    """
    if (path is None) == (data is None):
        raise TypeError("pass exactly one of path or data")
    source = str(path) if path is not None else "<string>"
    text = Path(path).read_text() if path is not None else data
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise ScenarioError(f"{source}: not valid YAML: {error}") from None
    if raw is None:
        raw = {}
    check_keys(raw, Scenario, "")
    from pydrake.common.yaml import yaml_load_typed

    try:
        scenario = yaml_load_typed(schema=Scenario, data=text)
    except (RuntimeError, ValueError, TypeError, AssertionError) as error:
        raise ScenarioError(f"{source}: {error}") from None
    try:
        return scenario.validate()
    except ParameterError as error:  # ScenarioError included
        raise ScenarioError(f"{source}: {error}") from None


def builtin_names(package: str) -> list[str]:
    """The YAML files shipped in ``package`` (e.g. ``fpm_drake.diagrams``), by name."""
    folder = importlib.resources.files(package)
    return sorted(p.name.removesuffix(".yaml") for p in folder.iterdir()
                  if p.name.endswith(".yaml"))


def resolve_builtin(name_or_path: str, package: str, kind: str) -> Path:
    """An existing file, or — for a bare name (no folder, no ``.yaml``) — the
    built-in file of that name in ``package``. A path that does not exist is an
    error, never silently replaced by a built-in of the same name."""
    candidate = Path(name_or_path)
    if candidate.exists():
        return candidate
    if candidate.parent == Path(".") and candidate.suffix == "":
        resource = importlib.resources.files(package) / f"{candidate.name}.yaml"
        if resource.is_file():
            return Path(str(resource))
    raise ScenarioError(f"{kind} '{name_or_path}' is neither a file nor a built-in {kind}; "
                        f"built-in: {', '.join(builtin_names(package))}")


def builtin_scenarios() -> list[str]:
    """Names of the scenario files shipped in ``diagrams/``."""
    return builtin_names("fpm_drake.diagrams")


def scenario_path(name_or_path: str) -> Path:
    """A scenario file: an existing path, or the name of a built-in scenario
    (the files of ``diagrams/``, installed with the package)."""
    return resolve_builtin(name_or_path, "fpm_drake.diagrams", "scenario")


def load_named_scenario(name_or_path: str) -> Scenario:
    return load_scenario(scenario_path(name_or_path))
