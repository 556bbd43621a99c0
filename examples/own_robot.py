"""Your own robot in your own diagram: a plant built by hand, FPM added to it.

    python examples/own_robot.py

Loads a base that is not fpm_drake's (``my_base.urdf``, next to this file:
1.1 m wide, four omni wheels in a "+"), puts it on a PlanarJoint, builds a
wall with a 1.15 m gap by hand, adds the navigation with
:func:`fpm_drake.navigation.add_fpm_navigation` and drives it through the gap
with Drake's Simulator.
"""

from pathlib import Path

import numpy as np
from pydrake.geometry import Box
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import PlanarJoint
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from fpm_drake.navigation import FpmNavigationConfig, add_fpm_navigation
from fpm_drake.scenario import GoalSpec

MODEL = Path(__file__).resolve().parent / "my_base.urdf"
GAP = 1.15  # [m] clear: the 1.1 m base passes it only turned (depth 0.45 m + 2 d_s, +5 %)


def add_wall_with_gap(plant, gap: float, x: float = 0.0) -> None:
    """Two 8 m wall pieces along y at ``x``, ``gap`` apart (no way round)."""
    for side in (1.0, -1.0):
        X_WG = RigidTransform([x, side * (gap / 2 + 4.0), 0.5])
        plant.RegisterCollisionGeometry(plant.world_body(), X_WG, Box(0.1, 8.0, 1.0),
                                        f"wall_{side:+.0f}", CoulombFriction(0.5, 0.5))
        plant.RegisterVisualGeometry(plant.world_body(), X_WG, Box(0.1, 8.0, 1.0),
                                     f"wall_{side:+.0f}", [0.6, 0.5, 0.4, 1.0])


def main() -> None:
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=0.01, discrete_contact_approximation="lagged"), builder)
    (robot,) = Parser(plant).AddModels(str(MODEL))
    base = plant.AddJoint(PlanarJoint("my_base_planar", plant.world_frame(),
                                      plant.GetBodyByName("base_link").body_frame()))
    base.set_default_translation([-2.5, 0.3])
    add_wall_with_gap(plant, GAP)
    plant.Finalize()

    navigation = add_fpm_navigation(
        builder=builder, plant=plant, scene_graph=scene_graph, model_instance=robot,
        config=FpmNavigationConfig(goal=GoalSpec(x=2.5, y=0.0)))
    builder.ExportOutput(navigation.ports.state, "robot_state")
    builder.ExportOutput(navigation.clearance_output, "robot_clearance")
    diagram = builder.Build()

    simulator = Simulator(diagram)
    context = simulator.get_context()
    closest, path, last = np.inf, 0.0, None
    while context.get_time() < 60.0:
        simulator.AdvanceTo(context.get_time() + 0.1)
        x, y, theta = diagram.GetOutputPort("robot_state").Eval(context)[:3]
        closest = min(closest, diagram.GetOutputPort("robot_clearance").Eval(context)[0])
        path += 0.0 if last is None else float(np.hypot(x - last[0], y - last[1]))
        last = (x, y)
        if np.hypot(x - 2.5, y) < 0.05 and abs(np.arctan2(np.sin(theta), np.cos(theta))) < 0.05:
            break
    print(f"{navigation.robot.wheels.num_wheels} wheels, {navigation.params.capsule}")
    print(f"t = {context.get_time():.1f} s: pose ({x:.2f}, {y:.2f}, {theta:+.2f} rad), "
          f"path {path:.2f} m, least clearance {closest:.3f} m")


if __name__ == "__main__":
    main()
