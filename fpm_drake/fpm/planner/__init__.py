"""Path planning on an occupancy grid (ours): the grid, the search, following the path,
and the sensed map's evidence.

- :mod:`.grid` — grid geometry, rasterising a scene, the clearance map and its cost;
- :mod:`.search` — the cheapest route (SciPy's Dijkstra, coarse to fine on large grids);
- :mod:`.path_following` — the path as a polyline and the carrot on it;
- :mod:`.evidence` — the per-cell evidence of a map sensed by range scans.
"""

from fpm_drake.fpm.planner.evidence import (
    EVIDENCE_HIT,
    EVIDENCE_LIMIT,
    EVIDENCE_MISS,
    update_evidence,
)
from fpm_drake.fpm.planner.grid import (
    SIGHT_MARGIN,
    SQRT2,
    CostModel,
    GridSpec,
    clearance_map,
    cost_model_for,
    embedded,
    grid_around,
    grid_covering,
    rasterize,
    traversal_cost,
)
from fpm_drake.fpm.planner.path_following import (
    LINE_OF_SIGHT_SKIP,
    MIN_CARROT_DISTANCE,
    Carrot,
    Polyline,
    carrot,
)
from fpm_drake.fpm.planner.search import (
    COARSE_CELLS,
    CORRIDOR_HALF_WIDTH,
    NEIGHBOURS,
    PlannedPath,
    cheapest_route,
    coarse_corridor,
    coarse_factor,
    connected,
    nearest_passable_cell,
    plan_path,
    polyline_length,
    shortest_path,
    shortest_path_length,
)

__all__ = [
    'COARSE_CELLS', 'CORRIDOR_HALF_WIDTH', 'Carrot', 'CostModel', 'EVIDENCE_HIT',
    'EVIDENCE_LIMIT', 'EVIDENCE_MISS', 'GridSpec', 'LINE_OF_SIGHT_SKIP', 'MIN_CARROT_DISTANCE',
    'NEIGHBOURS', 'PlannedPath', 'Polyline', 'SIGHT_MARGIN', 'SQRT2', 'carrot',
    'cheapest_route', 'clearance_map', 'coarse_corridor', 'coarse_factor', 'connected',
    'cost_model_for', 'embedded', 'grid_around', 'grid_covering', 'nearest_passable_cell',
    'plan_path', 'polyline_length', 'rasterize', 'shortest_path', 'shortest_path_length',
    'traversal_cost', 'update_evidence',
]
