"""The path guidance's replan policy (ours) as a pure function.

:func:`guidance_step` is what :class:`fpm_drake.guidance.PathGuidance` does at
each control step, over plain data: from the planner's memory
(:class:`GuidanceMemory`) and what it observes (:class:`GuidanceObservation`:
the map, the robot, the goal, the tracked movers), the memory after the step
and its outputs (:class:`GuidanceOutput`). It replans every
``replan_period``; at once when, after a map update, a cell of the next
BLOCKED_CHECK_DISTANCE of the path has lost its clearance (a place found
blocked twice is penalised); and when the robot has not shortened its
remaining path by ``stuck_progress`` within ``stuck_time``, after penalising
the place where it is held — AGENT_PENALTY_FACTOR times as much with another
robot near, a penalty dropped again once that place, within the sensing
range, is seen without it. The carrot is the point ``lookahead`` along the
path (:func:`fpm_drake.fpm.planner.carrot`), put at least the lookahead away
along its bearing, heading along the path; the goal itself when the rest of
the path is shorter, or when there is no path.

With a capsule and ``planner: se2`` the plan is a path of poses
(:func:`fpm_drake.fpm.se2.plan_pose_path`) for the capsule keeping d_s, and
the guidance follows it: the carrot's heading is the path's there, and where
the path constrains the heading within the lookahead the planned heading is
the path's at the robot's place, its admissible bins those the path admits
at every pose from the robot's up to the carrot (passage alignment keeps its
own target only where it admits it: it cannot hold the robot short of a turn
the plan placed ahead). The carrot goes no further than the first pose where
the plan's heading binds — the robot's own heading is not admissible there
and the path's is more than TURN_TOLERANCE off it — (there it carries the
path's heading and is not stretched): the robot moves on as fast as it
turns, and turns where the plan placed the turn, but is not held where its
heading would pass. While a mover (not another robot) is in sight, the
controller leaves the heading to the reactive laws and the carrot is held
for no turn, only where the path turns back. Angles are wrapped oddly, so
that a mirrored world gives the mirrored carrot and headings. A penalised
place the pose path leads through is avoided by the 2-D plan (and its
heading plan) when that finds a way round it; and with no pose path the 2-D
plan is followed. With ``planner: grid`` each plan is a 2-D path and, with a
capsule, a heading plan (:func:`fpm_drake.fpm.heading_plan.plan_headings`);
the step outputs its planned heading and admissible heading bins.
"""

from __future__ import annotations

import copy
import functools
import math
from dataclasses import dataclass, field

import numpy as np

from fpm_drake.fpm.backend import kernel
from fpm_drake.fpm.capsule import Capsule
from fpm_drake.fpm.commands import Goal, GuidanceStatus, RobotState, as_vector
from fpm_drake.fpm.heading_plan import HEADING_BINS, HeadingPlan, plan_headings, planned_heading
from fpm_drake.fpm.parameters import GuidanceParams, TrackingParams
from fpm_drake.fpm.planner import (
    CostModel,
    GridSpec,
    Polyline,
    carrot,
    plan_path,
    traversal_cost,
)
from fpm_drake.fpm.se2 import (
    Footprint,
    PosePath,
    footprint_for,
    plan_pose_path,
    pose_clearance,
)
from fpm_drake.fpm.tracking import Tracks, movers_in_sight
from fpm_drake.fpm.values import SharedArrays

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
BLOCKED_CHECK_DISTANCE = 3.0
"""[m] the stretch of the path ahead that is checked against the map."""
ALL_ADMISSIBLE = np.ones(HEADING_BINS)
ALL_ADMISSIBLE.setflags(write=False)
TURN_TOLERANCE = math.radians(10.0)
"""[rad] the carrot stops at the first pose of the pose path where the robot's
heading is not admissible and the path's is further than this off it (the
heading plan's own tolerance, two of its bins)."""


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
class GuidanceMemory(SharedArrays):
    """The planner's abstract state.

    Attributes:
        path: the current path (its world points and their geometry), or None.
        headings: the path's :class:`fpm_drake.fpm.heading_plan.HeadingPlan`,
            made with it (None without a path or without a heading plan).
        poses: the :class:`fpm_drake.fpm.se2.PosePath` that ``path`` holds the
            positions of (None for a 2-D path).
        pose_progress: [m] the path length of the robot's place on ``poses``
            (searched for near the last one: a path that goes out to turn and
            comes back passes the same place twice).
        next_plan: [s] when to replan next.
        map_version: the map version last seen (a new one triggers the
            blocked check).
        best_remaining: [m] the least remaining path length seen since the
            last progress; its time ``best_time``.
        penalties: (x, y, cost per metre, another robot was near, radius
            [m]) of the places where the robot was held, or that were found
            blocked twice.
        blocked_spots: (x, y) of the places where the path ahead was found
            blocked.
        news: [m] how much replans have added to the remaining path where
            the robot stood (what the map showed since; negative for shorter
            ways), beyond ±stuck_progress each; the progress reference moves
            with it.
        replans: how many plans were made.
        planned_from: the robot's pose (x, y, θ) at the last plan (None
            before the first).
    """

    path: Polyline | None = None
    headings: HeadingPlan | None = None
    poses: PosePath | None = None
    pose_progress: float = 0.0
    next_plan: float = 0.0
    map_version: int = -1
    best_remaining: float = math.inf
    best_time: float = 0.0
    penalties: list = field(default_factory=list)
    blocked_spots: list = field(default_factory=list)
    replans: int = 0
    news: float = 0.0
    planned_from: tuple | None = None

@dataclass(frozen=True)
class GuidanceConfig:
    """What the guidance plans with.

    Attributes:
        guidance: the scenario's guidance parameters (lookahead, replan
            period, stuck time and progress).
        cost_model: the map's traversal cost and passable clearance.
        capsule: the robot's capsule for the heading plan, or None (no
            heading plan).
        safety_distance: [m] what the heading plan keeps.
        sensing_range: [m] within it a penalised place is seen free, and a
            mover is in sight.
        tracking: the tracker's parameters (what moves), or None (no
            tracks).
    """

    guidance: GuidanceParams
    cost_model: CostModel
    capsule: Capsule | None = None
    safety_distance: float = 0.0
    sensing_range: float = math.inf
    tracking: TrackingParams | None = None


@dataclass(frozen=True)
class GuidanceObservation:
    """What the guidance observes at one step: ``time`` [s], the robot's
    :class:`~fpm_drake.fpm.commands.RobotState` vector, the goal (a
    :class:`~fpm_drake.fpm.commands.Goal` vector), the occupancy map and the
    tracked movers (None without tracking)."""

    time: float
    robot_state: np.ndarray
    goal: np.ndarray
    occupancy: OccupancyGrid
    tracks: Tracks | None = None


@dataclass(frozen=True)
class GuidanceOutput:
    """What the guidance outputs: the carrot (a goal pose for the FPM), its
    status (:class:`~fpm_drake.fpm.commands.GuidanceStatus` vector), the
    planned heading [rad] (NaN: none), per heading bin whether the robot
    can turn to it and go on (1) or not (0), and the least map clearance
    [m] of the pose path's footprint from the robot's place up to the
    carrot (NaN: no pose path)."""

    carrot: np.ndarray
    status: np.ndarray
    planned_heading: float
    admissible_headings: np.ndarray
    planned_clearance: float = math.nan


def guidance_step(config: GuidanceConfig, old: GuidanceMemory, observation: GuidanceObservation
                  ) -> tuple[GuidanceMemory, GuidanceOutput]:
    """One guidance step (module docstring): the memory after it and what it
    outputs (``old`` is not changed)."""
    t = observation.time
    p = config.guidance
    tracks = observation.tracks
    robot = RobotState(*observation.robot_state)
    goal = Goal(*observation.goal)
    position = np.array([float(robot.x), float(robot.y)])
    occupancy = observation.occupancy
    memory = copy.copy(old)  # (a held value is never changed in place)
    memory.penalties = list(old.penalties)
    clearance = occupancy.clearance
    map_changed = memory.map_version != occupancy.version
    memory.map_version = occupancy.version
    # Plan on the first step and every replan_period (a failed plan is
    # retried then, not at every step), and at once when blocked.
    replan = memory.replans == 0 or t >= memory.next_plan
    # Only a periodic replan may keep the pose path it had.
    periodic = replan and memory.replans > 0
    if memory.path is not None and not replan and map_changed:
        blocked = _blocked(config, memory.path, clearance, occupancy.grid, position)
        if blocked is not None:
            replan = True
            # A place found blocked again (the map flickers at a passage
            # on the limit of what the map lets through): penalised, so
            # that the robot does not go back and forth between two ways.
            if any(math.dist(blocked, spot) < PENALTY_RADIUS
                   for spot in memory.blocked_spots):
                memory.penalties.append((*blocked, PENALTY_COST, False, PENALTY_RADIUS))
            memory.blocked_spots = memory.blocked_spots + [blocked]
        elif memory.poses is not None:
            # The path's centre line is open, but the map shows the pose
            # path's footprint losing the clearance it was planned with (a
            # wall seen only now, where the first plan on a map of unknown
            # cells turns the body): replan at once.
            replan = poses_blocked(memory.poses, memory.path, clearance, occupancy.grid,
                                   memory.pose_progress,
                                   _footprint(config.capsule, occupancy.grid.resolution))
    point, penalised = None, False
    if memory.path is not None and not replan:
        point = _carrot_on(config, memory.path, clearance, occupancy.grid, position)
        if point.remaining < memory.best_remaining - p.stuck_progress:
            memory.best_remaining, memory.best_time = point.remaining, t
        elif t - memory.best_time > p.stuck_time:
            # Held in place: penalise the narrowest place the path leads
            # through next (what the FPM would not take) and replan.
            memory.penalties.append(_held_penalty(config, memory.path, clearance,
                                                  occupancy.grid, position, tracks))
            replan = penalised = True
            periodic = False
    if any(penalty[3] for penalty in memory.penalties):
        # Places another robot held that the robot now sees free of it.
        kept = [penalty for penalty in memory.penalties
                if not (penalty[3] and _seen_free(config, tracks, position, penalty[:2]))]
        if len(kept) < len(memory.penalties):
            memory.penalties, replan, periodic = kept, True, False
    if replan:
        cost = _cost(config, occupancy, clearance, memory.penalties)
        # How much of the old route was left from here.
        before = (None if old.path is None else
                  old.path.total_length - old.path.nearest(position)[1])
        # (Not with another robot in sight: a meeting changes the way.)
        kept_poses = (old.poses if periodic and not (tracks is not None and tracks.agent.any())
                      and _moved_since_plan(config, old, robot, occupancy.grid.resolution)
                      else None)
        memory.poses = None
        if config.capsule is not None and p.planner == "se2":
            memory.poses = _pose_plan(config, occupancy, clearance, robot, goal,
                                      memory.penalties, cost)
        if (kept_poses is not None and memory.poses is not None
                and memory.poses.arc_length[-1]
                > old.path.total_length - old.pose_progress - p.stuck_progress):
            # A periodic replan that finds no way shorter by what counts as
            # progress keeps the pose path the robot follows: from a pose in
            # the middle of a turn the search may place the turn the other
            # way round, and the robot would turn back and forth. (A robot
            # that has not moved since the last plan takes the new one.)
            memory.poses = kept_poses
            memory.path, memory.headings = old.path, old.headings
            memory.pose_progress = old.pose_progress
        elif memory.poses is not None:
            memory.path = Polyline.of(memory.poses.p_WR)
            memory.headings = None
            memory.pose_progress = 0.0
        else:
            path = plan_path(cost, occupancy.grid, position, (goal.x, goal.y))
            memory.path = None if path is None else Polyline.of(path.points)
            memory.headings = None
            if memory.path is not None and config.capsule is not None:
                memory.headings = plan_headings(memory.path, clearance, occupancy.grid,
                                                config.capsule, config.safety_distance)
        memory.next_plan = t + p.replan_period
        memory.replans += 1
        memory.planned_from = (float(robot.x), float(robot.y), float(robot.theta))
        point = None
        if memory.path is not None:
            point = _carrot_on(config, memory.path, clearance, occupancy.grid, position)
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
    heading, admissible, kept = math.nan, ALL_ADMISSIBLE, math.nan
    if point is not None and memory.poses is not None:
        follow = follow_poses(memory.poses, memory.path, position, float(robot.theta),
                              p.lookahead, occupancy.grid.resolution, memory.pose_progress)
        memory.pose_progress = follow.progress
        heading, admissible, kept = follow.heading, follow.admissible, follow.clearance
        remaining = memory.path.total_length - follow.progress
        s_carrot, held = follow.carrot, follow.held
        if held and tracks is not None and config.tracking is not None and movers_in_sight(
                tracks, observation.robot_state, config.tracking, config.sensing_range,
                robots=False):
            # A mover in sight (not another robot): the controller leaves the
            # plan's heading to the reactive laws (fpm.step), so the carrot
            # is not held for a turn it will not make.
            _, _, s_carrot, held = _lookahead_carrot(memory.path, follow.progress,
                                                     p.lookahead, occupancy.grid.resolution)
        there = memory.path.point_at(s_carrot)
        if held:
            # Held before a turn or where the path turns back: the carrot
            # there (the pose path keeps the footprint's clearance up to
            # it), with the heading to turn to, not stretched: the robot
            # stops there unless it has turned.
            target = np.array([*there, heading if math.isfinite(heading)
                               else _heading_at(memory.poses, memory.path, s_carrot)])
        elif remaining > p.lookahead:
            offset = np.asarray(there) - position
            reach = float(np.hypot(*offset))
            stretched = position + offset * max(1.0, p.lookahead / max(reach, 1e-9))
            # The path's heading where follow_poses put the carrot (released
            # from a turn hold: the heading the plan turns to next).
            target = np.array([stretched[0], stretched[1],
                               _heading_at(memory.poses, memory.path, follow.carrot)])
    elif point is not None and remaining > 0.0 and memory.headings is not None:
        advice = planned_heading(memory.headings, memory.path.total_length - remaining,
                                 float(robot.theta), p.lookahead)
        if advice is not None:
            heading, admissible = advice.heading, advice.admissible
    if point is not None and memory.poses is None and remaining > p.lookahead:
        # Along the same bearing at least the lookahead away: the FPM slows
        # down within ε of its goal (eq. 12), which is right only for the
        # real goal.
        offset = point.point - position
        reach = float(np.hypot(*offset))
        stretched = position + offset * max(1.0, p.lookahead / max(reach, 1e-9))
        target = np.array([stretched[0], stretched[1], point.heading])
    status = as_vector(GuidanceStatus(
        has_path=float(memory.path is not None),
        remaining=remaining if math.isfinite(remaining) else -1.0,
        replans=float(memory.replans), penalties=float(len(memory.penalties)),
        news=memory.news))
    return memory, GuidanceOutput(carrot=target, status=status, planned_heading=heading,
                                  admissible_headings=admissible, planned_clearance=kept)



def _lookahead_carrot(path: Polyline, s_here: float, lookahead: float, resolution: float
                      ) -> tuple[int, int, float, bool]:
    """(i, end, path length, held): the index of the robot's pose at path
    length ``s_here`` (the last one up to half a cell beyond), the end of
    the poses within ``lookahead`` of it, and the carrot before any hold for
    a turn: the lookahead on, or held where the path turns back before that
    (a move out to turn, and back: the robot goes there first)."""
    along = path.along
    i = max(0, int(np.searchsorted(along, s_here + 0.5 * resolution, side="right")) - 1)
    end = max(int(np.searchsorted(along, s_here + lookahead, side="right")), i + 1)
    s_carrot, held = min(s_here + lookahead, path.total_length), False
    backs = _turn_backs(path, i, end - 1)
    if len(backs):
        cusp = float(along[backs[0]])
        if cusp < s_carrot:
            s_carrot, held = cusp, True
    return i, end, s_carrot, held


def _moved_since_plan(config: GuidanceConfig, memory: GuidanceMemory, robot: RobotState,
                      resolution: float) -> bool:
    """The robot has moved a map cell (``resolution`` [m]) since the last
    plan: its position, or the capsule's farthest point in the turn."""
    if memory.planned_from is None or config.capsule is None:
        return False
    x, y, theta = memory.planned_from
    turned = abs(math.remainder(float(robot.theta) - theta, 2.0 * math.pi))
    moved = math.hypot(float(robot.x) - x, float(robot.y) - y) + config.capsule.reach * turned
    return moved >= resolution


def _cost(config: GuidanceConfig, occupancy: OccupancyGrid, clearance: np.ndarray,
          penalties) -> np.ndarray:
    cost = traversal_cost(clearance, config.cost_model)
    xs, ys = occupancy.grid.centres()
    for x, y, penalty, _, radius in penalties:
        # Only the cells of the penalty's bounding box (and a cell more, for
        # rounding at its edge) are visited.
        reach = radius + occupancy.grid.resolution
        j0, j1 = np.searchsorted(xs, [x - reach, x + reach])
        i0, i1 = np.searchsorted(ys, [y - reach, y + reach])
        near = np.hypot(xs[None, j0:j1] - x, ys[i0:i1, None] - y) < radius
        cost[i0:i1, j0:j1] += np.where(near, penalty, 0.0)  # +inf stays +inf
    return cost



def _agents_within(tracks, place) -> bool:
    """Another robot (an agent track) is within AGENT_REACH of ``place``."""
    if tracks is None or not len(tracks):
        return False
    offset = tracks.position[tracks.agent] - np.asarray(place, dtype=float)
    return bool((np.hypot(offset[:, 0], offset[:, 1]) < AGENT_REACH).any())


def _seen_free(config: GuidanceConfig, tracks, position, place) -> bool:
    """``place`` lies within the sensing range and no other robot is near it."""
    return (math.dist(position, place) < config.sensing_range
            and not _agents_within(tracks, place))


def _carrot_on(config: GuidanceConfig, path, clearance, grid: GridSpec, position,
               lookahead: float | None = None):
    return carrot(path, position, config.guidance.lookahead if lookahead is None else lookahead,
                  clearance, grid, config.cost_model.sight_clearance)


def _pose_plan(config: GuidanceConfig, occupancy: OccupancyGrid, clearance: np.ndarray,
               robot: RobotState, goal: Goal, penalties, cost: np.ndarray) -> PosePath | None:
    """The pose path from the robot's pose to the goal's, or None: none found,
    or it leads through a penalised place that the 2-D plan on ``cost`` (the
    penalties in it) finds a way round."""
    poses = plan_pose_path(clearance, occupancy.grid,
                           (float(robot.x), float(robot.y), float(robot.theta)),
                           (float(goal.x), float(goal.y), float(goal.theta)),
                           config.capsule, config.safety_distance)
    if poses is None or not penalties:
        return poses
    cell = occupancy.grid.resolution
    through = [(x, y, radius, agent) for x, y, _, agent, radius in penalties
               if _passes(poses.p_WR, (x, y), radius, agent, cell)]
    if not through:
        return poses
    detour = plan_path(cost, occupancy.grid, (float(robot.x), float(robot.y)), (goal.x, goal.y))
    if detour is None or any(_passes(detour.points, (x, y), radius, agent, cell)
                             for x, y, radius, agent in through):
        return poses
    return None


def _passes(points: np.ndarray, place, radius: float, leaving: bool = False,
            tolerance: float = 0.0) -> bool:
    """Some of ``points`` lies within ``radius`` of ``place``; with
    ``leaving`` (a penalty round another robot, which the robot held by it
    stands inside and leaves on any way) only a way that comes nearer the
    other robot than it starts, by more than ``tolerance`` [m], or comes
    back into the disc once out of it passes: a way on past the other robot
    does not leave it."""
    offset = np.asarray(points, dtype=float)[:, :2] - np.asarray(place, dtype=float)
    distance = np.hypot(offset[:, 0], offset[:, 1])
    inside = distance < radius
    if not leaving:
        return bool(inside.any())
    outside = np.flatnonzero(~inside)
    leading = distance[:outside[0]] if len(outside) else distance
    if len(leading) and leading.min() < leading[0] - tolerance:
        return True
    return bool(len(outside) and inside[outside[0]:].any())


def _held_penalty(config: GuidanceConfig, path, clearance, grid: GridSpec, position,
                  tracks) -> tuple:
    """The penalty for a robot held in place: at the narrowest place the path
    leads through next (what the FPM would not take), PENALTY_RADIUS round;
    with another robot within AGENT_REACH, AGENT_PENALTY_FACTOR times as
    costly and at the nearest such robot, round it as far as the robot's
    body needs to pass it (its radius, the capsule's and d_s): in a corridor
    too narrow for both, the way it holds is closed, not a spot beside it."""
    place = _narrowest_ahead(path, clearance, grid, position)
    if not _agents_within(tracks, position):
        return (*place, PENALTY_COST, False, PENALTY_RADIUS)
    agents = np.flatnonzero(tracks.agent)
    gaps = np.hypot(*(tracks.position[agents] - np.asarray(position, dtype=float)).T)
    k = agents[int(np.argmin(gaps))]
    radius = PENALTY_RADIUS
    if config.capsule is not None:
        radius = max(radius, float(tracks.radius[k]) + config.capsule.radius
                     + config.safety_distance)
    return (float(tracks.position[k][0]), float(tracks.position[k][1]),
            PENALTY_COST * AGENT_PENALTY_FACTOR, True, radius)


@dataclass(frozen=True)
class PoseFollowing:
    """What following a pose path gives at the robot's place: its path
    length ``progress`` [m], the planned heading [rad, world] (NaN: the path
    leaves the heading free over the lookahead), the admissible bins of
    :data:`HEADING_BINS` there, the carrot's path length [m] and whether it
    is ``held`` short of the lookahead (before a turn, or where the path
    turns back), and the least map clearance [m] of the path's poses from
    the robot's up to the carrot."""

    progress: float
    heading: float
    admissible: np.ndarray
    carrot: float
    held: bool
    clearance: float = math.nan


def _progress(path: Polyline, position, previous: float, lookahead: float,
              resolution: float) -> float:
    """The path length of the path point nearest ``position`` among the
    segments from a cell before ``previous`` to ``lookahead`` beyond it."""
    along = path.along
    if len(path.segment) == 0:
        return 0.0
    k0 = max(0, int(np.searchsorted(along, previous - resolution, side="left")) - 1)
    k1 = max(k0 + 1, min(len(path.segment), int(np.searchsorted(along, previous + lookahead,
                                                                  side="right"))))
    # A path that goes out to turn and comes back passes its own earlier
    # places: the search ends where it turns back more than a cell ahead
    # (a robot that has come there searches on).
    backs = _turn_backs(path, k0, k1)
    backs = backs[along[backs] > previous + resolution]
    if len(backs):
        k1 = max(k0 + 1, int(backs[0]))
    a, d = path.start[k0:k1], path.segment[k0:k1]
    safe = path.safe[k0:k1]
    t = np.clip(((position[0] - a[:, 0]) * d[:, 0] + (position[1] - a[:, 1]) * d[:, 1])
                / (safe * safe), 0.0, 1.0)
    gap = np.hypot(a[:, 0] + t * d[:, 0] - position[0], a[:, 1] + t * d[:, 1] - position[1])
    k = int(np.argmin(gap))
    return float(along[k0 + k] + t[k] * path.length[k0 + k])


@kernel
def follow_poses(poses: PosePath, path: Polyline, position, theta: float, lookahead: float,
                 resolution: float, previous: float) -> PoseFollowing:
    """The robot's progress, planned heading, admissible bins and carrot on
    ``poses`` at ``position`` with heading ``theta`` (module docstring).

    The robot's pose is the last one up to half a cell beyond its path
    length (a turn in place where it stands counts as here). The carrot is
    held at the first pose ahead where the plan's heading binds: the robot's
    own heading (every pose-path bin within a bin of it) is not admissible
    there and the path's heading is more than TURN_TOLERANCE off it. Angles
    are wrapped oddly (:func:`_odd_wrap`): a mirrored pose path gives the
    mirrored output."""
    s_here = _progress(path, position, previous, lookahead, resolution)
    n = len(poses.X_WR)
    along = path.along
    i, end, s_carrot, held = _lookahead_carrot(path, s_here, lookahead, resolution)
    if not poses.constrained[i:end].any():
        return PoseFollowing(s_here, math.nan, ALL_ADMISSIBLE, s_carrot, held,
                             _least_clearance(poses, along, i, s_carrot))
    heading = _odd_wrap(float(poses.X_WR[min(i + 1, n - 1), 2]))
    ahead = np.arange(i + 1, end)
    off = np.abs(_odd_wrap(poses.X_WR[ahead, 2] - theta))
    own = _own_bins(poses, theta)
    # A heading binds where it fits but leads nowhere too: facing the wrong
    # way along a corridor too narrow to turn in fits at every pose of it.
    binds = poses.constrained[ahead] & ~poses.leads_on[ahead][:, own].all(axis=1)
    turn = np.flatnonzero(binds & (off > TURN_TOLERANCE))
    table = poses.admissible
    if len(turn) and float(along[ahead[turn[0]]]) < s_carrot:
        s_carrot, held = float(along[ahead[turn[0]]]), True
        # Held for a turn: only the headings that lead on are admitted, so
        # that passage alignment cannot take the robot on the wrong way.
        table = poses.leads_on & poses.admissible
    # A heading is admissible if the plan admits it from here up to the
    # carrot: passage alignment keeps its own target only where it would not
    # stop the robot short of the turn the plan placed ahead.
    last = max(i + 1, int(np.searchsorted(along, s_carrot, side="right")))
    return PoseFollowing(s_here, heading, _admissible_bins(table, slice(i, min(last, n))),
                         s_carrot, held, _least_clearance(poses, along, i, s_carrot))


def _least_clearance(poses: PosePath, along: np.ndarray, first: int, s_carrot: float) -> float:
    """[m] the least map clearance of ``poses`` from the first pose at the
    path length of index ``first`` (the robot's place: a turn in place
    there counts) up to path length ``s_carrot``; a snapped start's own
    pose, which keeps less than the path, is left out."""
    first = int(np.searchsorted(along, along[first], side="left"))
    first = max(first, 1) if poses.start_snapped else first
    last = max(first + 1, int(np.searchsorted(along, s_carrot, side="right")))
    stretch = poses.clearance[first:min(last, len(poses.clearance))]
    return float(stretch.min()) if len(stretch) else math.nan


def _turn_backs(path: Polyline, start: int, stop: int) -> np.ndarray:
    """The segments of ``path`` among ``start`` … ``stop − 1`` that go back
    from the move before them (the path turns back where each begins),
    in order; segments of no length are passed over."""
    if stop - start < 2:
        return np.zeros(0, dtype=np.int64)
    moving = start + np.flatnonzero(path.length[start:stop] > 1e-9)
    if len(moving) < 2:
        return np.zeros(0, dtype=np.int64)
    moves = path.segment[moving]
    back = np.einsum("ij,ij->i", moves[:-1], moves[1:]) < 0.0
    return moving[1:][back]


def _own_bins(poses: PosePath, theta: float) -> np.ndarray:
    """The bins of the pose path within one bin of heading ``theta`` (two or
    three of them: a mirrored heading gets the mirrored bins)."""
    step = 2.0 * math.pi / len(poses.bin_headings)
    return np.flatnonzero(np.abs(_odd_wrap(poses.bin_headings - theta)) <= step * (1.0 + 1e-9))


def _odd_wrap(angle):
    """``angle`` (rad, scalar or array) wrapped to [−π, π], exactly odd: the
    mirror of an angle wraps to the negated result (unlike
    :func:`~fpm_drake.fpm.directions.wrap_angle`, which maps −π to π)."""
    if isinstance(angle, float):
        return math.remainder(angle, 2.0 * math.pi)
    angle = np.asarray(angle, dtype=float)
    return angle - (2.0 * math.pi) * np.rint(angle / (2.0 * math.pi))


def _admissible_bins(table: np.ndarray, stretch: slice) -> np.ndarray:
    """The bins of :data:`HEADING_BINS` admissible at every pose of
    ``stretch`` by ``table`` (n, K): each as its nearest bin of the pose
    path's (no two are as near: 5° and 7.5° bins)."""
    bins = table.shape[1]
    centres = np.arange(HEADING_BINS) * (2.0 * math.pi / HEADING_BINS)
    nearest = np.rint(centres * bins / (2.0 * math.pi)).astype(np.int64) % bins
    return table[stretch][:, nearest].all(axis=0).astype(float)


def _heading_at(poses: PosePath, path: Polyline, s_value: float) -> float:
    """[rad] the path's heading at path length ``s_value``: the last pose
    there (after a turn in place there)."""
    k = max(0, int(np.searchsorted(path.along, s_value, side="right")) - 1)
    return _odd_wrap(float(poses.X_WR[k, 2]))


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


def _narrowest_ahead(path, clearance, grid: GridSpec, position) -> tuple:
    """(x, y) of the least-clearance point of the path just ahead."""
    rows, columns, points = _ahead(path, grid, position)
    if len(points) == 0:
        return float(path.points[-1][0]), float(path.points[-1][1])
    k = int(np.argmin(clearance[rows, columns]))
    return float(points[k][0]), float(points[k][1])


@kernel
def poses_blocked(poses: PosePath, path: Polyline, clearance: np.ndarray, grid: GridSpec,
                  progress: float, footprint: Footprint) -> bool:
    """Some pose of the next BLOCKED_CHECK_DISTANCE of the pose path beyond
    the robot's place (path length ``progress``) that kept the path's
    clearance when it was planned has lost more than half a cell of it on
    the map ``clearance`` and keeps less than the path now (the clearance of
    ``footprint``, :func:`fpm_drake.fpm.se2.validity.pose_clearance`)."""
    along = path.along
    # From the first pose at the robot's place (a turn in place there too).
    first = max(0, int(np.searchsorted(along, progress, side="right")) - 1)
    first = int(np.searchsorted(along, along[first], side="left"))
    last = int(np.searchsorted(along, progress + BLOCKED_CHECK_DISTANCE, side="right"))
    ahead = np.arange(first, min(max(last, first + 1), len(poses.X_WR)))
    planned = poses.clearance[ahead]
    kept = poses.kept_clearance
    ahead, planned = ahead[planned >= kept], planned[planned >= kept]
    if not len(ahead):
        return False
    now = pose_clearance(clearance, grid, poses.X_WR[ahead], footprint)
    slack = 0.5 * grid.resolution
    return bool(((now < kept - slack) & (now < planned - slack)).any())


@functools.lru_cache(maxsize=16)
def _capsule_footprint(radius: float, left: float, right: float, resolution: float):
    return footprint_for(Capsule(radius, left, right), resolution)


def _footprint(capsule: Capsule, resolution: float):
    """The pose planner's :class:`~fpm_drake.fpm.se2.Footprint` of ``capsule``
    at ``resolution`` (made once per capsule and grid)."""
    return _capsule_footprint(capsule.radius, capsule.left, capsule.right, resolution)


def _blocked(config: GuidanceConfig, path, clearance, grid: GridSpec, position):
    """The first point of the next BLOCKED_CHECK_DISTANCE of the path that
    lies where the map's clearance is below the passable minimum, as (x,
    y), or None."""
    return first_blocked(path, clearance, grid, position, config.cost_model.min_clearance)


@kernel
def first_blocked(path: Polyline, clearance: np.ndarray, grid: GridSpec, position,
                  min_clearance: float) -> tuple[float, float] | None:
    """The first point of ``path`` after the one nearest ``position``, within
    BLOCKED_CHECK_DISTANCE of it along the path, whose cell of ``clearance``
    (the map's, on ``grid``) is below ``min_clearance``, as (x, y), or None."""
    rows, columns, points = _ahead(path, grid, position)
    blocked = np.flatnonzero(clearance[rows, columns] < min_clearance)
    return None if len(blocked) == 0 else (float(points[blocked[0]][0]),
                                           float(points[blocked[0]][1]))
