"""Meshcat: a live view of a run (localhost only) and a self-contained offline
replay page (``Meshcat.StaticHtml()``).

The scene is SceneGraph's illustration geometry (robot with spinning wheels,
obstacles, moving obstacles, the floor) drawn by Drake's ``MeshcatVisualizer``,
plus :class:`FpmOverlay`: the capsule outline around the robot and the chosen
direction of motion as an arrow whose length is the commanded speed.
"""

from __future__ import annotations

import logging
import math
from pathlib import Path

import numpy as np
from pydrake.geometry import (
    Cylinder,
    Meshcat,
    MeshcatCone,
    MeshcatParams,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    Rgba,
)
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.framework import DiagramBuilder, EventStatus, LeafSystem

from fpm_drake.fpm.capsule import Capsule, capsule_outline
from fpm_drake.output import atomic
from fpm_drake.output.run_folder import REPLAY_MARK
from fpm_drake.signals import (
    ROBOT_STATE,
    ROTATIONAL_COMMAND,
    TRANSLATIONAL_COMMAND,
    RobotState,
    RotationalCommand,
    TranslationalCommand,
)
from fpm_drake.world import make_world

OVERLAY_PATH = "/fpm"
CAPSULE_COLOUR = Rgba(0.1, 0.75, 0.3, 1.0)
ARROW_COLOUR = Rgba(0.95, 0.2, 0.1, 1.0)
TARGET_COLOUR = Rgba(0.2, 0.3, 0.95, 1.0)
OVERLAY_HEIGHT = 0.45  # [m] above the floor, over the chassis top (0.4 m)
ARROW_LENGTH_PER_SPEED = 2.0  # [m per m/s]: 0.5 m/s draws a 1 m arrow


def make_meshcat(port: int | None = None, quiet: bool = False) -> Meshcat:
    """A Meshcat server that listens on localhost only. ``quiet`` keeps Drake
    from announcing it (an offline replay needs no one to connect)."""
    drake_log = logging.getLogger("drake")
    level = drake_log.level
    if quiet:
        drake_log.setLevel(logging.WARNING)
    try:
        return Meshcat(MeshcatParams(host="localhost", port=port))
    finally:
        drake_log.setLevel(level)


def add_overlay(meshcat: Meshcat, capsule) -> None:
    """The FPM overlay's objects: the capsule outline, the direction arrow (red)
    and the target-orientation arrow (blue)."""
    outline = capsule_outline(capsule)
    points = np.vstack([outline, outline[:1]])
    meshcat.SetLine(f"{OVERLAY_PATH}/capsule/outline",
                    np.vstack([points.T, np.full(len(points), OVERLAY_HEIGHT)]), 3.0,
                    CAPSULE_COLOUR)
    for name, colour, length in (("direction", ARROW_COLOUR, 1.0),
                                 ("target", TARGET_COLOUR, 0.6)):
        # A unit arrow along +x of its frame: a shaft and a cone at its tip.
        path = f"{OVERLAY_PATH}/{name}/arrow"
        meshcat.SetObject(f"{path}/shaft", Cylinder(0.02, length), colour)
        meshcat.SetTransform(f"{path}/shaft", RigidTransform(
            RollPitchYaw(0.0, math.pi / 2, 0.0), [0.5 * length, 0.0, 0.0]))
        meshcat.SetObject(f"{path}/head", MeshcatCone(0.12, 0.06, 0.06), colour)
        meshcat.SetTransform(f"{path}/head", RigidTransform(
            RollPitchYaw(0.0, math.pi / 2, 0.0), [length + 0.12, 0.0, 0.0]))


def draw_overlay(meshcat: Meshcat, x: float, y: float, theta: float, phi_out: float,
                 v_out: float, target_heading: float, t: float | None = None) -> None:
    """Poses the overlay: the capsule at the robot, the red arrow along θ + φ_out
    (length ∝ v_out), the blue one along the target heading. With ``t`` the
    poses go into Meshcat's animation at that time (for a replay)."""
    timed = () if t is None else (t,)
    meshcat.SetTransform(f"{OVERLAY_PATH}/capsule", RigidTransform(
        RotationMatrix.MakeZRotation(theta), [x, y, 0.0]), *timed)
    meshcat.SetTransform(f"{OVERLAY_PATH}/direction", RigidTransform(
        RotationMatrix.MakeZRotation(theta + phi_out), [x, y, OVERLAY_HEIGHT]), *timed)
    meshcat.SetProperty(f"{OVERLAY_PATH}/direction/arrow", "scale",
                        [max(ARROW_LENGTH_PER_SPEED * v_out, 1e-3), 1.0, 1.0], *timed)
    if math.isfinite(target_heading):
        meshcat.SetTransform(f"{OVERLAY_PATH}/target", RigidTransform(
            RotationMatrix.MakeZRotation(target_heading), [x, y, OVERLAY_HEIGHT + 0.01]),
            *timed)


class FpmOverlay(LeafSystem):
    """Draws the FPM's view on top of the live scene, at the visualizer's rate
    (:func:`draw_overlay`).

    .. pydrake_system::

        name: FpmOverlay
        input_ports:
        - robot_state
        - translational_command
        - rotational_command

    The inputs are the robot's state and the controllers' held commands
    (:mod:`fpm_drake.signals`).
    """

    def __init__(self, meshcat: Meshcat, capsule, publish_period: float):
        super().__init__()
        self._meshcat = meshcat
        self.robot_state_input = self.DeclareVectorInputPort("robot_state", len(ROBOT_STATE))
        self.translational_input = self.DeclareVectorInputPort("translational_command",
                                                               len(TRANSLATIONAL_COMMAND))
        self.rotational_input = self.DeclareVectorInputPort("rotational_command",
                                                            len(ROTATIONAL_COMMAND))
        add_overlay(meshcat, capsule)
        self.DeclarePeriodicPublishEvent(publish_period, 0.0, self._publish)
        self.DeclareInitializationPublishEvent(self._publish)

    def _publish(self, context):
        state = RobotState(self.robot_state_input.Eval(context))
        command = TranslationalCommand(self.translational_input.Eval(context))
        target = RotationalCommand(self.rotational_input.Eval(context)).target_heading
        draw_overlay(self._meshcat, float(state.x), float(state.y), float(state.theta),
                     float(command.phi_out), float(command.v_out), float(target))
        return EventStatus.Succeeded()


REPLAY_RATE = 30.0
"""[Hz] frames of the offline replay."""


def write_replay(result, html_path, between=None) -> Path:
    """The offline replay page of a finished run, built from its log (nothing
    is recorded during the run): the scene posed at every frame — the robots
    (wheels spinning at the logged speeds), the obstacles, moving ones where
    they were — with the FPM overlay, recorded into a quiet localhost Meshcat's
    animation and written as its self-contained page, atomically, its first
    line :data:`~fpm_drake.output.run_folder.REPLAY_MARK` (missing folders
    on the way are made). ``between()``, if
    given, is called between frames (e.g. to take Ctrl-C there)."""

    scenario = result.scenario.replaced(mode="kinematic")
    tr = result.trajectory
    meshcat = make_meshcat(quiet=True)
    world = make_world(scenario)
    builder = DiagramBuilder()
    world_system = builder.AddNamedSystem("world", world.diagram)
    visualizer = MeshcatVisualizer.AddToBuilder(
        builder, world_system.GetOutputPort("query_object"), meshcat,
        MeshcatVisualizerParams(publish_period=1.0 / REPLAY_RATE))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    look_at_scene(meshcat, scenario)
    add_overlay(meshcat, Capsule(**result.summary["capsule"]))
    t = np.asarray(tr["t"])
    wheels = world.robots[0].wheels
    speeds = np.column_stack([tr[f"wheel_{i + 1}"] for i in range(wheels.num_wheels)])
    angles = np.vstack([np.zeros(wheels.num_wheels), np.cumsum(0.5 * (speeds[1:] + speeds[:-1])
                                               * np.diff(t)[:, None], axis=0)])
    angles /= wheels.wheel_radius
    step = max(1, int(round(1.0 / (REPLAY_RATE * max(np.median(np.diff(t)), 1e-9)))))
    frames = sorted(set(range(0, len(t), step)) | {len(t) - 1})
    visualizer_context = visualizer.GetMyContextFromRoot(context)
    visualizer.StartRecording()
    for k in frames:
        if between is not None:
            between()
        context.SetTime(float(t[k]))
        for robot in world.robots:
            name = robot.setup.name
            prefix = "" if name == "robot" else f"{name}_"
            pose = [tr[f"{prefix}x"][k], tr[f"{prefix}y"][k], tr[f"{prefix}theta"][k]]
            base = world.diagram.GetSubsystemByName(f"{name}_base")
            base.set_pose(base.GetMyMutableContextFromRoot(context), pose,
                          angles[k] if name == "robot" else np.zeros(robot.wheels.num_wheels))
        visualizer.ForcedPublish(visualizer_context)
        draw_overlay(meshcat, float(tr["x"][k]), float(tr["y"][k]), float(tr["theta"][k]),
                     float(tr["cmd_phi_out"][k]), float(tr["cmd_v_out"][k]),
                     float(tr["cmd_target_heading"][k]), float(t[k]))
    visualizer.StopRecording()
    visualizer.PublishRecording()
    Path(html_path).parent.mkdir(parents=True, exist_ok=True)
    return atomic.write_text(html_path, REPLAY_MARK + "\n" + meshcat.StaticHtml())


def look_at_scene(meshcat: Meshcat, scenario) -> None:
    """Points the camera down at the start-to-goal stretch from the side and
    hides Meshcat's grid (the world has its own floor)."""
    start, goal = scenario.robot.start, scenario.goal
    centre = np.array([0.5 * (start.x + goal.x), 0.5 * (start.y + goal.y), 0.0])
    span = max(4.0, math.hypot(goal.x - start.x, goal.y - start.y))
    meshcat.SetCameraPose(centre + np.array([0.0, -0.45 * span, 0.5 * span]), centre)
    meshcat.SetProperty("/Grid", "visible", False)


def add_meshcat_visualization(builder, query_object_port, robot_state_port,
                              translational_command_port, rotational_command_port, capsule,
                              meshcat: Meshcat, publish_period: float = 1.0 / 30.0):
    """Adds ``MeshcatVisualizer`` (illustration geometry) and :class:`FpmOverlay`
    for a live view. Returns the visualizer."""
    visualizer = MeshcatVisualizer.AddToBuilder(
        builder, query_object_port, meshcat, MeshcatVisualizerParams(publish_period=publish_period))
    overlay = builder.AddNamedSystem("fpm_overlay", FpmOverlay(meshcat, capsule, publish_period))
    builder.Connect(robot_state_port, overlay.robot_state_input)
    builder.Connect(translational_command_port, overlay.translational_input)
    builder.Connect(rotational_command_port, overlay.rotational_input)
    return visualizer
