"""Path guidance as Drake systems (ours): an occupancy map and a planner whose
carrot point is the goal of both FPM controllers.

- :class:`OccupancyMapper` holds what the robot knows as an occupancy grid: the
  scenario's static obstacles (``guidance.mode: known``) or a map accumulated
  from its own range scans (``sensed``: hits add evidence, beams that pass
  through a cell remove it, so moving obstacles fade).
- :class:`PathGuidance` plans a shortest path on that map (inflated by the
  capsule's narrowest half-extent plus d_s, a clearance cost preferring wide
  passages; :mod:`fpm_drake.fpm.planner`), replans at a low rate, at once when
  the path ahead is blocked, and with a penalty where the robot made no
  progress; it outputs a carrot point on the path — or the real goal, with
  its heading, once that is within reach.

The math is in :mod:`fpm_drake.fpm.planner`; these systems hold its state in
the Context.
"""

from __future__ import annotations

import copy
import math
import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from fpm_drake.fpm.directions import direction_grid, grid_unit_vectors
from fpm_drake.fpm.heading_plan import HEADING_BINS, HeadingPlan, plan_headings, planned_heading
from fpm_drake.fpm.planar_scene import robot_to_world, valid_beams
from fpm_drake.fpm.planner import (
    CostModel,
    GridSpec,
    Polyline,
    carrot,
    clearance_map,
    embedded,
    grid_around,
    grid_covering,
    plan_path,
    rasterize,
    traversal_cost,
    update_evidence,
)
from fpm_drake.fpm.tracking import Tracks
from fpm_drake.fpm.values import SharedArrays
from fpm_drake.sensors import declare_scan_input
from fpm_drake.signals import GOAL, ROBOT_STATE, Goal, GuidanceStatus, RobotState, make_vector
from fpm_drake.timing import declare_step_timing

PENALTY_RADIUS = 0.6
"""[m] the radius of the cost penalty put where the robot was held."""
PENALTY_COST = 8.0
"""A penalised cell costs this much more per metre (finite: if there is no
other way, the same path is taken again)."""
AGENT_PENALTY_FACTOR = 3.0
"""A robot held with another robot (an agent track) within AGENT_REACH of it
penalises the place this many times as much: that way is held by something
that may stay, and waiting for it costs both."""
AGENT_REACH = 2.5
"""[m] see AGENT_PENALTY_FACTOR. Such a penalty is dropped once its place,
within the sensing range, has no other robot within this of it: the robot
that gave way comes back once the other has gone."""
MOVER_MARGIN = 0.3
"""[m] scan hits within a moving track's radius plus this are the mover's."""
BLOCKED_CHECK_DISTANCE = 3.0
"""[m] the stretch of the path ahead that is checked against the map."""
ALL_ADMISSIBLE = np.ones(HEADING_BINS)
ALL_ADMISSIBLE.setflags(write=False)


@dataclass
class OccupancyGrid:
    """What a :class:`OccupancyMapper` outputs: the grid geometry, its occupied
    cells, their clearance (:func:`fpm_drake.fpm.planner.clearance_map`) and a
    version that changes with every update of the map."""

    grid: GridSpec
    occupied: np.ndarray
    clearance: np.ndarray
    version: int = 0


@dataclass
class MapMemory(SharedArrays):
    """The mapper's abstract state: the per-cell evidence, the occupied cells
    (the prior or'ed with positive evidence) and their clearance, recomputed
    only when a cell changed between free and occupied, a version counter
    of the updates, the grid they are on (a sensed map grows) and the prior
    on it (None: nothing known beforehand)."""

    evidence: np.ndarray
    occupied: np.ndarray
    clearance: np.ndarray
    version: int = 0
    grid: GridSpec | None = None
    prior: np.ndarray | None = None


def guidance_grid(points_W, params) -> GridSpec:
    """The map's grid for a robot: covering ``points_W`` (its start, goal and
    waypoints) with the guidance's margin, resolution and cell limit."""
    return grid_around(points_W, params.map_margin, params.resolution, params.max_cells)


GROW_BEYOND_SIGHT = 1.0
"""[m] a sensed map grows once a beam ends within this of its edge."""


class OccupancyMapper(LeafSystem):
    """An occupancy grid of what the robot knows.

    .. pydrake_system::

        name: OccupancyMapper
        input_ports:
        - range_scan
        - tracks
        output_ports:
        - occupancy

    With ``sensed`` the map starts empty (unknown is free) and takes in a
    range scan every ``period``
    (:func:`fpm_drake.fpm.planner.update_evidence`); otherwise it is the fixed
    ``prior`` (the scenario's static obstacles). With ``tracks`` (moving
    obstacles tracked, when ``tracking.enabled``), hits on a track not known
    to stand still (moving, or just come into range) mark nothing: another
    robot coming down a corridor does not close it on the map.
    ``occupancy`` is an :class:`OccupancyGrid`: the prior or'ed with the
    cells whose evidence is positive.

    A sensed map with ``guidance`` (its ``map_margin`` and ``max_cells``)
    grows as the robot explores: once a beam of a scan ends (on something, or
    in free space at ``max_range``) within GROW_BEYOND_SIGHT of the map's
    edge, the map grows by whole cells to cover the square the robot sees
    (``max_range`` all round) with ``map_margin`` more, as long as it keeps at
    most ``max_cells`` cells. A robot inside walls that the map covers sees
    none of its edge, and its map stays as it is. The map a robot starts with
    covers only its start and goal with that margin, and the way between them
    may leave it (a goal in the next room whose door is at the far end of the
    floor); without growing, the planner would find no way.
    """

    def __init__(self, grid: GridSpec, prior: np.ndarray | None, sensed: bool, period: float,
                 num_beams: int, max_range: float, tracking=None, guidance=None):
        super().__init__()
        self._tracking = tracking
        self._growth = guidance if sensed else None
        self._grid = grid
        occupied = np.zeros(grid.shape, dtype=bool) if prior is None else prior
        self._directions = direction_grid(num_beams)
        self._max_range = max_range
        self.scan_input = declare_scan_input(self, num_beams)
        initial = MapMemory(np.zeros(grid.shape, dtype=np.int16), occupied,
                            clearance_map(occupied, grid.resolution), grid=grid,
                            prior=prior)
        self._memory = self.DeclareAbstractState(AbstractValue.Make(initial))
        self.tracks_input = None
        if sensed and tracking is not None and tracking.enabled:
            self.tracks_input = self.DeclareAbstractInputPort("tracks",
                                                              AbstractValue.Make(Tracks()))
        if sensed:
            self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
            self.DeclareInitializationUnrestrictedUpdateEvent(self._update)
        self._timing = declare_step_timing(self)
        self.occupancy_output = self.DeclareAbstractOutputPort(
            "occupancy", lambda: AbstractValue.Make(
                OccupancyGrid(grid, initial.occupied, initial.clearance)),
            self._calc_occupancy, prerequisites_of_calc={self.abstract_state_ticket(self._memory)})

    @property
    def grid(self) -> GridSpec:
        """The grid the map starts on (a sensed map may grow from it: the
        ``occupancy`` output carries the current one)."""
        return self._grid

    def step_timing(self, context):
        """The :class:`fpm_drake.timing.StepTiming` of the map updates made so
        far in ``context`` (this system's context)."""
        return self._timing.Eval(context)

    def _update(self, context, state):
        scan = self.scan_input.Eval(context)  # the simulated sensor's, before the clock
        start = time.perf_counter()
        memory = context.get_abstract_state(self._memory).get_value()
        movers = None
        if self.tracks_input is not None:
            tracks = self.tracks_input.Eval(context)
            transient = tracks.transient(self._tracking)
            movers = (tracks.position[transient], tracks.radius[transient] + MOVER_MARGIN)
        grid, prior = memory.grid, memory.prior
        grown = self._grown(grid, scan)
        if grown is not None:
            # The old cells keep their evidence; the new ones are unknown. The
            # clearance is made anew below (a new cell's nearest occupied one
            # may be an old cell).
            grid, offset = grown
            if prior is not None:
                prior = embedded(prior, grid.shape, offset, False)
            memory = MapMemory(embedded(memory.evidence, grid.shape, offset, 0), None, None,
                               memory.version, grid, prior)
        evidence = update_evidence(memory.evidence, grid, scan.X_WR, scan.ranges,
                                   self._directions, self._max_range, movers)
        # The clearance (a distance transform of the whole grid) anew only when
        # a cell changed between free and occupied. The version counts every
        # update: the planner checks the path ahead after each (the robot has
        # moved on, a blocked cell may have come within reach).
        occupied = evidence > 0 if prior is None else prior | (evidence > 0)
        if memory.occupied is not None and np.array_equal(occupied, memory.occupied):
            occupied, clearance = memory.occupied, memory.clearance
        else:
            clearance = clearance_map(occupied, grid.resolution)
        new = MapMemory(evidence, occupied, clearance, memory.version + 1, grid, prior)
        state.get_mutable_abstract_state(self._memory).set_value(new)
        self._timing.Eval(context).record(context, start)
        return EventStatus.Succeeded()

    def _grown(self, grid: GridSpec, scan):
        """(the grown grid, the offset of the old cells in it), or None: the
        map does not grow here (class docstring)."""
        if self._growth is None:
            return None
        x, y = float(scan.X_WR[0]), float(scan.X_WR[1])
        rows, columns = grid.shape
        low_x, low_y = grid.origin
        high_x = low_x + (columns - 1) * grid.resolution
        high_y = low_y + (rows - 1) * grid.resolution
        sight = self._max_range + GROW_BEYOND_SIGHT
        if low_x <= x - sight and x + sight <= high_x and low_y <= y - sight \
                and y + sight <= high_y:
            return None  # nothing it can see comes near the edge
        # Where the valid beams end (a hit, or free space as far as the range).
        valid = valid_beams(scan.ranges)
        if not valid.any():
            return None
        reach = np.minimum(scan.ranges[valid], self._max_range)
        ends = robot_to_world(reach[:, None] * grid_unit_vectors(len(valid))[valid], scan.X_WR)
        (end_low_x, end_low_y), (end_high_x, end_high_y) = ends.min(axis=0), ends.max(axis=0)
        near = GROW_BEYOND_SIGHT
        if (end_low_x >= low_x + near and end_high_x <= high_x - near
                and end_low_y >= low_y + near and end_high_y <= high_y - near):
            return None
        grow = self._max_range + self._growth.map_margin
        return grid_covering(grid, (x - grow, y - grow), (x + grow, y + grow),
                             self._growth.max_cells)

    def _calc_occupancy(self, context, output):
        memory = context.get_abstract_state(self._memory).get_value()
        output.set_value(OccupancyGrid(memory.grid, memory.occupied, memory.clearance,
                                       memory.version))


@dataclass
class GuidanceMemory(SharedArrays):
    """The planner's abstract state.

    Attributes:
        path: the current path (its world points and their geometry), or None.
        headings: the path's :class:`fpm_drake.fpm.heading_plan.HeadingPlan`,
            made with it (None without a path or without a heading plan).
        next_plan: [s] when to replan next.
        map_version: the map version last seen (a new one triggers the
            blocked check).
        best_remaining: [m] the least remaining path length seen since the
            last progress; its time ``best_time``.
        penalties: (x, y, cost per metre, another robot was near) of the
            places where the robot was held, or that were found blocked twice.
        blocked_spots: (x, y) of the places where the path ahead was found
            blocked.
        news: [m] how much replans have added to the remaining path where
            the robot stood (what the map showed since; negative for shorter
            ways), beyond ±stuck_progress each; the progress reference moves
            with it.
        replans: how many plans were made.
    """

    path: Polyline | None = None
    headings: HeadingPlan | None = None
    next_plan: float = 0.0
    map_version: int = -1
    best_remaining: float = math.inf
    best_time: float = 0.0
    penalties: list = field(default_factory=list)
    blocked_spots: list = field(default_factory=list)
    replans: int = 0
    news: float = 0.0


class PathGuidance(LeafSystem):
    """A shortest path on the occupancy map and a carrot point on it.

    .. pydrake_system::

        name: PathGuidance
        input_ports:
        - occupancy
        - robot_state
        - goal
        - tracks
        output_ports:
        - carrot
        - status
        - planned_heading
        - admissible_headings

    At the control rate it replans (every ``replan_period``; at once when,
    after a map update, a cell of the next BLOCKED_CHECK_DISTANCE of the path
    has lost its clearance; and when the robot has not shortened its remaining
    path by ``stuck_progress`` within ``stuck_time``, after penalising the
    place where it is held — AGENT_PENALTY_FACTOR times as much with another
    robot near, when ``tracks`` (a :class:`fpm_drake.fpm.tracking.Tracks`)
    is given, and dropped again once that place, within ``sensing_range``, is
    seen without it) and moves the carrot: the point ``lookahead``
    along the path ahead of the robot, or the farthest point before it that
    the robot sees in a straight line with the passable clearance (the carrot
    does not cut a corner into a wall) — put at least the lookahead away
    along the same bearing, since the FPM slows down near its goal (eq. 12) —
    heading along the path; the goal
    itself (with its heading) when the rest of the path is shorter than the
    lookahead, and whenever there is no path (the FPM then heads for the goal
    alone). ``carrot`` is a :data:`fpm_drake.signals.GOAL` vector, held;
    ``status`` a :data:`fpm_drake.signals.GUIDANCE_STATUS`.

    With a ``capsule`` (one with a narrow side, rotation controlled, and
    ``guidance.heading_plan``), each plan comes with a heading plan
    (:func:`fpm_drake.fpm.heading_plan.plan_headings`, keeping
    ``safety_distance``), and ``planned_heading`` is the world heading its
    policy turns the robot to where the map constrains the heading ahead
    (:func:`fpm_drake.fpm.heading_plan.planned_heading`; up to the goal,
    whose heading the rotational FPM takes within ``goal_snap_radius``), NaN
    elsewhere; without, always NaN.
    ``admissible_headings`` has 1 for each of the HEADING_BINS heading bins
    (:func:`fpm_drake.fpm.heading_plan.heading_bin`) that the robot can turn
    to from its own and go on from, 0 for the others (all 1 where there is no
    planned heading).
    """

    def __init__(self, guidance, cost_model: CostModel, control_period: float, goal_W,
                 capsule=None, safety_distance: float = 0.0, tracks: bool = False,
                 sensing_range: float = math.inf):
        super().__init__()
        self._sensing_range = sensing_range
        self._params = guidance
        self._cost_model = cost_model
        self._capsule = capsule
        self._safety_distance = safety_distance
        self.occupancy_input = self.DeclareAbstractInputPort(
            "occupancy", AbstractValue.Make(OccupancyGrid(GridSpec((0.0, 0.0), 1.0, (1, 1)),
                                                          np.zeros((1, 1), bool),
                                                          np.full((1, 1), np.inf))))
        self.robot_state_input = self.DeclareVectorInputPort("robot_state", len(ROBOT_STATE))
        self.goal_input = self.DeclareVectorInputPort("goal", len(GOAL))
        self.tracks_input = None
        if tracks:
            self.tracks_input = self.DeclareAbstractInputPort("tracks",
                                                              AbstractValue.Make(Tracks()))
        self._memory = self.DeclareAbstractState(AbstractValue.Make(GuidanceMemory()))
        self._carrot = self.DeclareDiscreteState(np.asarray(goal_W, dtype=float))
        self._status = self.DeclareDiscreteState(make_vector(GuidanceStatus)[:])
        self._heading = self.DeclareDiscreteState(np.full(1, np.nan))
        self._admissible = self.DeclareDiscreteState(np.ones(HEADING_BINS))
        self.DeclarePeriodicUnrestrictedUpdateEvent(control_period, 0.0, self._update)
        self.DeclareInitializationUnrestrictedUpdateEvent(self._update)
        self.carrot_output = self.DeclareStateOutputPort("carrot", self._carrot)
        self.status_output = self.DeclareStateOutputPort("status", self._status)
        self.planned_heading_output = self.DeclareStateOutputPort("planned_heading",
                                                                  self._heading)
        self.admissible_headings_output = self.DeclareStateOutputPort("admissible_headings",
                                                                      self._admissible)
        self._timing = declare_step_timing(self)

    @property
    def heads(self) -> bool:
        """It plans headings (``planned_heading`` is not always NaN)."""
        return self._capsule is not None

    def step_timing(self, context):
        """The :class:`fpm_drake.timing.StepTiming` of the updates made so far
        in ``context`` (this system's context)."""
        return self._timing.Eval(context)

    def _cost(self, occupancy: OccupancyGrid, clearance: np.ndarray, penalties) -> np.ndarray:
        cost = traversal_cost(clearance, self._cost_model)
        xs, ys = occupancy.grid.centres()
        for x, y, penalty, _ in penalties:
            # Only the cells of the penalty's bounding box (and a cell more, for
            # rounding at its edge) are visited.
            reach = PENALTY_RADIUS + occupancy.grid.resolution
            j0, j1 = np.searchsorted(xs, [x - reach, x + reach])
            i0, i1 = np.searchsorted(ys, [y - reach, y + reach])
            near = np.hypot(xs[None, j0:j1] - x, ys[i0:i1, None] - y) < PENALTY_RADIUS
            cost[i0:i1, j0:j1] += np.where(near, penalty, 0.0)  # +inf stays +inf
        return cost

    def _update(self, context, state):
        start = time.perf_counter()
        t = context.get_time()
        p = self._params
        robot = RobotState(self.robot_state_input.Eval(context))
        goal = Goal(np.array(self.goal_input.Eval(context)))
        position = np.array([float(robot.x), float(robot.y)])
        occupancy = self.occupancy_input.Eval(context)
        old = context.get_abstract_state(self._memory).get_value()
        memory = copy.copy(old)  # (a held value is never changed in place)
        memory.penalties = list(old.penalties)
        clearance = occupancy.clearance
        map_changed = memory.map_version != occupancy.version
        memory.map_version = occupancy.version
        # Plan on the first step and every replan_period (a failed plan is
        # retried then, not at every step), and at once when blocked.
        replan = memory.replans == 0 or t >= memory.next_plan
        if memory.path is not None and not replan and map_changed:
            blocked = self._blocked(memory.path, clearance, occupancy.grid, position)
            if blocked is not None:
                replan = True
                # A place found blocked again (the map flickers at a passage
                # on the limit of what the map lets through): penalised, so
                # that the robot does not go back and forth between two ways.
                if any(math.dist(blocked, spot) < PENALTY_RADIUS
                       for spot in memory.blocked_spots):
                    memory.penalties.append((*blocked, PENALTY_COST, False))
                memory.blocked_spots = memory.blocked_spots + [blocked]
        point, penalised = None, False
        if memory.path is not None and not replan:
            point = self._carrot_on(memory.path, clearance, occupancy.grid, position)
            if point.remaining < memory.best_remaining - p.stuck_progress:
                memory.best_remaining, memory.best_time = point.remaining, t
            elif t - memory.best_time > p.stuck_time:
                # Held in place: penalise the narrowest place the path leads
                # through next (what the FPM would not take) and replan.
                agent = self._agents_within(context, position)
                memory.penalties.append((*self._narrowest_ahead(memory.path, clearance,
                                                                occupancy.grid, position),
                                         PENALTY_COST * (AGENT_PENALTY_FACTOR if agent else 1.0),
                                         agent))
                replan = penalised = True
        if any(agent for *_, agent in memory.penalties):
            # Places another robot held that the robot now sees free of it.
            kept = [penalty for penalty in memory.penalties
                    if not (penalty[3] and self._seen_free(context, position, penalty[:2]))]
            if len(kept) < len(memory.penalties):
                memory.penalties, replan = kept, True
        if replan:
            cost = self._cost(occupancy, clearance, memory.penalties)
            # How much of the old route was left from here.
            before = (None if old.path is None else
                      old.path.total_length - old.path.nearest(position)[1])
            path = plan_path(cost, occupancy.grid, position, (goal.x, goal.y))
            memory.path = None if path is None else Polyline.of(path.points)
            memory.headings = None
            if memory.path is not None and self._capsule is not None:
                memory.headings = plan_headings(memory.path, clearance, occupancy.grid,
                                                self._capsule, self._safety_distance)
            memory.next_plan = t + p.replan_period
            memory.replans += 1
            point = None
            if memory.path is not None:
                point = self._carrot_on(memory.path, clearance, occupancy.grid, position)
                if penalised or memory.replans == 1:  # a new route: progress anew
                    memory.best_remaining, memory.best_time = point.remaining, t
                elif before is not None and abs(point.remaining - before) > p.stuck_progress:
                    # The route got longer or shorter where the robot stands
                    # (the map showed more of a wall whose end it was heading
                    # for, or opened a shorter way): news, neither progress nor
                    # a lack of it. The reference moves with it, so that a map
                    # flickering between the two neither holds off the
                    # penalty of a robot held in place nor counts as progress.
                    news = point.remaining - before
                    memory.best_remaining += news
                    memory.news += news
        remaining = math.inf if point is None else point.remaining
        target = np.array([goal.x, goal.y, goal.theta], dtype=float)
        heading, admissible = math.nan, ALL_ADMISSIBLE
        if point is not None and remaining > 0.0 and memory.headings is not None:
            advice = planned_heading(memory.headings, memory.path.total_length - remaining,
                                     float(robot.theta), p.lookahead)
            if advice is not None:
                heading, admissible = advice.heading, advice.admissible
        if point is not None and remaining > p.lookahead:
            # Along the same bearing at least the lookahead away: the FPM slows
            # down within ε of its goal (eq. 12), which is right only for the
            # real goal.
            offset = point.point - position
            reach = float(np.hypot(*offset))
            stretched = position + offset * max(1.0, p.lookahead / max(reach, 1e-9))
            target = np.array([stretched[0], stretched[1], point.heading])
        state.get_mutable_abstract_state(self._memory).set_value(memory)
        state.get_mutable_discrete_state(self._carrot).SetFromVector(target)
        state.get_mutable_discrete_state(self._heading).SetFromVector([heading])
        state.get_mutable_discrete_state(self._admissible).SetFromVector(admissible)
        state.get_mutable_discrete_state(self._status).SetFromVector(make_vector(
            GuidanceStatus, has_path=float(memory.path is not None),
            remaining=remaining if math.isfinite(remaining) else -1.0,
            replans=float(memory.replans), penalties=float(len(memory.penalties)),
            news=memory.news)[:])
        self._timing.Eval(context).record(context, start)
        return EventStatus.Succeeded()

    def _agents_within(self, context, place) -> bool:
        """Another robot (an agent track) is within AGENT_REACH of ``place``."""
        if self.tracks_input is None:
            return False
        tracks = self.tracks_input.Eval(context)
        if not len(tracks):
            return False
        offset = tracks.position[tracks.agent] - np.asarray(place, dtype=float)
        return bool((np.hypot(offset[:, 0], offset[:, 1]) < AGENT_REACH).any())

    def _seen_free(self, context, position, place) -> bool:
        """``place`` lies within the sensing range and no other robot is near it."""
        return (math.dist(position, place) < self._sensing_range
                and not self._agents_within(context, place))

    def _carrot_on(self, path, clearance, grid: GridSpec, position):
        return carrot(path, position, self._params.lookahead, clearance, grid,
                      self._cost_model.sight_clearance)

    @staticmethod
    def _ahead(path, grid: GridSpec, position):
        """(rows, columns, points) of the path's next BLOCKED_CHECK_DISTANCE
        beyond where the robot stands."""
        k, _ = path.nearest(position)
        ahead = path.points[k + 1:]
        if len(ahead) == 0:
            ahead = path.points[-1:]
        steps = np.hypot(*np.diff(np.vstack([position, ahead]), axis=0).T)
        ahead = ahead[np.cumsum(steps) <= BLOCKED_CHECK_DISTANCE] if len(ahead) > 1 else ahead
        rows, columns, inside = grid.cells(ahead)
        return rows[inside], columns[inside], ahead[inside]

    def _narrowest_ahead(self, path, clearance, grid: GridSpec, position) -> tuple:
        """(x, y) of the least-clearance point of the path just ahead."""
        rows, columns, points = self._ahead(path, grid, position)
        if len(points) == 0:
            return float(path.points[-1][0]), float(path.points[-1][1])
        k = int(np.argmin(clearance[rows, columns]))
        return float(points[k][0]), float(points[k][1])

    def _blocked(self, path, clearance, grid: GridSpec, position):
        """The first point of the next BLOCKED_CHECK_DISTANCE of the path that
        lies where the map's clearance is below the passable minimum, as (x,
        y), or None."""
        rows, columns, points = self._ahead(path, grid, position)
        blocked = np.flatnonzero(clearance[rows, columns] < self._cost_model.min_clearance)
        return None if len(blocked) == 0 else (float(points[blocked[0]][0]),
                                               float(points[blocked[0]][1]))


KNOWN_EXTENT_PAD = 1.0
"""[m] a known map covers the static obstacles with this much room round them."""


def known_grid(grid: GridSpec, scene, params) -> GridSpec:
    """``grid`` (start, goal and waypoints with the margin) grown by whole cells
    to cover the static obstacles of ``scene`` too, with KNOWN_EXTENT_PAD round
    them, where that keeps at most ``params.max_cells`` cells (a larger world
    keeps ``grid``, at the resolution asked for)."""
    extent = scene.extent()
    if not len(extent):
        return grid
    grown = grid_covering(grid, extent[0] - KNOWN_EXTENT_PAD, extent[1] + KNOWN_EXTENT_PAD,
                          params.max_cells)
    return grid if grown is None else grown[0]


def known_map(scene, grid: GridSpec) -> np.ndarray:
    """The occupied cells of a scene's static obstacles (``guidance.mode: known``)."""
    return rasterize(scene, grid)
