"""The SE(2) pose planner (ours): a path of poses (x, y, θ) for the robot's own
footprint, keeping d_s on an occupancy map where it can, that places turns
where they fit — including the goal's own heading.

- :mod:`.state_space` — the lattice of cells × heading bins, the
  omnidirectional motion model and its costs, state ↔ index maps;
- :mod:`.validity` — the footprint's map clearance at a pose and over the
  sweep of a turn (per heading bin, from the distance transform);
- :mod:`.route` — the 2-D route of the centre and the corridor round it;
- :mod:`.graph` — the lattice's moves as a sparse graph (one node for a
  cell where the heading does not matter);
- :mod:`.search` — the search (SciPy's compiled Dijkstra) and the planner's
  entry point :func:`plan_pose_path`;
- :mod:`.path` — the result, :class:`PosePath`: headings, shortcuts,
  resampling.

docs/se2_planner.md describes it with the measurements behind its choices.
"""

from fpm_drake.fpm.se2.path import PosePath
from fpm_drake.fpm.se2.search import PosePlannerParams, clearance_factor, plan_pose_path
from fpm_drake.fpm.se2.validity import Footprint, footprint_for, pose_clearance

__all__ = ["Footprint", "PosePath", "PosePlannerParams", "clearance_factor", "footprint_for",
           "plan_pose_path", "pose_clearance"]
