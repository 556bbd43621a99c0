"""A holonomic robot model: loading it, and what is read back from it.

A model is a URDF or SDFormat file, or a ``package://`` URL (Drake's
``PackageMap``): the shipped ones live in ``fpm_drake/models`` (a ROS-style
package named ``fpm_drake``, see its ``package.xml``); nothing is fetched from
the network. Geometry is written down once, in the model file: the wheel
layout (:func:`wheel_layout`) and the footprint that the capsule is fitted to
are read back from the parsed model.

The model's convention (docs/robots.md):

- the chassis is the model's root link; its frame is the robot frame R
  (x forward, y left, origin on the floor under the centre);
- a wheel is a revolute (or continuous) joint whose name contains ``wheel``,
  its child link carrying a Cylinder (visual or collision) of the wheel's
  radius; the wheels' order is the model's joint order;
- a wheel whose joint name contains ``mecanum`` has rollers at 45° to its
  axle, mounted the standard way (the roller axle's line passes farthest
  from the centre); any other wheel is an omni wheel (rollers at 90°).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

import numpy as np
from pydrake.geometry import Box, Cylinder, SceneGraph, Sphere
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import PlanarJoint

from fpm_drake.fpm.capsule import Capsule, capsule_contains, capsule_signed_distance, fit_capsule
from fpm_drake.fpm.kinematics import wheel_jacobian, wheel_rows
from fpm_drake.fpm.parameters import OmniWheelParams, WheelLayout
from fpm_drake.fpm.validation import ParameterError, shown

MODELS_DIR = Path(__file__).resolve().parent / "models"
ROBOT_URL = "package://fpm_drake/wide_robot.urdf"
ARM_URL = "package://fpm_drake/arm.urdf"
SHOULDER_Y = 0.45
SHOULDER_Z = 0.35
CIRCLE_SEGMENTS = 32
PAPER_LAYOUT_TOLERANCE = 1e-5
"""How closely a model's wheel rows must match eq. (23) to be read as the
paper's layout: a URDF writes its angles to about six digits (the shipped
robot's rows are 2.5e-7 off the closed form)."""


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
        wheel_joints: the wheel RevoluteJoints in the model's order (for the
            shipped robot eq. (23)'s).
        base_joint: the PlanarJoint world → chassis.
        arm: "none", "left" or "right".
        source: the model's URL or file (or, for a model the caller loaded,
            its instance name), for messages.
    """

    instance: object
    arm_instance: object
    chassis: object
    wheel_joints: list
    base_joint: object
    arm: str
    source: str = ROBOT_URL

    def bodies(self) -> list:
        """Every body of the model (the chassis first, then the wheels and
        any other link: a bumper or sensor on a fixed joint) and the arm's;
        in a finalized plant every body the base joint carries, whatever
        model instance it belongs to (an arm the caller welded on)."""
        plant = self.chassis.GetParentPlant()
        bodies = [self.chassis] + [joint.child_body() for joint in self.wheel_joints]
        listed = {body.index() for body in bodies}
        if plant.is_finalized():
            carried = plant.GetBodiesKinematicallyAffectedBy([self.base_joint.index()])
            indices = sorted(carried, key=int)
        else:
            indices = [index for instance in (self.instance, self.arm_instance)
                       if instance is not None for index in plant.GetBodyIndices(instance)]
        for index in indices:
            if index not in listed:
                bodies.append(plant.get_body(index))
                listed.add(index)
        return bodies

    def collision_geometries(self) -> list:
        plant = self.chassis.GetParentPlant()
        return [g for body in self.bodies() for g in plant.GetCollisionGeometriesForBody(body)]


def add_robot(plant, model: str = ROBOT_URL, arm: str = "none", name: str = "robot",
              scene_graph=None) -> RobotModel:
    """Adds a robot model (and optionally the arm) to an unfinalized plant.

    Args:
        plant: a MultibodyPlant, not yet finalized.
        model: a ``package://`` URL or a URDF/SDFormat file path.
        arm: "none", "left" or "right": the shipped arm, welded to the
            chassis's side near its top.
        name: the model instance name (must be unique in the plant).

    Raises:
        ParameterError: the model cannot be read, or it has no chassis and
            wheels by the module's convention (the message names the file).
    """

    parser = make_parser(plant, scene_graph)
    parser.SetAutoRenaming(True)
    instance = _parse_model(parser, model)
    plant.RenameModelInstance(instance, name)
    chassis, wheel_joints = chassis_and_wheels(plant, instance, model)
    arm_instance = None
    if arm != "none":
        if arm not in ("left", "right"):
            raise ParameterError(f"arm must be one of 'none', 'left', 'right' (got {shown(arm)})")
        (arm_instance,) = parser.AddModels(url=ARM_URL)
        plant.RenameModelInstance(arm_instance, f"{name}_arm")
        side = 1.0 if arm == "left" else -1.0
        shoulder_y, shoulder_z = _shoulder(plant, scene_graph, chassis)
        X_CA = RigidTransform(RollPitchYaw(0.0, 0.0, 0.0 if side > 0 else math.pi),
                              [0.0, side * shoulder_y, shoulder_z])
        plant.WeldFrames(chassis.body_frame(),
                         plant.GetFrameByName("arm_root", arm_instance), X_CA)
    # The chassis rides a PlanarJoint (x, y, yaw) named "<name>_base".
    base_joint = plant.AddJoint(PlanarJoint(f"{name}_base", plant.world_frame(),
                                            chassis.body_frame(), damping=[0.0, 0.0, 0.0]))
    return RobotModel(instance, arm_instance, chassis, wheel_joints, base_joint, arm, model)


def _named(model: str) -> str:
    """A model's URL or file for a message: whole up to 60 characters, else
    its last folder and file name (the file is what the reader needs)."""
    if len(model) <= 60:
        return repr(model)
    return repr(".../" + "/".join(PurePosixPath(model).parts[-2:]))


def _parse_model(parser, model: str):
    """The one model instance of ``model`` (URL or file), or ParameterError."""
    where = f"robot.model {_named(model)}"
    try:
        if "://" in model:
            if not model.startswith(("package://fpm_drake/", "file://")):
                parser.package_map().PopulateFromRosPackagePath()
            instances = parser.AddModels(url=model)
        else:
            path = Path(model)
            if path.is_dir():
                raise ParameterError(f"{where}: is a folder; name the model's .urdf or .sdf "
                                     f"file")
            if not path.is_file():
                raise ParameterError(f"{where}: no such file")
            if path.suffix.lower() not in (".urdf", ".sdf"):
                raise ParameterError(f"{where}: must be a .urdf or .sdf file")
            _add_enclosing_package(parser.package_map(), path.resolve())
            instances = parser.AddModels(file_name=str(path.resolve()))
    except (RuntimeError, OSError) as error:
        first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise ParameterError(f"{where}: cannot be read: {first[:200]}") from None
    if len(instances) != 1:
        raise ParameterError(f"{where}: must hold one model (it holds {len(instances)})")
    return instances[0]


def _add_enclosing_package(package_map, model_file: Path) -> None:
    """Adds the nearest package.xml in the model file's folder or up to three
    folders above it, so that the model's own package:// URLs resolve."""
    for folder in list(model_file.parents)[:4]:
        manifest = folder / "package.xml"
        if manifest.is_file():
            try:
                package_map.AddPackageXml(str(manifest))
            except RuntimeError:  # a package of that name is known already
                pass
            return


def chassis_and_wheels(plant, instance, model: str, free: bool = True):
    """The chassis (the root link: no joint of the model is its parent) and
    the wheel joints, by the module's convention (``model`` names the model
    in messages). With ``free`` nothing may join the chassis to the world
    yet (fpm_drake adds its PlanarJoint)."""
    where = f"robot.model {_named(model)}"
    bodies = set(plant.GetBodyIndices(instance))
    joints = [plant.get_joint(j) for j in plant.GetJointIndices(instance)]
    joints = [joint for joint in joints if joint.parent_body().index() in bodies]
    children = {joint.child_body().index() for joint in joints}
    roots = [plant.get_body(b) for b in plant.GetBodyIndices(instance) if b not in children]
    if len(roots) != 1:
        raise ParameterError(f"{where}: needs one root link, the chassis (it has {len(roots)})")
    outside = [plant.get_joint(j) for j in plant.GetJointIndices(instance)
               if plant.get_joint(j).child_body().index() == roots[0].index()]
    if free and outside:
        raise ParameterError(f"{where}: its chassis '{roots[0].name()}' is joined to "
                             f"'{outside[0].parent_body().name()}' by '{outside[0].name()}'; "
                             f"it must be free (fpm_drake adds its PlanarJoint)")
    wheels = [joint for joint in joints
              if "wheel" in joint.name().lower() and joint.type_name() == "revolute"]
    if len(wheels) < 3:
        raise ParameterError(f"{where}: needs at least three wheels - revolute joints whose "
                             f"name contains 'wheel' (it has {len(wheels)})")
    for joint in wheels:
        if joint.parent_body().index() != roots[0].index():
            raise ParameterError(f"{where}: wheel joint '{joint.name()}' must join the "
                                 f"chassis '{roots[0].name()}' to its wheel")
    return roots[0], wheels


def _shoulder(plant, scene_graph, chassis) -> tuple[float, float]:
    """(y, z) [m] of the arm's shoulder: 5 cm in from the chassis's side and
    below its top (its collision geometry's extent)."""
    if scene_graph is None:
        return SHOULDER_Y, SHOULDER_Z
    inspector = scene_graph.model_inspector()
    points = [inspector.GetPoseInFrame(g).multiply(_shape_vertices(inspector.GetShape(g)).T).T
              for g in plant.GetCollisionGeometriesForBody(chassis)]
    if not points:
        return SHOULDER_Y, SHOULDER_Z
    points = np.vstack(points)
    return (round(float(np.max(np.abs(points[:, 1]))) - 0.05, 6),
            round(float(np.max(points[:, 2])) - 0.05, 6))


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


def wheel_layout(plant, robot: RobotModel, scene_graph, max_wheel_speed: float):
    """The wheel layout read back from the parsed model: eq. (23)'s δ and R
    where the wheels are the paper's (:class:`OmniWheelParams`), any other
    holonomic layout as its Jacobian (:class:`WheelLayout`).

    Each wheel's floor contact p_i is its link's origin, its axle a_i the
    joint's axis (both in frame R, projected on the floor), its rollers by
    the module's convention (omni, or mecanum at 45° mounted the standard
    way); :func:`fpm_drake.fpm.kinematics.wheel_rows` gives the Jacobian.
    Four omni wheels on a circle, axles radial, at β = ±(π/2 − δ), π ± (π/2 −
    δ) (wheel 2 sits at β = π/2 − δ) are eq. (23)'s layout, kept in its
    closed form. A layout that cannot move in every direction and turn (the
    Jacobian's rank below 3) is not holonomic: ParameterError.
    """
    context = plant.CreateDefaultContext()
    frame_R = robot.chassis.body_frame()
    positions, axles, rollers = [], [], []
    for joint in robot.wheel_joints:
        X_RW = plant.CalcRelativeTransform(context, frame_R, joint.child_body().body_frame())
        R_RF = plant.CalcRelativeTransform(context, frame_R, joint.frame_on_parent()).rotation()
        axle = R_RF.multiply(np.asarray(joint.revolute_axis(), float))[:2]
        if math.hypot(*axle) < 0.5:
            raise ParameterError(f"robot.model {_named(robot.source)}: wheel joint "
                                 f"'{joint.name()}': its axle must lie in the floor plane")
        positions.append(X_RW.translation()[:2])
        axles.append(axle)
        rollers.append(_roller_angle(joint, X_RW.translation()[:2], axle))
    positions, axles = np.array(positions), np.array(axles)
    where = (f"robot.model {_named(robot.source)}: its wheels "
             f"({', '.join(j.name() for j in robot.wheel_joints)})")
    rows = wheel_rows(positions, axles, rollers)
    if np.linalg.matrix_rank(rows, tol=1e-6) < 3:
        raise ParameterError(f"{where}: the layout is not holonomic (it cannot translate in "
                             f"every direction and turn)")
    radii = [_wheel_radius(plant, scene_graph, joint, robot.source)
             for joint in robot.wheel_joints]
    if max(radii) - min(radii) > 1e-6:
        raise ParameterError(f"{where}: the wheels' radii differ ({min(radii):g} to "
                             f"{max(radii):g} m); they must be equal")
    wheel_radius = radii[0]
    paper = _paper_layout(positions, rows)
    if paper is not None:
        gradient, radius = paper
        return OmniWheelParams(gradient_angle=gradient, half_diagonal=radius,
                               wheel_radius=wheel_radius, max_wheel_speed=max_wheel_speed)
    return WheelLayout(rows=tuple(tuple(float(v) for v in row) for row in rows),
                       wheel_radius=wheel_radius, max_wheel_speed=max_wheel_speed)


def _roller_angle(joint, p_RW, axle) -> float:
    """γ [rad] between the wheel's rollers and its axle: π/2 (omni), or for a
    ``mecanum`` joint ±π/4, the sign for which the roller axle's line passes
    farthest from the centre (|p × l| largest: the standard mounting, which
    turns a square base; the other cannot)."""
    if "mecanum" not in joint.name().lower():
        return math.pi / 2
    a = np.asarray(axle, float) / math.hypot(*axle)
    d = np.array([-a[1], a[0]])

    def moment(gamma):
        l_dir = math.cos(gamma) * a + math.sin(gamma) * d
        return abs(p_RW[0] * l_dir[1] - p_RW[1] * l_dir[0])

    return max((math.pi / 4, -math.pi / 4), key=moment)


def _paper_layout(positions, rows):
    """(δ, R) if the rows are eq. (23)'s for wheel 2 at β = π/2 − δ and R the
    wheels' mean distance from the centre, to PAPER_LAYOUT_TOLERANCE, else None."""
    if len(rows) != 4:
        return None
    radius = float(np.mean(np.hypot(positions[:, 0], positions[:, 1])))
    gradient = math.pi / 2 - math.atan2(positions[1, 1], positions[1, 0])
    if not 0.0 < gradient < math.pi / 2:
        return None
    if not np.allclose(rows, wheel_jacobian(gradient, radius), atol=PAPER_LAYOUT_TOLERANCE,
                       rtol=0.0):
        return None
    return gradient, radius


def _wheel_radius(plant, scene_graph, joint, source: str) -> float:
    """[m] the radius of the wheel link's Cylinder (visual or collision)."""
    inspector = scene_graph.model_inspector()
    body = joint.child_body()
    for geometry_id in (list(plant.GetVisualGeometriesForBody(body))
                        + list(plant.GetCollisionGeometriesForBody(body))):
        shape = inspector.GetShape(geometry_id)
        if isinstance(shape, Cylinder):
            return shape.radius()
    raise ParameterError(f"robot.model {_named(source)}: wheel link '{body.name()}' needs a "
                         f"Cylinder visual or collision geometry (the wheel radius)")


@functools.lru_cache(maxsize=16)
def _model_geometry(arm: str, model: str, key: str) -> tuple:
    """(footprint vertices, outlines, wheel layout at a unit wheel speed limit)
    of ``model`` with ``arm`` (``key``: :func:`_model_key`, for the cache)."""

    plant = MultibodyPlant(0.0)
    scene_graph = SceneGraph()
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    robot = add_robot(plant, model=model, arm=arm, scene_graph=scene_graph)
    plant.Finalize()
    footprint = robot_footprint(plant, robot, scene_graph)
    footprint.setflags(write=False)
    return (footprint, tuple(robot_outlines(plant, robot, scene_graph)),
            wheel_layout(plant, robot, scene_graph, 1.0))


def _model_key(model: str) -> str:
    """The cache key of a model: a URL as it is, a file by its resolved path
    and modification time (an edited file is read again)."""
    if "://" in model:
        return model
    path = Path(model).resolve()
    try:
        return f"{path}@{path.stat().st_mtime_ns}"
    except OSError:
        return str(path)


def _geometry(arm: str, model: str) -> tuple:
    return _model_geometry(arm, model, _model_key(model))


def model_footprint(arm: str = "none", model: str = ROBOT_URL) -> np.ndarray:
    """The footprint vertices (M, 2) of ``model`` (default: the shipped wide
    robot) with ``arm``."""
    return _geometry(arm, model)[0]


def body_half_depth(arm: str = "none", model: str = ROBOT_URL) -> float:
    """Half the model's narrowest extent [m]: the largest |x| of its
    footprint (a wide robot is narrowest front to back)."""
    return float(np.max(np.abs(model_footprint(arm, model)[:, 0])))


def model_wheels(arm: str = "none", max_wheel_speed: float = 1.0, model: str = ROBOT_URL):
    """The model's wheel layout (:func:`wheel_layout`) with the drive's wheel
    speed limit [m/s], as the closed loop's controller has it."""
    return dataclasses.replace(_geometry(arm, model)[2], max_wheel_speed=max_wheel_speed)


def model_outlines(arm: str = "none", model: str = ROBOT_URL) -> list[np.ndarray]:
    """The floor outlines of the model's collision geometry (frame R)."""
    return list(_geometry(arm, model)[1])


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
    (:func:`capsule_for` its model's collision geometry)."""
    return capsule_for(model_footprint(robot_spec.arm, robot_spec.model), robot_spec.capsule)
