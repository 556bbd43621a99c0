"""Moving obstacles: cylinders on straight lines at constant velocity, posed in
SceneGraph."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import (
    Cylinder,
    GeometryFrame,
    GeometryInstance,
    MakePhongIllustrationProperties,
    PerceptionProperties,
    SceneGraph,
)
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from fpm_drake.world.contact import MOVING_COLOUR, contact_properties
from fpm_drake.world.drive import make_pose_vector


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
            "geometry_pose", lambda: make_pose_vector(), self._calc_poses)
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
