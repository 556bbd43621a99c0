"""Meshcat: a live view of a run (localhost only) and a self-contained offline
replay page (``Meshcat.StaticHtml()``).

The scene is SceneGraph's illustration geometry (robot with spinning wheels,
obstacles, moving obstacles, the floor) drawn by Drake's ``MeshcatVisualizer``,
plus :class:`FpmOverlay`: the capsule outline around the robot and the chosen
direction of motion as an arrow whose length is the commanded speed.
"""

from __future__ import annotations

import math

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
from pydrake.systems.framework import EventStatus, LeafSystem

from fpm_drake.fpm.capsule import capsule_outline
from fpm_drake.signals import (
    ROBOT_STATE,
    ROTATIONAL_COMMAND,
    TRANSLATIONAL_COMMAND,
    RobotState,
    RotationalCommand,
    TranslationalCommand,
)

OVERLAY_PATH = "/fpm"
CAPSULE_COLOUR = Rgba(0.1, 0.75, 0.3, 1.0)
ARROW_COLOUR = Rgba(0.95, 0.2, 0.1, 1.0)
TARGET_COLOUR = Rgba(0.2, 0.3, 0.95, 1.0)
OVERLAY_HEIGHT = 0.45  # [m] above the floor, over the chassis top (0.4 m)
ARROW_LENGTH_PER_SPEED = 2.0  # [m per m/s]: 0.5 m/s draws a 1 m arrow


def make_meshcat(port: int | None = None) -> Meshcat:
    """A Meshcat server that listens on localhost only."""
    return Meshcat(MeshcatParams(host="localhost", port=port))


class FpmOverlay(LeafSystem):
    """Draws the FPM's view on top of the scene, at the visualizer's rate.

    .. pydrake_system::

        name: FpmOverlay
        input_ports:
        - robot_state
        - translational_command
        - rotational_command

    The capsule outline follows the robot; the red arrow points along φ_out
    (world direction θ + φ_out), its length proportional to v_out; the blue
    one marks the target orientation θ + φ_ori. While ``recording``, every
    pose is also written into Meshcat's animation, so it replays offline.

    The inputs are the robot's state and the controllers' held commands
    (:mod:`fpm_drake.signals`).
    """

    def __init__(self, meshcat: Meshcat, capsule, publish_period: float,
                 recording: bool = False):
        super().__init__()
        self._meshcat = meshcat
        self._recording = recording
        self.robot_state_input = self.DeclareVectorInputPort("robot_state", len(ROBOT_STATE))
        self.translational_input = self.DeclareVectorInputPort("translational_command",
                                                               len(TRANSLATIONAL_COMMAND))
        self.rotational_input = self.DeclareVectorInputPort("rotational_command",
                                                            len(ROTATIONAL_COMMAND))
        outline = capsule_outline(capsule)
        points = np.vstack([outline, outline[:1]])
        meshcat.SetLine(f"{OVERLAY_PATH}/capsule/outline",
                        np.vstack([points.T, np.full(len(points), OVERLAY_HEIGHT)]), 3.0,
                        CAPSULE_COLOUR)
        self._add_arrow("direction", ARROW_COLOUR, 1.0)
        self._add_arrow("target", TARGET_COLOUR, 0.6)
        self.DeclarePeriodicPublishEvent(publish_period, 0.0, self._publish)
        self.DeclareInitializationPublishEvent(self._publish)

    def _add_arrow(self, name: str, colour: Rgba, length: float) -> None:
        # A unit arrow along +x of its frame: a shaft and a cone at its tip.
        path = f"{OVERLAY_PATH}/{name}/arrow"
        shaft = RigidTransform(RollPitchYaw(0.0, math.pi / 2, 0.0), [0.5 * length, 0.0, 0.0])
        self._meshcat.SetObject(f"{path}/shaft", Cylinder(0.02, length), colour)
        self._meshcat.SetTransform(f"{path}/shaft", shaft)
        self._meshcat.SetObject(f"{path}/head", MeshcatCone(0.12, 0.06, 0.06), colour)
        self._meshcat.SetTransform(f"{path}/head", RigidTransform(
            RollPitchYaw(0.0, math.pi / 2, 0.0), [length + 0.12, 0.0, 0.0]))

    def _set(self, path: str, X: RigidTransform, t: float) -> None:
        if self._recording:
            self._meshcat.SetTransform(path, X, t)
        else:
            self._meshcat.SetTransform(path, X)

    def _publish(self, context):
        t = context.get_time()
        state = RobotState(self.robot_state_input.Eval(context))
        x, y, theta = float(state.x), float(state.y), float(state.theta)
        command = TranslationalCommand(self.translational_input.Eval(context))
        target = RotationalCommand(self.rotational_input.Eval(context)).target_heading
        self._set(f"{OVERLAY_PATH}/capsule", RigidTransform(RotationMatrix.MakeZRotation(theta),
                                                            [x, y, 0.0]), t)
        self._set(f"{OVERLAY_PATH}/direction", RigidTransform(
            RotationMatrix.MakeZRotation(theta + command.phi_out), [x, y, OVERLAY_HEIGHT]), t)
        scale = max(ARROW_LENGTH_PER_SPEED * command.v_out, 1e-3)
        if self._recording:
            self._meshcat.SetProperty(f"{OVERLAY_PATH}/direction/arrow", "scale",
                                      [scale, 1.0, 1.0], t)
        else:
            self._meshcat.SetProperty(f"{OVERLAY_PATH}/direction/arrow", "scale",
                                      [scale, 1.0, 1.0])
        if math.isfinite(target):
            self._set(f"{OVERLAY_PATH}/target", RigidTransform(
                RotationMatrix.MakeZRotation(target), [x, y, OVERLAY_HEIGHT + 0.01]), t)
        return EventStatus.Succeeded()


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
                              meshcat: Meshcat, recording: bool = False,
                              publish_period: float = 1.0 / 30.0):
    """Adds ``MeshcatVisualizer`` (illustration geometry) and :class:`FpmOverlay`.

    Returns the visualizer (for StartRecording / PublishRecording).
    """
    visualizer = MeshcatVisualizer.AddToBuilder(
        builder, query_object_port, meshcat, MeshcatVisualizerParams(publish_period=publish_period))
    overlay = builder.AddNamedSystem("fpm_overlay", FpmOverlay(meshcat, capsule, publish_period,
                                                               recording))
    builder.Connect(robot_state_port, overlay.robot_state_input)
    builder.Connect(translational_command_port, overlay.translational_input)
    builder.Connect(rotational_command_port, overlay.rotational_input)
    return visualizer
