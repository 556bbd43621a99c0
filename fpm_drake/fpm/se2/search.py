"""The pose planner's search: the cheapest path of poses (x, y, θ) for the
robot's own footprint, keeping d_s, on an occupancy map, turning where the
turn fits.

Stages:

1. **2-D route.** On the map, the cells where some heading can keep d_s (the
   centre at least the footprint's inner radius plus d_s, less the grid
   slack, from every obstacle: the 2-D planner's inflation) get the
   clearance-weighted cost of :func:`fpm_drake.fpm.planner.traversal_cost`;
   SciPy's compiled Dijkstra from the start and from the goal gives each
   cell the cost of the cheapest 2-D route through it. The cells on a
   cheapest route (all of them, whichever way ties are broken) are the
   *route*.
2. **Corridor.** The cells within ``free_half_width`` of the route, and
   within ``tight_half_width`` of its *tight* cells (where the heading can
   matter: nearer an obstacle than the footprint's reach plus d_s plus
   the comfort margin) — room to move the position to where a turn fits.
   If the corridor holds no path, the next, wider one is searched, and at
   last every cell joined to the start (``corridors``).
3. **Lattice search.** Over the corridor's cells × heading bins
   (:mod:`.state_space`), the states whose footprint keeps d_s on the map
   (:mod:`.validity`, less the grid slack) and their moves — the eight
   steps at one heading between two valid states, a turn by one bin whose
   sweep keeps d_s — form a sparse graph; SciPy's compiled Dijkstra from
   the goal states gives every state its cost to go. A step costs its length
   times the mean of its two states' clearance factors
   (:func:`clearance_factor`: 1 from d_s plus the comfort margin on, more
   toward d_s), a turn ``turn_weight`` times the footprint's reach times the
   angle times the same mean: the path keeps clearance where there is room
   and turns where the turn is roomy.
4. **Path.** From the start state, each step goes to the neighbour with the
   least edge cost plus cost to go; of equal ones, by a fixed order of moves
   that is mirrored with the world (below). The poses are then shortened
   where an omnidirectional base can go straight: from each pose to the
   farthest one later whose straight interpolation (position and heading
   together) keeps on the map at least the clearance the lattice path keeps
   there (up to d_s plus the comfort margin), and resampled every cell and
   every heading bin.

**Start and goal.** The start is the lattice state nearest the robot's
pose; if that does not keep d_s on the map (the robot stands too near
something), the path starts from the cheapest valid state within
``start_snap_radius`` (the robot's distance to it and turning counted) and
says so. The goal is the goal pose's cell with the bins within
``goal_tolerance`` bins of its heading, or every heading for a position
goal; where none keeps d_s, the valid ones nearest within
``goal_snap_radius``.

**Mirror symmetry and determinism.** Dijkstra's distances do not depend on
the order in which it visits states (each is the least over its
neighbours, a minimum of floats), and every cost here is computed from the
map by operations that are exact under the mirror y → −y (centred cell
units, heading bins as integers times a constant, a canonical distance
transform, ties between two nearest cells read as the worse of both). Where
two moves cost exactly the same, the tie is broken by a fixed order of the
moves when the goal lies to the left of the start (in y), and by the
mirrored order when it lies to the right (then by the sides of the goal and
start headings, then by where the map's obstacles lie): a world and its
mirror give mirrored paths.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage, sparse
from scipy.sparse.csgraph import dijkstra

from fpm_drake.fpm.directions import wrap_angle
from fpm_drake.fpm.planner import CostModel, GridSpec, traversal_cost
from fpm_drake.fpm.se2.state_space import (
    GRID_STEPS,
    KNIGHT_AXES,
    HeadingBins,
    Lattice,
    MotionModel,
    axis_cells,
    cell_coordinates,
    centred,
    world,
)
from fpm_drake.fpm.se2.validity import (
    Footprint,
    FootprintFields,
    canonical_clearance,
    centred_pose_clearance,
    footprint_fields,
    footprint_for,
)
from fpm_drake.fpm.validation import require_range

SQRT2 = math.sqrt(2.0)


@dataclass(frozen=True)
class PosePlannerParams:
    """The pose planner's settings.

    Attributes:
        heading_bins: heading bins over the circle (even).
        turn_weight: a turn costs this times the footprint's reach times the
            angle [m per m travelled by the farthest point].
        knight_steps: steps of two cells one way and one the other besides the
            eight grid steps (sixteen directions: a narrow passage at an
            angle to the grid).
        comfort_margin: [m] beyond d_s the footprint's clearance costs nothing.
        clearance_weight: a state at the least clearance (d_s less the slack)
            costs 1 + this (+ ``edge_weight``) per metre; linear from
            d_s + comfort_margin down.
        edge_band: [m] within this of the least clearance a state costs
            ``edge_weight`` more again, growing quadratically toward it.
        edge_weight: see ``edge_band``.
        slack: [m] the map's discretisation allowance on d_s; None: half a
            cell diagonal (the 2-D planner's).
        corridors: ((free_half_width, tight_half_width) [m], …) the corridors
            round the 2-D route searched in turn; after the last, every cell
            joined to the start (if ``search_everywhere``).
        search_everywhere: search the whole connected map if no corridor
            holds a path.
        goal_tolerance: bins the goal heading may be off (0: the nearest bin).
        start_snap_radius: [m] how far the path may start from the robot when
            its own pose does not keep d_s on the map.
        goal_snap_radius: [m] how far from the goal the path may end when the
            goal pose does not keep d_s on the map.
        shortcut: straighten the lattice path where straight moves keep its
            clearance.
        max_states: a search over more states (cells × bins) is not made.
    """

    heading_bins: int = 72
    turn_weight: float = 1.0
    knight_steps: bool = True
    comfort_margin: float = 0.2
    clearance_weight: float = 1.0
    edge_band: float = 0.1
    edge_weight: float = 4.0
    slack: float | None = None
    corridors: tuple = ((0.3, 1.0), (1.0, 2.5))
    search_everywhere: bool = True
    goal_tolerance: int = 0
    start_snap_radius: float = 0.5
    goal_snap_radius: float = 0.3
    shortcut: bool = True
    max_states: int = 4_000_000

    def __post_init__(self):
        HeadingBins(self.heading_bins)
        for key in ("turn_weight", "comfort_margin", "clearance_weight", "edge_weight",
                    "start_snap_radius", "goal_snap_radius"):
            require_range(key, getattr(self, key), low=0.0)
        require_range("edge_band", self.edge_band, low=0.0, low_inclusive=False)
        if self.slack is not None:
            require_range("slack", self.slack, low=0.0)
        for free, tight in self.corridors:
            require_range("corridor half width", free, low=0.0)
            require_range("corridor half width", tight, low=free)
        require_range("goal_tolerance", self.goal_tolerance, low=0, high=self.heading_bins // 2)
        require_range("max_states", self.max_states, low=1)


@dataclass(frozen=True)
class PosePath:
    """A planned path of poses.

    Attributes:
        points: (n, 2) [m] positions, world frame; the first is the robot's.
        headings: (n,) [rad] headings, unwrapped along the path (each within
            a bin of the previous; the first is the robot's).
        arc_length: (n,) [m] path length up to each point.
        clearance: (n,) [m] the footprint's map clearance at each pose.
        constrained: (n,) True where not every heading keeps d_s on the map
            (the follower must track the heading there).
        admissible: (n, K) the heading bins that keep d_s at each point.
        bin_headings: (K,) [rad] the bins' headings.
        cost: the lattice cost from the start state to the goal [m-equivalent].
        start_snapped: the robot's own pose does not keep d_s on the map; the
            path leaves from the nearest valid state (its second point).
        goal_snapped: the goal pose does not keep d_s on the map; the path
            ends at the nearest valid state to it.
        states: the lattice states (cells × bins) of the search that found it.
        attempt: which corridor found it (0 the first; len(corridors): the
            whole map).
    """

    points: np.ndarray
    headings: np.ndarray
    arc_length: np.ndarray
    clearance: np.ndarray
    constrained: np.ndarray
    admissible: np.ndarray
    bin_headings: np.ndarray
    cost: float
    start_snapped: bool
    goal_snapped: bool
    states: int
    attempt: int

    @property
    def poses(self) -> np.ndarray:
        """(n, 3) (x, y, θ)."""
        return np.column_stack([self.points, self.headings])


def clearance_factor(clearance, safety_distance: float, slack: float,
                     params: PosePlannerParams) -> np.ndarray:
    """The cost factor (≥ 1) of states whose footprint has ``clearance`` [m] on
    the map: 1 from d_s + comfort_margin on; toward the least that keeps d_s
    (d_s − slack), + clearance_weight linearly and + edge_weight
    quadratically within edge_band of it."""
    clearance = np.asarray(clearance, dtype=float)
    least = safety_distance - slack
    narrowness = np.clip((safety_distance + params.comfort_margin - clearance)
                         / (params.comfort_margin + slack), 0.0, 1.0)
    edge = np.clip((least + params.edge_band - clearance) / params.edge_band, 0.0, 1.0)
    return 1.0 + params.clearance_weight * narrowness + params.edge_weight * edge * edge


@dataclass
class _Problem:
    """What every attempt of one planning call shares."""

    clearance: np.ndarray
    grid: GridSpec
    footprint: Footprint
    bins: HeadingBins
    motion: MotionModel
    params: PosePlannerParams
    safety_distance: float
    slack: float
    need: float
    cap: float
    start_U: np.ndarray
    start_theta: float
    goal_U: np.ndarray
    goal_theta: float | None
    passable: np.ndarray
    sigma: int = 1
    extras: dict = field(default_factory=dict)


def plan_pose_path(clearance: np.ndarray, grid: GridSpec, start_W, goal_W, footprint,
                   safety_distance: float, params: PosePlannerParams | None = None
                   ) -> PosePath | None:
    """The cheapest :class:`PosePath` from the robot's pose ``start_W`` (x, y,
    θ) to ``goal_W`` — a pose (x, y, θ), or a position (x, y) (or θ NaN) for
    any heading — for ``footprint`` (a Capsule, convex outline vertices (M,
    2) in the robot frame, or a :class:`~fpm_drake.fpm.se2.validity.Footprint`)
    keeping ``safety_distance`` on the map ``clearance``
    (:func:`fpm_drake.fpm.planner.clearance_map`) of ``grid``; None if there
    is none (module docstring)."""
    params = params or PosePlannerParams()
    problem = _problem(clearance, grid, start_W, goal_W, footprint, safety_distance, params)
    if problem is None:
        return None
    route = _route(problem)
    if route is None:
        return None
    attempts = list(params.corridors) + ([None] if params.search_everywhere else [])
    for attempt, widths in enumerate(attempts):
        mask = _corridor(problem, route, widths)
        if mask is None or not mask.any():
            continue
        if int(mask.sum()) * problem.bins.count > params.max_states:
            return None
        found = _search(problem, mask)
        if found is not None:
            return _pose_path(problem, *found, attempt=attempt)
    return None


def _problem(clearance, grid, start_W, goal_W, footprint, safety_distance, params):
    """The shared data of a planning call (None if start or goal lies off the map)."""
    bins = HeadingBins(int(params.heading_bins))
    footprint = footprint_for(footprint, grid.resolution)
    slack = 0.5 * SQRT2 * grid.resolution if params.slack is None else float(params.slack)
    need = safety_distance - slack
    cap = max(safety_distance + params.comfort_margin, need + params.edge_band)
    canonical = canonical_clearance(clearance, grid.resolution)
    start = np.asarray(start_W, dtype=float).reshape(-1)
    goal = np.asarray(goal_W, dtype=float).reshape(-1)
    goal_theta = float(goal[2]) if len(goal) > 2 and np.isfinite(goal[2]) else None
    start_U, goal_U = centred(grid, start[:2]), centred(grid, goal[:2])
    half = 0.5 * (np.array(grid.shape[::-1]) - 1)
    if np.any(np.abs(start_U) > half + 0.5) or np.any(np.abs(goal_U) > half + 0.5):
        return None
    # Where some heading can keep d_s: the centre is a core point (a capsule)
    # or within the inner disc (an outline: a cell's rounding allowed).
    threshold = need + footprint.radius + max(0.0, footprint.inner_radius - footprint.radius
                                              - grid.resolution)
    passable = canonical >= threshold
    motion = MotionModel(params.turn_weight, params.knight_steps)
    problem = _Problem(canonical, grid, footprint, bins, motion, params,
                       float(safety_distance), slack, need, cap, start_U, float(start[2]),
                       goal_U, goal_theta, passable)
    problem.extras["threshold"] = threshold
    problem.sigma = _chirality(problem)
    return problem


def _chirality(problem: _Problem) -> int:
    """+1 or −1, negated by the mirror (y → −y): the side of the goal from the
    start, else of the goal's heading, else of the start's, else of the
    map's obstacles about the start (module docstring)."""
    candidates = [problem.goal_U[1] - problem.start_U[1]]
    if problem.goal_theta is not None:
        candidates.append(math.sin(problem.goal_theta))
    candidates.append(math.sin(problem.start_theta))
    rows = np.arange(problem.grid.shape[0]) - 0.5 * (problem.grid.shape[0] - 1)
    weight = 1.0 / (1.0 + np.minimum(problem.clearance, 1e6))
    candidates.append(float(np.sum(weight.sum(axis=1) * (rows - problem.start_U[1]))))
    for value in candidates:
        if value > 1e-12:
            return 1
        if value < -1e-12:
            return -1
    return 1


def _nearest_cells(grid: GridSpec, point_U) -> list[tuple[int, int]]:
    """The grid cells (row, column) nearest a point in centred cell units
    (one, or two or four where it lies half way), inside the grid."""
    rows = sorted(set(int(v) for v in axis_cells(point_U[1], grid.shape[0])))
    columns = sorted(set(int(v) for v in axis_cells(point_U[0], grid.shape[1])))
    return [(i, j) for i in rows for j in columns
            if 0 <= i < grid.shape[0] and 0 <= j < grid.shape[1]]


def _grid_distances(cost: np.ndarray, resolution: float, sources: list) -> np.ndarray:
    """(len(sources), cells) the cheapest 8-connected route cost from each
    source cell (flat index) to every cell over the cells of finite ``cost``
    (an edge: its length times the mean of its two cells' costs); +inf where
    none."""
    rows, columns = cost.shape
    padded = np.full((rows + 2, columns + 2), np.inf)
    padded[1:-1, 1:-1] = cost
    width = columns + 2
    nodes = np.flatnonzero(np.isfinite(padded))
    local = np.full(padded.size, -1, dtype=np.int64)
    local[nodes] = np.arange(len(nodes))
    flat = padded.ravel()
    here = flat[nodes]
    targets, weights, links = [], [], []
    for di, dj in GRID_STEPS:
        neighbour = nodes + di * width + dj
        target = local[neighbour]
        links.append(target >= 0)
        targets.append(target)
        weights.append((0.5 * resolution * math.hypot(di, dj)) * (here + flat[neighbour]))
    targets = np.stack(targets, axis=1)
    weights = np.stack(weights, axis=1)
    keep = np.stack(links, axis=1)
    counts = keep.sum(axis=1)
    graph = sparse.csr_matrix((weights[keep], targets[keep].astype(np.int32),
                               np.concatenate([[0], np.cumsum(counts)])),
                              shape=(len(nodes), len(nodes)))
    r, c = np.divmod(np.asarray(sources, dtype=np.int64), columns)
    source_nodes = local[(r + 1) * width + c + 1]
    result = np.full((len(sources), rows * columns), np.inf)
    ok = source_nodes >= 0
    if ok.any():
        distance = dijkstra(graph, directed=True, indices=source_nodes[ok])
        pr, pc = np.divmod(nodes, width)
        result[np.flatnonzero(ok)[:, None], (pr - 1) * columns + (pc - 1)] = distance
    return result


def _snapped_cell(problem: _Problem, point_U, radius: float) -> list[int]:
    """Flat indices of the passable cells nearest a point (its own nearest
    cells if passable; else the nearest within ``radius`` [m], all as near)."""
    grid = problem.grid
    own = [i * grid.shape[1] + j for i, j in _nearest_cells(grid, point_U)
           if problem.passable[i, j]]
    if own:
        return own
    rows, columns = np.nonzero(problem.passable)
    u = cell_coordinates(grid, rows, columns)
    d2 = (u[:, 0] - point_U[0]) ** 2 + (u[:, 1] - point_U[1]) ** 2
    near = d2 <= (radius / grid.resolution) ** 2
    if not near.any():
        return []
    least = d2[near].min()
    pick = near & (d2 <= least)
    return list(rows[pick] * grid.shape[1] + columns[pick])


def _route(problem: _Problem):
    """The 2-D stage: (cost through each cell (grid-shaped), the route mask),
    or None when no 2-D route joins start and goal."""
    p = problem.params
    model = CostModel(min_clearance=problem.extras["threshold"],
                      preferred_clearance=problem.footprint.reach + problem.safety_distance,
                      clearance_weight=0.5, edge_band=p.edge_band, edge_weight=p.edge_weight)
    cost = traversal_cost(problem.clearance, model)
    cost = np.where(problem.passable, cost, np.inf)
    starts = _snapped_cell(problem, problem.start_U, p.start_snap_radius)
    goals = _snapped_cell(problem, problem.goal_U, p.goal_snap_radius)
    if not starts or not goals:
        return None
    distances = _grid_distances(cost, problem.grid.resolution, starts + goals)
    from_start = distances[:len(starts)].min(axis=0)
    from_goal = distances[len(starts):].min(axis=0)
    through = (from_start + from_goal).reshape(problem.grid.shape)
    best = float(np.min(through))
    if not np.isfinite(best):
        return None
    on_route = through <= best * (1.0 + 1e-9) + 1e-9
    problem.extras["start_cells"], problem.extras["goal_cells"] = starts, goals
    problem.extras["reachable"] = np.isfinite(from_start).reshape(problem.grid.shape)
    return on_route


def _dilated(mask: np.ndarray, cells: int) -> np.ndarray:
    """``mask`` grown by ``cells`` cells (a square: separable, exact, symmetric)."""
    if cells <= 0:
        return mask.copy()
    return ndimage.maximum_filter(mask, size=2 * cells + 1, mode="constant", cval=False)


def _corridor(problem: _Problem, route: np.ndarray, widths) -> np.ndarray:
    """The cells searched: round the route (``widths`` = (free, tight) half
    widths [m]), or every cell joined to the start (``widths`` None)."""
    reachable = problem.extras["reachable"]
    if widths is None:
        return reachable
    free, tight = widths
    res = problem.grid.resolution
    # Where some heading may not keep d_s (the farthest core point half a
    # cell diagonal beyond its reach for the rounding).
    turn_free = (problem.need + problem.footprint.radius + problem.footprint.core_reach
                 + 0.5 * SQRT2 * res)
    tight_cells = route & (problem.clearance < turn_free)
    near = _dilated(route, int(round(free / res)))
    if tight_cells.any():
        near |= _dilated(tight_cells, int(round(tight / res)))
    return near & reachable


def _search(problem: _Problem, mask: np.ndarray):
    """The lattice search over the cells of ``mask``: (lattice, fields, the
    path's states, its cost, start snapped, goal snapped), or None if the
    start is not joined to the goal there."""
    grid, bins, p = problem.grid, problem.bins, problem.params
    lattice = Lattice.of(grid, bins, mask)
    fields = footprint_fields(problem.clearance, lattice, problem.footprint, problem.cap,
                              knights=problem.motion.knight_steps)
    valid = fields.clearance >= problem.need
    turnable = fields.turning >= problem.need
    factor = clearance_factor(fields.clearance, problem.safety_distance, problem.slack, p)
    goals, goal_snapped = _goal_states(problem, lattice, valid)
    if len(goals) == 0:
        return None
    states, targets, weights = _slots(problem, lattice, fields, valid, turnable, factor)
    index = np.full(lattice.size, -1, dtype=np.int64)
    index[states] = np.arange(len(states))
    compact = dijkstra(_graph(targets, weights), directed=True, indices=index[goals],
                       min_only=True)
    to_go = np.full(lattice.size, np.inf)
    to_go[states] = compact
    start, snapped = _start_state(problem, lattice, valid, to_go)
    if start is None:
        return None
    walk = _walk(problem, targets, weights, compact, int(index[start]))
    if walk is None:
        return None
    return (lattice, fields, states[np.asarray(walk)], float(to_go[start]), snapped,
            goal_snapped)


def _slots(problem: _Problem, lattice: Lattice, fields: FootprintFields, valid, turnable,
           factor):
    """The valid states (ascending) and their moves: (states (v,), targets
    (v, S + 2) as indices into ``states`` (−1: none), costs (v, S + 2)) — the
    S steps of the motion model, then the turns by +1 and −1 bin. A knight
    step also needs its middle to keep d_s."""
    bins, n = problem.bins, len(lattice.cells)
    K = bins.count
    steps = problem.motion.steps
    lengths = problem.motion.step_lengths(problem.grid.resolution)
    turn = problem.motion.turn_cost(bins, problem.footprint.reach)
    neighbours = lattice.neighbours(steps)
    flat_valid, flat_factor = valid.ravel(), factor.ravel()
    states = np.flatnonzero(flat_valid)
    index = np.full(lattice.size, -1, dtype=np.int64)
    index[states] = np.arange(len(states))
    k, c = np.divmod(states, n)
    own = flat_factor[states]
    S = len(steps)
    targets = np.empty((len(states), S + 2), dtype=np.int64)
    weights = np.empty((len(states), S + 2))
    row = k * n
    for m, (di, dj) in enumerate(steps):
        other = neighbours[m][c]
        target = index[row + other]
        ok = (other >= 0) & (target >= 0)
        if (di, dj) in KNIGHT_AXES:
            middle = fields.midpoints[KNIGHT_AXES.index((di, dj))].ravel()
            ok &= middle[states] >= problem.need
        elif (-di, -dj) in KNIGHT_AXES:  # the middle is checked from the other end
            middle = fields.midpoints[KNIGHT_AXES.index((-di, -dj))].ravel()
            ok &= middle[row + np.maximum(other, 0)] >= problem.need
        targets[:, m] = np.where(ok, target, -1)
        weights[:, m] = (0.5 * lengths[m]) * (own + flat_factor[row + other])
    flat_turnable = turnable.ravel()
    up = ((k + 1) % K) * n + c
    targets[:, S] = np.where(flat_turnable[states], index[up], -1)
    weights[:, S] = (0.5 * turn) * (own + flat_factor[up])
    down = ((k - 1) % K) * n + c
    targets[:, S + 1] = np.where(flat_turnable[down], index[down], -1)
    weights[:, S + 1] = (0.5 * turn) * (own + flat_factor[down])
    return states, targets, weights


def _graph(targets: np.ndarray, weights: np.ndarray) -> sparse.csr_matrix:
    """The CSR graph of the moves that exist."""
    keep = targets >= 0
    counts = keep.sum(axis=1)
    size = len(targets)
    return sparse.csr_matrix((weights[keep], targets[keep].astype(np.int32),
                              np.concatenate([[0], np.cumsum(counts)])), shape=(size, size))


def _goal_states(problem: _Problem, lattice: Lattice, valid) -> tuple[np.ndarray, bool]:
    """The goal states (valid) and whether they were snapped."""
    bins, grid = problem.bins, problem.grid
    if problem.goal_theta is None:
        goal_bins = np.arange(bins.count)
    else:
        nearest = bins.nearest(problem.goal_theta)
        spread = np.arange(-problem.params.goal_tolerance, problem.params.goal_tolerance + 1)
        goal_bins = np.unique((nearest[:, None] + spread[None, :]) % bins.count)
    own = [lattice.local[i * grid.shape[1] + j] for i, j in _nearest_cells(grid, problem.goal_U)]
    own = np.array([c for c in own if c >= 0], dtype=np.int64)
    if len(own):
        states = lattice.state(goal_bins[:, None], own[None, :]).ravel()
        ok = valid.ravel()[states]
        if ok.any():
            return np.sort(states[ok]), False
    # Snapped: the valid goal-bin states nearest the goal within the radius.
    rows, columns = lattice.rows_columns(np.arange(len(lattice.cells)))
    u = cell_coordinates(grid, rows, columns)
    d2 = (u[:, 0] - problem.goal_U[0]) ** 2 + (u[:, 1] - problem.goal_U[1]) ** 2
    near = d2 <= (problem.params.goal_snap_radius / grid.resolution) ** 2
    usable = valid[goal_bins][:, near]
    if not usable.any():
        return np.zeros(0, dtype=np.int64), True
    cells = np.flatnonzero(near)
    has = usable.any(axis=0)
    least = d2[cells[has]].min()
    chosen = cells[has & (d2[cells] <= least)]
    b, c = np.nonzero(valid[goal_bins][:, chosen])
    return np.sort(lattice.state(goal_bins[b], chosen[c])), True


def _start_state(problem: _Problem, lattice: Lattice, valid, to_go):
    """(the start state, snapped) or (None, False): the nearest state to the
    robot's pose if valid and joined to the goal, else the cheapest valid
    joined state within the snap radius (its distance and turning from the
    robot counted); ties broken mirror-symmetrically."""
    bins, grid = problem.bins, problem.grid
    own_bins = bins.nearest(problem.start_theta)
    own_cells = [lattice.local[i * grid.shape[1] + j]
                 for i, j in _nearest_cells(grid, problem.start_U)]
    own_cells = np.array([c for c in own_cells if c >= 0], dtype=np.int64)
    if len(own_cells):
        states = lattice.state(own_bins[:, None], own_cells[None, :]).ravel()
        ok = valid.ravel()[states] & np.isfinite(to_go[states])
        if ok.any():
            return _least(problem, lattice, states[ok], to_go[states[ok]]), False
        if valid.ravel()[states].any():
            return None, False  # the robot keeps d_s but cannot go on from here
    rows, columns = lattice.rows_columns(np.arange(len(lattice.cells)))
    u = cell_coordinates(grid, rows, columns)
    distance = np.hypot(u[:, 0] - problem.start_U[0], u[:, 1] - problem.start_U[1])
    near = np.flatnonzero(distance <= problem.params.start_snap_radius / grid.resolution)
    if len(near) == 0:
        return None, False
    k, c = np.meshgrid(np.arange(bins.count), near, indexing="ij")
    states = lattice.state(k, c).ravel()
    ok = valid.ravel()[states] & np.isfinite(to_go[states])
    if not ok.any():
        return None, False
    states = states[ok]
    sk, sc = lattice.split(states)
    turning = bins.distance(sk[:, None], own_bins[None, :]).min(axis=1)
    approach = (grid.resolution * distance[sc]
                + problem.motion.turn_cost(bins, problem.footprint.reach) * turning)
    return _least(problem, lattice, states, to_go[states] + approach), True


def _least(problem: _Problem, lattice: Lattice, states: np.ndarray, values: np.ndarray) -> int:
    """The state of least value; of equal ones, the first in a mirror-equivariant
    order (by column, then by row and bin toward the chirality's side)."""
    k, c = lattice.split(states)
    rows, columns = lattice.rows_columns(c)
    signed = problem.bins.signed(k)
    u = cell_coordinates(problem.grid, rows, columns)
    order = np.lexsort((-problem.sigma * signed, -problem.sigma * u[:, 1], u[:, 0], values))
    return int(states[order[0]])


def _priority(steps: tuple, sigma: int) -> list[int]:
    """The slots (the steps, then turn +1, −1) in the order that breaks exact
    ties: straight on in x, then in y toward the chirality's side, the
    diagonals, the knight steps, then the turns; mirrored for sigma −1."""
    order = [(0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (-1, 1), (1, -1), (-1, -1),
             (1, 2), (-1, 2), (2, 1), (-2, 1), (1, -2), (-1, -2), (2, -1), (-2, -1)]
    slots = [steps.index((sigma * di, dj)) for di, dj in order if (di, dj) in steps]
    S = len(steps)
    return slots + ([S, S + 1] if sigma > 0 else [S + 1, S])


def _walk(problem: _Problem, targets, weights, to_go, start: int) -> list[int] | None:
    """The states from ``start`` to a goal, each step to the neighbour of least
    edge cost plus cost to go (ties: :func:`_priority`)."""
    order = _priority(problem.motion.steps, problem.sigma)
    path = [start]
    state = start
    limit = len(to_go)
    while to_go[state] > 0.0:
        row_t, row_w = targets[state], weights[state]
        best, best_value = -1, math.inf
        for slot in order:
            t = int(row_t[slot])
            if t < 0:
                continue
            value = float(row_w[slot]) + float(to_go[t])
            if value < best_value:
                best, best_value = t, value
        if best < 0 or len(path) > limit:
            return None
        path.append(best)
        state = best
    return path


def _pose_path(problem: _Problem, lattice, fields, states, cost, snapped, goal_snapped,
               attempt: int) -> PosePath:
    """The :class:`PosePath` of the search's result."""
    bins, grid = problem.bins, problem.grid
    k, c = lattice.split(np.asarray(states))
    rows, columns = lattice.rows_columns(c)
    u = cell_coordinates(grid, rows, columns).astype(float)
    # Headings unwrapped from the robot's: each turn is one bin.
    first = bins.signed(k[0]) * bins.step
    theta0 = problem.start_theta + float(wrap_angle(first - problem.start_theta))
    steps = np.zeros(len(k))
    steps[1:] = ((k[1:] - k[:-1] + bins.count // 2) % bins.count - bins.count // 2) * bins.step
    theta = theta0 + np.cumsum(steps)
    kept = fields.clearance[k, c]
    poses = [np.column_stack([u, theta])]
    floors = [kept]
    # The robot's own pose first, the goal pose last where it keeps d_s.
    start_pose = np.array([[*problem.start_U, problem.start_theta]])
    poses.insert(0, start_pose)
    floors.insert(0, np.array([-math.inf]))
    if not goal_snapped:
        goal_theta = theta[-1] if problem.goal_theta is None else (
            theta[-1] + float(wrap_angle(problem.goal_theta - theta[-1])))
        goal_pose = np.array([[*problem.goal_U, goal_theta]])
        if centred_pose_clearance(problem.clearance, grid, goal_pose,
                                  problem.footprint)[0] >= problem.need:
            poses.append(goal_pose)
            floors.append(np.array([problem.need]))
    poses = np.vstack(poses)
    floors = np.concatenate(floors)
    if problem.params.shortcut:
        poses = _shortcut(problem, poses, floors)
    poses = _resampled(problem, poses)
    points = world(grid, poses[:, :2])
    admissible = _admissible(problem, lattice, fields, poses)
    clearance = centred_pose_clearance(problem.clearance, grid, poses, problem.footprint)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    headings = poses[:, 2]
    for array in (points, headings, arc, clearance, admissible):
        array.setflags(write=False)
    constrained = ~admissible.all(axis=1)
    constrained.setflags(write=False)
    bin_headings = bins.angles()
    bin_headings.setflags(write=False)
    return PosePath(points, headings, arc, clearance, constrained, admissible, bin_headings,
                    cost, bool(snapped), bool(goal_snapped), lattice.size,
                    attempt)


def _interpolated(a: np.ndarray, b: np.ndarray, resolution: float, reach: float) -> np.ndarray:
    """Poses (centred cell units, heading) from ``a`` to ``b`` straight, both
    included: at most half a cell apart, and at most half a cell of arc for
    the footprint's farthest point."""
    count = max(1, int(math.ceil(max(2.0 * math.hypot(b[0] - a[0], b[1] - a[1]),
                                     2.0 * abs(b[2] - a[2]) * reach / resolution))))
    t = np.arange(count + 1)[:, None] / count
    return a[None, :] + t * (b - a)[None, :]


def _shortcut(problem: _Problem, poses: np.ndarray, floors: np.ndarray) -> np.ndarray:
    """The poses kept where the straight moves between them keep at least the
    clearance of the lattice path over what they skip (at most d_s plus the
    comfort margin, at least what keeps d_s)."""
    grid, reach = problem.grid, problem.footprint.core_reach
    comfort = problem.safety_distance + problem.params.comfort_margin
    n = len(poses)

    def straight(i: int, j: int) -> bool:
        floor = max(min(comfort, float(np.min(floors[i:j + 1]))), problem.need)
        between = _interpolated(poses[i], poses[j], grid.resolution, reach)[1:-1]
        if len(between) == 0:
            return True
        return bool(np.all(centred_pose_clearance(problem.clearance, grid, between,
                                                  problem.footprint) >= floor))

    kept = [0]
    i = 0
    while i < n - 1:
        good, step = i + 1, 1
        bad = None
        while good + step < n:
            if straight(i, good + step):
                good += step
                step *= 2
            else:
                bad = good + step
                break
        if bad is None and good < n - 1:
            bad = n
        if bad is not None:
            low, high = good, bad
            while high - low > 1:
                middle = (low + high) // 2
                if straight(i, middle):
                    low = middle
                else:
                    high = middle
            good = low
        kept.append(good)
        i = good
    return poses[kept]


def _resampled(problem: _Problem, poses: np.ndarray) -> np.ndarray:
    """The poses with points between them every cell and every heading bin at
    most (straight, position and heading together)."""
    step = problem.bins.step
    pieces = [poses[:1]]
    for a, b in zip(poses[:-1], poses[1:]):
        count = max(1, int(math.ceil(max(math.hypot(b[0] - a[0], b[1] - a[1]),
                                         abs(b[2] - a[2]) / step) - 1e-9)))
        t = np.arange(1, count + 1)[:, None] / count
        pieces.append(a[None, :] + t * (b - a)[None, :])
    return np.vstack(pieces)


def _admissible(problem: _Problem, lattice: Lattice, fields: FootprintFields,
                poses: np.ndarray) -> np.ndarray:
    """(n, K) the bins that keep d_s at each pose's position: from the
    lattice's fields at its nearest cells (all of them where it lies half
    way), or measured where a cell is not in the lattice."""
    grid, bins = problem.grid, problem.bins
    result = np.ones((len(poses), bins.count), dtype=bool)
    rows = axis_cells(poses[:, 1], grid.shape[0])
    columns = axis_cells(poses[:, 0], grid.shape[1])
    angles = bins.angles()
    for r in rows:
        for col in columns:
            inside = (r >= 0) & (r < grid.shape[0]) & (col >= 0) & (col < grid.shape[1])
            flat = np.where(inside, r * grid.shape[1] + col, 0)
            local = np.where(inside, lattice.local[flat], -1)
            known = local >= 0
            result[known] &= (fields.clearance[:, local[known]] >= problem.need).T
            unknown = np.flatnonzero(~known)
            if len(unknown):
                u = cell_coordinates(grid, np.clip(r[unknown], 0, grid.shape[0] - 1),
                                     np.clip(col[unknown], 0, grid.shape[1] - 1))
                probe = np.column_stack([np.repeat(u, bins.count, axis=0),
                                         np.tile(angles, len(unknown))])
                measured = centred_pose_clearance(problem.clearance, grid, probe,
                                                  problem.footprint)
                result[unknown] &= (measured.reshape(len(unknown), bins.count)
                                    >= problem.need) & inside[unknown, None]
    return result
