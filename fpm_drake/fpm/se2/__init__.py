"""The SE(2) pose planner (ours): a path of poses (x, y, θ) for the robot's own
footprint, keeping d_s on an occupancy map, that places turns where they fit
— including the goal's own heading.

- :mod:`.state_space` — the lattice of cells × heading bins, the
  omnidirectional motion model and its costs, state ↔ index maps;
- :mod:`.validity` — the footprint's map clearance at a pose and over the
  sweep of a turn (per heading bin, from the distance transform);
- :mod:`.search` — the 2-D route, the corridor round it, the lattice search
  (SciPy's compiled Dijkstra) and the path (:func:`plan_pose_path`).

docs/se2_planner.md describes it with the measurements behind its choices.
"""

from fpm_drake.fpm.se2.search import (
    PosePath,
    PosePlannerParams,
    clearance_factor,
    plan_pose_path,
)
from fpm_drake.fpm.se2.state_space import HeadingBins, Lattice, MotionModel
from fpm_drake.fpm.se2.validity import (
    Footprint,
    footprint_fields,
    footprint_for,
    pose_clearance,
)

__all__ = ["Footprint", "HeadingBins", "Lattice", "MotionModel", "PosePath",
           "PosePlannerParams", "clearance_factor", "footprint_fields", "footprint_for",
           "plan_pose_path", "pose_clearance"]
