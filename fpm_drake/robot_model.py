"""The wide omni-wheel robot model: loading it, and what is read back from it.

The model files live in ``fpm_drake/models`` (a ROS-style package named
``fpm_drake``, see its ``package.xml``) and are loaded through Drake's parser;
nothing is fetched from the network. Geometry is written down once, in the
SDFormat files: the wheel layout (δ, R, wheel radius) and the footprint that
the capsule is fitted to are read back from the parsed model.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.geometry import Box, Cylinder, SceneGraph, Sphere
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import PlanarJoint

from fpm_drake.fpm.capsule import Capsule, capsule_contains, capsule_signed_distance, fit_capsule
from fpm_drake.fpm.parameters import OmniWheelParams
from fpm_drake.fpm.validation import ParameterError, shown

MODELS_DIR = Path(__file__).resolve().parent / "models"
ROBOT_URL = "package://fpm_drake/wide_robot.urdf"
ARM_URL = "package://fpm_drake/arm.urdf"
WHEEL_NAMES = ("front_right", "front_left", "back_left", "back_right")
"""Wheel order of eq. (23): rows 1–4."""
SHOULDER_Y = 0.45
SHOULDER_Z = 0.35
CIRCLE_SEGMENTS = 32


class CapsuleDoesNotContainBody(ParameterError):
    """A given capsule case does not contain the robot's collision geometry."""


def make_parser(plant, scene_graph=None):
    """A Drake Parser that knows the ``fpm_drake`` model package."""

    parser = Parser(plant, scene_graph) if scene_graph is not None else Parser(plant)
    parser.package_map().AddPackageXml(str(MODELS_DIR / "package.xml"))
    return parser


@dataclass
class RobotModel:
    """Handles to one robot in a MultibodyPlant.

    Attributes:
        instance: the robot's model instance.
        arm_instance: the arm's model instance, or None.
        chassis: the chassis body (its frame is the robot frame R).
        wheel_joints: the four wheel RevoluteJoints in eq. (23)'s order.
        base_joint: the PlanarJoint world → chassis.
        arm: "none", "left" or "right".
    """

    instance: object
    arm_instance: object
    chassis: object
    wheel_joints: list
    base_joint: object
    arm: str

    def bodies(self) -> list:
        bodies = [self.chassis] + [joint.child_body() for joint in self.wheel_joints]
        if self.arm_instance is not None:
            plant = self.chassis.GetParentPlant()
            bodies += [plant.get_body(i) for i in plant.GetBodyIndices(self.arm_instance)]
        return bodies

    def collision_geometries(self) -> list:
        plant = self.chassis.GetParentPlant()
        return [g for body in self.bodies() for g in plant.GetCollisionGeometriesForBody(body)]


def add_wide_robot(plant, arm: str = "none", name: str = "robot", scene_graph=None
                   ) -> RobotModel:
    """Adds the wide robot (and optionally its arm) to an unfinalized plant.

    Args:
        plant: a MultibodyPlant, not yet finalized.
        arm: "none", "left" or "right".
        name: the model instance name (must be unique in the plant).
    """

    parser = make_parser(plant, scene_graph)
    parser.SetAutoRenaming(True)
    (instance,) = parser.AddModels(url=ROBOT_URL)
    plant.RenameModelInstance(instance, name)
    chassis = plant.GetBodyByName("chassis", instance)
    wheel_joints = [plant.GetJointByName(f"wheel_{w}_joint", instance) for w in WHEEL_NAMES]
    arm_instance = None
    if arm != "none":
        if arm not in ("left", "right"):
            raise ParameterError(f"arm must be one of 'none', 'left', 'right' (got {shown(arm)})")
        (arm_instance,) = parser.AddModels(url=ARM_URL)
        plant.RenameModelInstance(arm_instance, f"{name}_arm")
        side = 1.0 if arm == "left" else -1.0
        X_CA = RigidTransform(RollPitchYaw(0.0, 0.0, 0.0 if side > 0 else math.pi),
                              [0.0, side * SHOULDER_Y, SHOULDER_Z])
        plant.WeldFrames(chassis.body_frame(),
                         plant.GetFrameByName("arm_root", arm_instance), X_CA)
    # The chassis rides a PlanarJoint (x, y, yaw) named "<name>_base".
    base_joint = plant.AddJoint(PlanarJoint(f"{name}_base", plant.world_frame(),
                                            chassis.body_frame(), damping=[0.0, 0.0, 0.0]))
    return RobotModel(instance, arm_instance, chassis, wheel_joints, base_joint, arm)


def _shape_vertices(shape) -> np.ndarray:
    """Vertices (k, 3) in the geometry frame whose hull contains ``shape``."""

    if isinstance(shape, Box):
        half = 0.5 * np.asarray(shape.size())
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return signs * half
    # Circumscribed polygons, so that the hull contains the curved shape.
    angles = np.linspace(0.0, 2.0 * np.pi, CIRCLE_SEGMENTS, endpoint=False)
    ring = np.stack([np.cos(angles), np.sin(angles)], axis=1) / math.cos(math.pi / CIRCLE_SEGMENTS)
    if isinstance(shape, Cylinder):
        r, h = shape.radius(), shape.length()
        return np.vstack([np.column_stack([r * ring, np.full(len(ring), z)])
                          for z in (-h / 2, h / 2)])
    if isinstance(shape, Sphere):
        r = shape.radius() / math.cos(math.pi / CIRCLE_SEGMENTS)
        return np.vstack([np.column_stack([r * ring, np.full(len(ring), z)]) for z in (-r, r)])
    raise ParameterError(f"robot collision shape {type(shape).__name__} is not supported "
                         "(use Box, Cylinder or Sphere)")


def robot_collision_vertices(plant, robot: RobotModel, scene_graph) -> np.ndarray:
    """Hull vertices (M, 3) of the robot's collision geometry in frame R.

    Every collision shape's hull vertices, placed at the default
    configuration (the chassis frame is the robot frame R; its origin is on
    the floor under the centre).
    """
    inspector = scene_graph.model_inspector()
    context = plant.CreateDefaultContext()
    frame_R = robot.chassis.body_frame()
    points = []
    for body in robot.bodies():
        X_RB = plant.CalcRelativeTransform(context, frame_R, body.body_frame())
        for geometry_id in plant.GetCollisionGeometriesForBody(body):
            X_BG = inspector.GetPoseInFrame(geometry_id)
            vertices_G = _shape_vertices(inspector.GetShape(geometry_id))
            points.append((X_RB @ X_BG).multiply(vertices_G.T).T)
    if not points:
        raise ParameterError("the robot model has no collision geometry to fit a capsule to")
    return np.vstack(points)


def convex_hull_2d(points) -> np.ndarray:
    """Counter-clockwise convex hull (k, 2) of planar points (monotone chain)."""
    points = np.unique(np.asarray(points, dtype=float).reshape(-1, 2), axis=0)
    if len(points) <= 2:
        return points

    def half(sequence):
        chain = []
        for p in sequence:
            while len(chain) >= 2:
                a, b = chain[-1] - chain[-2], p - chain[-2]
                if a[0] * b[1] - a[1] * b[0] > 0:  # a left turn: keep it
                    break
                chain.pop()
            chain.append(p)
        return chain[:-1]

    return np.array(half(points) + half(points[::-1]))


def robot_outlines(plant, robot: RobotModel, scene_graph) -> list[np.ndarray]:
    """The floor outline of each collision geometry, (k, 2) polygons in frame R."""
    inspector = scene_graph.model_inspector()
    context = plant.CreateDefaultContext()
    outlines = []
    for body in robot.bodies():
        X_RB = plant.CalcRelativeTransform(context, robot.chassis.body_frame(), body.body_frame())
        for geometry_id in plant.GetCollisionGeometriesForBody(body):
            X_RG = X_RB @ inspector.GetPoseInFrame(geometry_id)
            vertices = X_RG.multiply(_shape_vertices(inspector.GetShape(geometry_id)).T).T
            outlines.append(convex_hull_2d(vertices[:, :2]))
    return outlines


def robot_footprint(plant, robot: RobotModel, scene_graph) -> np.ndarray:
    """Footprint vertices (M, 2): the collision hull projected on the floor.

    The capsule is convex, so it contains the body iff it contains these.
    """
    return robot_collision_vertices(plant, robot, scene_graph)[:, :2]


def wheel_layout(plant, robot: RobotModel, scene_graph, max_wheel_speed: float
                 ) -> OmniWheelParams:
    """δ, R and the wheel radius read back from the parsed model.

    Wheel 2 (front-left) sits at β = π/2 − δ (eq. 23), so δ = π/2 − β_2; R is
    the mean distance of the wheel centres from the chassis origin; the wheel
    radius is that of the wheel's cylinder visual.
    """

    context = plant.CreateDefaultContext()
    frame_R = robot.chassis.body_frame()
    centres = np.array([
        plant.CalcRelativeTransform(context, frame_R, j.child_body().body_frame()).translation()
        for j in robot.wheel_joints])[:, :2]
    radius = float(np.mean(np.hypot(centres[:, 0], centres[:, 1])))
    gradient = math.pi / 2 - math.atan2(centres[1, 1], centres[1, 0])
    inspector = scene_graph.model_inspector()
    wheel_radius = None
    for geometry_id in plant.GetVisualGeometriesForBody(robot.wheel_joints[0].child_body()):
        shape = inspector.GetShape(geometry_id)
        if isinstance(shape, Cylinder):
            wheel_radius = shape.radius()
    if wheel_radius is None:
        raise ParameterError("the wheel bodies need a Cylinder visual (the wheel radius)")
    return OmniWheelParams(gradient_angle=gradient, half_diagonal=radius,
                           wheel_radius=wheel_radius, max_wheel_speed=max_wheel_speed)


@functools.lru_cache(maxsize=8)
def _model_geometry(arm: str) -> tuple:
    """(footprint vertices, outlines, wheel layout at a unit wheel speed limit)
    of the shipped model with ``arm``."""

    plant = MultibodyPlant(0.0)
    scene_graph = SceneGraph()
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    robot = add_wide_robot(plant, arm=arm)
    plant.Finalize()
    footprint = robot_footprint(plant, robot, scene_graph)
    footprint.setflags(write=False)
    return (footprint, tuple(robot_outlines(plant, robot, scene_graph)),
            wheel_layout(plant, robot, scene_graph, 1.0))


def model_footprint(arm: str = "none") -> np.ndarray:
    """The footprint vertices (M, 2) of the shipped model with ``arm``."""
    return _model_geometry(arm)[0]


def body_half_depth(arm: str = "none") -> float:
    """Half the shipped model's narrowest extent [m]: the largest |x| of its
    footprint (the robot is narrowest front to back)."""
    return float(np.max(np.abs(model_footprint(arm)[:, 0])))


def model_wheels(arm: str = "none", max_wheel_speed: float = 1.0) -> OmniWheelParams:
    """The shipped model's wheel layout (:func:`wheel_layout`) with the drive's
    wheel speed limit [m/s], as the closed loop's controller has it."""
    return dataclasses.replace(_model_geometry(arm)[2], max_wheel_speed=max_wheel_speed)


def model_outlines(arm: str = "none") -> list[np.ndarray]:
    """The floor outlines of the shipped model's collision geometry (frame R)."""
    return list(_model_geometry(arm)[1])


def check_capsule_contains_body(capsule: Capsule, footprint, where: str = "robot.capsule"
                                ) -> None:
    """Raises CapsuleDoesNotContainBody unless the capsule contains the footprint."""
    if capsule_contains(capsule, footprint, tolerance=1e-9):
        return
    distance = capsule_signed_distance(capsule, footprint)
    worst = int(np.argmax(distance))
    fitted = fit_capsule(footprint)
    raise CapsuleDoesNotContainBody(
        f"{where} (radius={capsule.radius:g}, left={capsule.left:g}, right={capsule.right:g}) "
        f"does not contain the robot's collision geometry: the point "
        f"({footprint[worst, 0]:.3f}, {footprint[worst, 1]:.3f}) m lies "
        f"{distance[worst]:.3f} m outside. The smallest containing capsule is "
        f"radius={fitted.radius:.3f}, left={fitted.left:.3f}, right={fitted.right:.3f} "
        f"(omit the capsule to use it).")


def capsule_for(footprint, capsule: Capsule | None, where: str = "robot.capsule") -> Capsule:
    """The given capsule, checked to contain the footprint (an error
    otherwise), or — if None — the smallest-area capsule fitted to it."""
    if capsule is None:
        return fit_capsule(footprint)
    check_capsule_contains_body(capsule, footprint, where)
    return capsule


def robot_capsule(robot_spec) -> Capsule:
    """The controller's capsule for a :class:`fpm_drake.scenario.RobotSpec`
    (:func:`capsule_for` the shipped model's collision geometry)."""
    return capsule_for(model_footprint(robot_spec.arm), robot_spec.capsule)
