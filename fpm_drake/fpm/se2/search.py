"""The pose planner (ours): the cheapest path of poses (x, y, θ) for the
robot's own footprint on an occupancy map, keeping d_s where the map allows,
planning translation and rotation together so that turns happen where they
fit — including the goal's own heading.

The design follows OMPL's split of state space, validity checker and search,
and Nav2's Smac planners' SE(2) footprint checks on a lattice of cells ×
heading bins with an omnidirectional motion model; the search is SciPy's
compiled Dijkstra in a corridor round a 2-D route rather than A* over the
whole map (docs/se2_planner.md).

Stages:

1. **2-D route** (:mod:`.route`): the centre's cheapest route on the map,
   and the corridor round it — wider where the heading is constrained.
2. **Lattice graph** (:mod:`.graph`, :mod:`.validity`): the corridor's
   cells × heading bins whose footprint keeps the clearance, a single node
   for a cell where no heading matters, and their moves.
3. **Search**: SciPy's Dijkstra from the goal states gives every node its
   cost to go; the path walks down it from the start state.
4. **Path** (:mod:`.path`): headings filled in, shortcut, resampled.

**Clearance.** A path keeps d_s less the grid's slack (half a cell diagonal:
the 2-D planner's) wherever it can: the corridors are searched in turn, then
every cell joined to the start. Where no path keeps it (a bend the body
cannot turn in with d_s), the largest clearance that a path can keep —
down to ``least_clearance``, which keeps the footprint off every occupied
cell — is found by bisection over the moves' clearances (SciPy's connected
components) and the path keeps that (``relaxed``), with an extra cost below
d_s so that it keeps d_s elsewhere. Otherwise there is no path: None.

**Start and goal.** The start is the lattice state nearest the robot's
pose; if that does not keep the clearance (the robot stands too near
something), the path starts from the cheapest state that does within
``start_snap_radius`` (the robot's distance to it and turning counted) and
says so. The goal is the goal pose's cell with the bins within
``goal_tolerance`` bins of its heading, or every heading for a position
goal; where none keeps the clearance, the nearest that do within
``goal_snap_radius``.

**Mirror symmetry and determinism.** Dijkstra's distances do not depend on
the order in which it visits nodes (each is the least over its neighbours),
and every cost is computed from the map by operations exact under the
mirror y → −y (centred cell units, heading bins as integers times a
constant, a canonical distance transform, ties between two nearest cells
read as the worse of both). Exact ties between moves are broken by a fixed
order of the moves mirrored with the world's chirality
(:func:`fpm_drake.fpm.se2.route.chirality`): a world and its mirror give
mirrored paths, and the same input the same path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse.csgraph import dijkstra

from fpm_drake.fpm.planner import GridSpec
from fpm_drake.fpm.se2.graph import (
    LatticeGraph,
    bin_rank,
    free_cells,
    lattice_graph,
    walk,
)
from fpm_drake.fpm.se2.path import (
    PosePath,
    admissible_bins,
    frozen,
    interpolated,
    node_headings,
    reachable_bins,
    resampled,
    shortcut,
    signed_remainder,
    to_world,
)
from fpm_drake.fpm.se2.route import (
    SQRT2,
    chirality,
    corridor,
    grid_cost_to_go,
    nearest_cells,
    route_cost,
    snapped_cells,
    walk_route,
)
from fpm_drake.fpm.se2.state_space import (
    HeadingBins,
    Lattice,
    MotionModel,
    cell_coordinates,
    centred,
)
from fpm_drake.fpm.se2.validity import (
    Footprint,
    canonical_clearance,
    centred_pose_clearance,
    footprint_fields,
    footprint_for,
)
from fpm_drake.fpm.validation import require_range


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
        relax: where no path keeps d_s, plan the one that keeps the most.
        relax_weight: a state at ``least_clearance`` costs this more again
            per metre, linear from d_s less the slack down.
        least_clearance: [m] the least clearance of a relaxed path; None:
            a cell diagonal plus a quarter cell (half the footprint's sample
            spacing), which keeps the footprint off every occupied cell.
        slack: [m] the map's discretisation allowance on d_s; None: half a
            cell diagonal (the 2-D planner's).
        corridors: ((free, tight) half widths [m], …) round the 2-D route,
            searched in turn (``tight`` round its constrained cells); after
            the last, every cell joined to the start if
            ``search_everywhere``.
        search_everywhere: see ``corridors``.
        goal_tolerance: bins the goal heading may be off (0: the nearest bin).
        start_snap_radius: [m] how far the path may start from the robot when
            its own pose does not keep the clearance.
        goal_snap_radius: [m] how far from the goal the path may end when the
            goal pose does not keep the clearance.
        shortcut: straighten the lattice path where straight moves keep its
            clearance.
        max_states: a search over more states (cells × bins) is not made.
    """

    heading_bins: int = 48
    turn_weight: float = 1.0
    knight_steps: bool = False
    comfort_margin: float = 0.2
    clearance_weight: float = 1.0
    edge_band: float = 0.1
    edge_weight: float = 4.0
    relax: bool = True
    relax_weight: float = 10.0
    least_clearance: float | None = None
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
                    "relax_weight", "start_snap_radius", "goal_snap_radius"):
            require_range(key, getattr(self, key), low=0.0)
        require_range("edge_band", self.edge_band, low=0.0, low_inclusive=False)
        for key in ("slack", "least_clearance"):
            if getattr(self, key) is not None:
                require_range(key, getattr(self, key), low=0.0)
        for free, tight in self.corridors:
            require_range("corridor half width", free, low=0.0)
            require_range("corridor half width", tight, low=free)
        require_range("goal_tolerance", self.goal_tolerance, low=0, high=self.heading_bins // 2)
        require_range("max_states", self.max_states, low=1)


def clearance_factor(clearance, safety_distance: float, slack: float, least: float,
                     params: PosePlannerParams) -> np.ndarray:
    """The cost factor (≥ 1) of states whose footprint has ``clearance`` [m] on
    the map: 1 from d_s + comfort_margin on; toward d_s − slack, +
    clearance_weight linearly and + edge_weight quadratically within
    edge_band of it; below it (a relaxed path), + relax_weight linearly
    down to ``least``."""
    clearance = np.asarray(clearance, dtype=float)
    need = safety_distance - slack
    narrowness = np.clip((safety_distance + params.comfort_margin - clearance)
                         / (params.comfort_margin + slack), 0.0, 1.0)
    edge = np.clip((need + params.edge_band - clearance) / params.edge_band, 0.0, 1.0)
    below = np.clip((need - clearance) / max(need - least, 1e-9), 0.0, 1.0)
    return (1.0 + params.clearance_weight * narrowness + params.edge_weight * edge * edge
            + params.relax_weight * below)


@dataclass(frozen=True)
class _Problem:
    """What every attempt of one planning call shares."""

    clearance: np.ndarray
    grid: GridSpec
    footprint: Footprint
    relaxed_footprint: Footprint
    bins: HeadingBins
    motion: MotionModel
    params: PosePlannerParams
    safety_distance: float
    slack: float
    need: float
    least: float
    cap: float
    start_U: np.ndarray
    start_theta: float
    goal_U: np.ndarray
    goal_theta: float | None
    sigma: int


def plan_pose_path(clearance: np.ndarray, grid: GridSpec, start_W, goal_W, footprint,
                   safety_distance: float, params: PosePlannerParams | None = None
                   ) -> PosePath | None:
    """The cheapest :class:`~fpm_drake.fpm.se2.path.PosePath` from the robot's
    pose ``start_W`` = X_WR (x, y, θ) to ``goal_W`` — a pose (x, y, θ), or a
    position (x, y) (or θ NaN) for any heading — for ``footprint`` (a
    :class:`~fpm_drake.fpm.capsule.Capsule`, convex outline vertices (M, 2)
    in the robot frame R, or a :class:`~fpm_drake.fpm.se2.validity.Footprint`)
    keeping ``safety_distance`` on the map ``clearance``
    (:func:`fpm_drake.fpm.planner.clearance_map`) of ``grid``; None if there
    is none (also for a start or goal off the map).

    Translation and rotation are planned together on a lattice of cells ×
    heading bins, in a corridor round a 2-D route (module docstring)."""
    params = params or PosePlannerParams()
    problem = _problem(clearance, grid, start_W, goal_W, footprint, safety_distance, params)
    if problem is None:
        return None
    levels = [problem.need]
    if params.relax and problem.least < problem.need:
        levels.append(problem.least)
    for least in levels:
        route = _route(problem, least)
        if route is None:
            continue
        on_route, constrained, reachable = route
        attempts = list(params.corridors) + ([None] if params.search_everywhere else [])
        searched = []
        for attempt, widths in enumerate(attempts):
            mask = reachable if widths is None else corridor(
                on_route, constrained, reachable, grid.resolution, *widths)
            if any(np.array_equal(mask, before) for before in searched):
                continue
            searched.append(mask)
            if int(mask.sum()) * problem.bins.count > params.max_states:
                break
            found = _search(problem, mask, least)
            if found is not None:
                return _pose_path(problem, *found, attempt=attempt)
    return None


def _problem(clearance, grid, start_W, goal_W, footprint, safety_distance, params):
    """The shared data of a planning call (None if start or goal lies off the map)."""
    require_range("safety_distance", safety_distance, low=0.0)
    bins = HeadingBins(int(params.heading_bins))
    slack = 0.5 * SQRT2 * grid.resolution if params.slack is None else float(params.slack)
    need = safety_distance - slack
    least = (SQRT2 * grid.resolution + 0.25 * grid.resolution
             if params.least_clearance is None else float(params.least_clearance))
    shape = footprint
    footprint = footprint_for(shape, grid.resolution, need)
    relaxed_footprint = footprint_for(shape, grid.resolution, min(least, need))
    cap = max(safety_distance + params.comfort_margin, need + params.edge_band)
    canonical = canonical_clearance(clearance, grid.resolution)
    start = np.asarray(start_W, dtype=float).reshape(-1)
    goal = np.asarray(goal_W, dtype=float).reshape(-1)
    goal_theta = float(goal[2]) if len(goal) > 2 and np.isfinite(goal[2]) else None
    start_U, goal_U = centred(grid, start[:2]), centred(grid, goal[:2])
    half = 0.5 * (np.array(grid.shape[::-1]) - 1)
    if np.any(np.abs(start_U) > half + 0.5) or np.any(np.abs(goal_U) > half + 0.5):
        return None
    sigma = chirality(start_U, goal_U, float(start[2]), goal_theta, canonical)
    return _Problem(canonical, grid, footprint, relaxed_footprint, bins,
                    MotionModel(params.turn_weight, params.knight_steps), params,
                    float(safety_distance), slack, need, min(least, need), cap, start_U,
                    float(start[2]), goal_U, goal_theta, sigma)


def _route(problem: _Problem, least: float):
    """(the 2-D route's cells, the cells where some heading may not keep
    ``least``, the cells joined to the goal), grid-shaped masks; None when
    no 2-D route joins start and goal."""
    p, grid, footprint = problem.params, problem.grid, problem.footprint
    cost = route_cost(problem.clearance, footprint, least, problem.safety_distance,
                      p.edge_band, p.edge_weight)
    passable = np.isfinite(cost)
    starts = snapped_cells(grid, passable, problem.start_U, p.start_snap_radius)
    goals = snapped_cells(grid, passable, problem.goal_U, p.goal_snap_radius)
    if not starts or not goals:
        return None
    to_go = grid_cost_to_go(cost, grid.resolution, goals)
    if not np.isfinite(to_go[starts]).any():
        return None
    cells = walk_route(cost, grid.resolution, to_go.reshape(grid.shape), starts, problem.sigma)
    on_route = np.zeros(grid.shape, dtype=bool)
    on_route.ravel()[cells] = True
    # Where some heading may not keep ``least`` (the farthest core point a
    # half cell diagonal beyond its reach for the rounding).
    turn_free = (least + footprint.radius + footprint.core_reach
                 + 0.5 * SQRT2 * grid.resolution)
    constrained = problem.clearance < turn_free
    return on_route, constrained, np.isfinite(to_go).reshape(grid.shape)


def _search(problem: _Problem, mask: np.ndarray, least: float):
    """The lattice search over the cells of ``mask`` keeping at least
    ``least``: (the footprint checked, graph, the path's nodes, its cost,
    start snapped, goal snapped, the clearance kept), or None."""
    p = problem.params
    footprint = problem.footprint if least >= problem.need else problem.relaxed_footprint
    lattice = Lattice.of(problem.grid, problem.bins, mask)
    fields = footprint_fields(problem.clearance, lattice, footprint, problem.cap,
                              knights=problem.motion.knight_steps)
    factor = clearance_factor(fields.clearance, problem.safety_distance, problem.slack,
                              problem.least, p)
    # A free cell keeps d_s anywhere within half the longest step of it.
    free_clearance = problem.need + 0.5 * float(
        np.max(problem.motion.step_lengths(problem.grid.resolution)))
    _, free_level = free_cells(fields, free_clearance)
    free_factor = clearance_factor(free_level, problem.safety_distance, problem.slack,
                                   problem.least, p)
    graph = lattice_graph(lattice, fields, factor, free_factor, problem.motion,
                          problem.footprint.reach, least, free_clearance, problem.sigma)
    kept = problem.need
    if least < problem.need:
        kept = _bottleneck(problem, graph, least)
        if kept is None:
            return None
    goals, goal_snapped = _goal_nodes(problem, graph, kept)
    if len(goals) == 0:
        return None
    moves = graph.restricted(kept)
    to_go = dijkstra(moves, directed=False, indices=goals, min_only=True)
    start, snapped = _start_node(problem, graph, footprint, kept, to_go)
    if start is None:
        return None
    nodes = walk(graph, moves, to_go, start)
    if nodes is None:
        return None
    return footprint, graph, nodes, float(to_go[start]), snapped, goal_snapped, kept


def _bottleneck(problem: _Problem, graph: LatticeGraph, least: float) -> float | None:
    """The largest clearance (a move's level, at least ``least``, at most
    d_s less the slack) that a path from the start to the goal can keep in
    ``graph``, by bisection over the moves' levels; None if none can."""
    levels = graph.move_level
    candidates = np.unique(np.concatenate([
        levels[(levels >= least) & (levels < problem.need)], [least, problem.need]]))

    def joined(level: float) -> bool:
        return graph.joined(level, _start_candidates(problem, graph, level),
                            _goal_nodes(problem, graph, level)[0])

    if not joined(candidates[0]):
        return None
    low, high = 0, len(candidates)  # candidates[low] is joined, [high] is not
    while high - low > 1:
        middle = (low + high) // 2
        if joined(candidates[middle]):
            low = middle
        else:
            high = middle
    return float(candidates[low])


def _own_nodes(problem: _Problem, graph: LatticeGraph, point_U, bins_wanted) -> np.ndarray:
    """The nodes at the cells nearest ``point_U`` with ``bins_wanted``: the
    free cell's node, or the tight states of those bins (−1: none)."""
    lattice = graph.lattice
    K, n = problem.bins.count, len(lattice.cells)
    cells = np.array([lattice.local[c] for c in nearest_cells(problem.grid, point_U)],
                     dtype=np.int64)
    cells = cells[cells >= 0]
    result = []
    for c in cells:
        if graph.free[c]:
            result.append(graph.node[K * n + c])
        else:
            result.extend(graph.node[np.asarray(bins_wanted) * n + c])
    return np.array(result, dtype=np.int64)


def _nodes_near(problem: _Problem, graph: LatticeGraph, point_U, radius: float):
    """(nodes, their cells' distance [cells] from ``point_U``) of every node
    within ``radius`` [m]."""
    lattice, grid = graph.lattice, problem.grid
    n = len(lattice.cells)
    _, c = np.divmod(graph.states, n)
    rows, columns = lattice.rows_columns(c)
    u = cell_coordinates(grid, rows, columns)
    distance = np.hypot(u[:, 0] - point_U[0], u[:, 1] - point_U[1])
    near = np.flatnonzero(distance <= radius / grid.resolution)
    return near, distance[near]


def _goal_bins(problem: _Problem) -> np.ndarray:
    """The heading bins a goal state may have."""
    bins = problem.bins
    if problem.goal_theta is None:
        return np.arange(bins.count)
    nearest = bins.nearest(problem.goal_theta)
    spread = np.arange(-problem.params.goal_tolerance, problem.params.goal_tolerance + 1)
    return np.unique((nearest[:, None] + spread[None, :]) % bins.count)


def _goal_nodes(problem: _Problem, graph: LatticeGraph, kept: float) -> tuple[np.ndarray, bool]:
    """The goal nodes keeping ``kept`` (ascending) and whether they were
    snapped (the nearest within the goal snap radius)."""
    goal_bins = _goal_bins(problem)
    own = _own_nodes(problem, graph, problem.goal_U, goal_bins)
    own = own[own >= 0]
    own = own[graph.level[own] >= kept]
    if len(own):
        return np.unique(own), False
    near, distance = _nodes_near(problem, graph, problem.goal_U, problem.params.goal_snap_radius)
    k, _ = np.divmod(graph.states[near], len(graph.lattice.cells))
    fits = (graph.level[near] >= kept) & ((k >= problem.bins.count) | np.isin(k, goal_bins))
    if not fits.any():
        return np.zeros(0, dtype=np.int64), True
    least = distance[fits].min()
    return np.unique(near[fits & (distance <= least)]), True


def _start_candidates(problem: _Problem, graph: LatticeGraph, kept: float) -> np.ndarray:
    """The nodes the path may start from keeping ``kept``: the robot's own,
    else those within the start snap radius."""
    own = _own_nodes(problem, graph, problem.start_U, problem.bins.nearest(problem.start_theta))
    own = own[own >= 0]
    own = own[graph.level[own] >= kept]
    if len(own):
        return own
    near, _ = _nodes_near(problem, graph, problem.start_U, problem.params.start_snap_radius)
    return near[graph.level[near] >= kept]


SNAP_CANDIDATES = 32
"""Snapped starts are tried for a clear approach this many at a time,
cheapest first."""


def _start_node(problem: _Problem, graph: LatticeGraph, footprint: Footprint, kept: float,
                to_go: np.ndarray):
    """(the start node, snapped) or (None, False): the robot's own node if it
    keeps ``kept`` and is joined to the goal, else the cheapest such node
    within the snap radius (its distance and turning from the robot counted)
    that the robot reaches straight without coming nearer anything than it
    stands; ties broken mirror-symmetrically. An own node cut off from the
    goal (in a corridor met at an angle between two heading bins the
    lattice's steps may not keep the clearance where the robot's straight
    move does) snaps too."""
    bins, grid = problem.bins, problem.grid
    own_bins = bins.nearest(problem.start_theta)
    own = _own_nodes(problem, graph, problem.start_U, own_bins)
    own = own[own >= 0]
    own = own[graph.level[own] >= kept]
    joined = own[np.isfinite(to_go[own])]
    if len(joined):
        return _least(problem, graph, joined, to_go[joined]), False
    near, distance = _nodes_near(problem, graph, problem.start_U,
                                 problem.params.start_snap_radius)
    ok = (graph.level[near] >= kept) & np.isfinite(to_go[near])
    if not ok.any():
        return None, False
    near, distance = near[ok], distance[ok]
    k, _ = np.divmod(graph.states[near], len(graph.lattice.cells))
    turning = np.where(k >= bins.count, 0,
                       bins.distance(np.minimum(k, bins.count - 1)[:, None],
                                     own_bins[None, :]).min(axis=1))
    approach = (grid.resolution * distance
                + problem.motion.turn_cost(bins, problem.footprint.reach) * turning)
    robot = np.array([*problem.start_U, problem.start_theta])
    # The move onto the lattice may come up to half a cell nearer than the
    # robot stands (its pose is off the cells' centres and bins), but not
    # nearer than a relaxed path may unless the robot stands nearer already.
    stands = min(kept, float(centred_pose_clearance(problem.clearance, grid, robot[None, :],
                                                    footprint)[0]))
    floor = max(min(stands, problem.least), stands - 0.5 * grid.resolution)
    ordered = _ordered(problem, graph, near, to_go[near] + approach)
    n = len(graph.lattice.cells)
    for chunk in range(0, len(ordered), SNAP_CANDIDATES):
        nodes = ordered[chunk:chunk + SNAP_CANDIDATES]
        pieces = []
        for node in nodes:
            k, c = divmod(int(graph.states[node]), n)
            rows, columns = graph.lattice.rows_columns(c)
            theta = problem.start_theta if k >= bins.count else problem.start_theta + \
                signed_remainder(float(bins.signed(k)) * bins.step - problem.start_theta)
            target = np.array([*cell_coordinates(grid, rows, columns), theta])
            pieces.append(interpolated(robot, target, grid.resolution, footprint.core_reach,
                                       bins.step))
        measured = centred_pose_clearance(problem.clearance, grid, np.vstack(pieces), footprint)
        owner = np.repeat(np.arange(len(nodes)), [len(piece) for piece in pieces])
        worst = np.full(len(nodes), math.inf)
        np.minimum.at(worst, owner, measured)
        clear = np.flatnonzero(worst >= floor - 1e-9)
        if len(clear):
            return int(nodes[clear[0]]), True
    return None, False


def _least(problem: _Problem, graph: LatticeGraph, nodes: np.ndarray, values: np.ndarray) -> int:
    """The node of least value; of equal ones, the first in a mirror-equivariant
    order (by column, then by row toward the chirality's side, then by bin)."""
    return int(_ordered(problem, graph, nodes, values)[0])


def _ordered(problem: _Problem, graph: LatticeGraph, nodes: np.ndarray, values: np.ndarray
             ) -> np.ndarray:
    """``nodes`` by value, equal ones in the mirror-equivariant order of :func:`_least`."""
    n = len(graph.lattice.cells)
    k, c = np.divmod(graph.states[nodes], n)
    rows, columns = graph.lattice.rows_columns(c)
    u = cell_coordinates(problem.grid, rows, columns)
    rank = np.where(k >= problem.bins.count, -1,
                    bin_rank(problem.bins, np.minimum(k, problem.bins.count - 1), problem.sigma))
    return nodes[np.lexsort((rank, -problem.sigma * u[:, 1], u[:, 0], values))]


def _pose_path(problem: _Problem, footprint: Footprint, graph: LatticeGraph, nodes, cost,
               snapped, goal_snapped, kept, attempt: int) -> PosePath:
    """The :class:`PosePath` of the search's result."""
    bins, grid, lattice = problem.bins, problem.grid, graph.lattice
    K, n = bins.count, len(lattice.cells)
    k, c = np.divmod(graph.states[nodes], n)
    rows, columns = lattice.rows_columns(c)
    u = cell_coordinates(grid, rows, columns).astype(float)
    index, theta = node_headings(np.where(k >= K, -1, k), bins, problem.start_theta,
                                 problem.goal_theta, problem.sigma)
    poses = [np.array([[*problem.start_U, problem.start_theta]]),
             np.column_stack([u[index], theta])]
    floors = [np.array([-math.inf]), graph.level[nodes][index]]
    if not goal_snapped:
        last = theta[-1]
        goal_theta = last if problem.goal_theta is None else (
            last + signed_remainder(problem.goal_theta - last))
        goal_pose = np.array([*problem.goal_U, goal_theta])
        approach = interpolated(poses[-1][-1], goal_pose, grid.resolution, footprint.core_reach,
                                bins.step)
        if np.all(centred_pose_clearance(problem.clearance, grid, approach, footprint) >= kept):
            poses.append(goal_pose[None, :])
            floors.append(np.array([kept]))
    poses, floors = np.vstack(poses), np.concatenate(floors)
    distinct = np.concatenate([[True], np.any(poses[1:] != poses[:-1], axis=1)])
    poses, floors = poses[distinct], floors[distinct]
    if problem.params.shortcut:
        poses = shortcut(problem.clearance, grid, footprint, poses, floors,
                         problem.safety_distance + problem.params.comfort_margin, kept,
                         bins.step)
    poses = resampled(poses, bins.step)
    admissible = admissible_bins(problem.clearance, grid, footprint, bins, poses, kept)
    leads_on = reachable_bins(admissible, poses[:, 2], bins, problem.goal_theta is None)
    clearance = centred_pose_clearance(problem.clearance, grid, poses, footprint)
    X_WR = to_world(grid, poses)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(X_WR[:, :2], axis=0).T))])
    constrained = ~admissible.all(axis=1)
    bin_headings = bins.angles()
    frozen(X_WR, arc, clearance, constrained, admissible, bin_headings, leads_on)
    return PosePath(X_WR, arc, clearance, constrained, admissible, bin_headings, float(kept),
                    bool(kept < problem.need), bool(snapped), bool(goal_snapped), cost,
                    len(graph.states), attempt, leads_on)
