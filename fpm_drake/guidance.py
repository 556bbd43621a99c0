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

import math
import time
from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from fpm_drake.fpm.commands import GuidanceStatus, as_vector
from fpm_drake.fpm.directions import direction_grid, grid_unit_vectors
from fpm_drake.fpm.guidance_step import (
    GuidanceConfig,
    GuidanceMemory,
    GuidanceObservation,
    OccupancyGrid,
    guidance_step,
)
from fpm_drake.fpm.heading_plan import HEADING_BINS
from fpm_drake.fpm.planar_scene import robot_to_world, valid_beams
from fpm_drake.fpm.planner import (
    CostModel,
    GridSpec,
    clearance_map,
    embedded,
    grid_around,
    grid_covering,
    rasterize,
    update_evidence,
)
from fpm_drake.fpm.tracking import Tracks
from fpm_drake.fpm.values import SharedArrays
from fpm_drake.sensors import declare_scan_input
from fpm_drake.signals import GOAL, ROBOT_STATE
from fpm_drake.timing import declare_step_timing

MOVER_MARGIN = 0.3
"""[m] scan hits within a moving track's radius plus this are the mover's."""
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
        - tracks (optional)
        output_ports:
        - occupancy

    With ``sensed`` the map starts empty (unknown is free) and takes in a
    range scan every ``period``
    (:func:`fpm_drake.fpm.planner.update_evidence`); otherwise it is the fixed
    ``prior`` (the scenario's static obstacles). With ``tracks`` (moving
    obstacles tracked, when ``tracking.enabled``), hits on a track not known
    to stand still (moving, or just come into range) mark nothing, and
    neither do the scan's hits on another robot (``hit_movable``) from the
    first scan that sees it, before the tracker has a track of it: another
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
        if self.tracks_input is not None and self.tracks_input.HasValue(context):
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
                                   self._directions, self._max_range, movers,
                                   scan.hit_movable if self.tracks_input is not None else None)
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


class PathGuidance(LeafSystem):
    """The replan policy (:func:`fpm_drake.fpm.guidance_step.guidance_step`)
    at the control rate: a shortest path on the occupancy map and a carrot
    point on it.

    .. pydrake_system::

        name: PathGuidance
        input_ports:
        - occupancy
        - robot_state
        - goal
        - tracks (optional)
        output_ports:
        - carrot
        - status
        - planned_heading
        - admissible_headings
        - planned_clearance

    The planner's :class:`~fpm_drake.fpm.guidance_step.GuidanceMemory` is an
    abstract state, the outputs are held discrete states (sample and hold).
    ``carrot`` is a :data:`fpm_drake.signals.GOAL` vector (the FPM's goal),
    ``status`` a :data:`fpm_drake.signals.GUIDANCE_STATUS`; with a
    ``capsule`` (a heading plan) ``planned_heading`` is the world heading
    where the map constrains it ahead, else NaN, and ``admissible_headings``
    has 1 for each of the HEADING_BINS bins the robot can turn to and go on
    from; ``planned_clearance`` is the least map clearance [m] of a pose
    path's footprint from the robot up to the carrot (NaN: no pose path),
    what the controller's notches keep where it is less than d_s.
    ``tracks`` (a :class:`fpm_drake.fpm.tracking.Tracks`) exists with
    ``tracking`` (the tracker's parameters) enabled: another robot near a
    place where the robot is held weighs that place's penalty, and while a
    mover is within ``sensing_range`` the carrot is not held for a turn.
    """

    def __init__(self, guidance, cost_model: CostModel, control_period: float, goal_W,
                 capsule=None, safety_distance: float = 0.0, tracking=None,
                 sensing_range: float = math.inf):
        super().__init__()
        tracks = tracking is not None and tracking.enabled
        self._config = GuidanceConfig(guidance, cost_model, capsule, safety_distance,
                                      sensing_range, tracking if tracks else None)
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
        self._status = self.DeclareDiscreteState(as_vector(GuidanceStatus()))
        self._heading = self.DeclareDiscreteState(np.full(1, np.nan))
        self._admissible = self.DeclareDiscreteState(np.ones(HEADING_BINS))
        self._clearance = self.DeclareDiscreteState(np.full(1, np.nan))
        self.DeclarePeriodicUnrestrictedUpdateEvent(control_period, 0.0, self._update)
        self.DeclareInitializationUnrestrictedUpdateEvent(self._update)
        self.carrot_output = self.DeclareStateOutputPort("carrot", self._carrot)
        self.status_output = self.DeclareStateOutputPort("status", self._status)
        self.planned_heading_output = self.DeclareStateOutputPort("planned_heading",
                                                                  self._heading)
        self.admissible_headings_output = self.DeclareStateOutputPort("admissible_headings",
                                                                      self._admissible)
        self.planned_clearance_output = self.DeclareStateOutputPort("planned_clearance",
                                                                    self._clearance)
        self._timing = declare_step_timing(self)

    @property
    def heads(self) -> bool:
        """It plans headings (``planned_heading`` is not always NaN)."""
        return self._config.capsule is not None

    def step_timing(self, context):
        """The :class:`fpm_drake.timing.StepTiming` of the updates made so far
        in ``context`` (this system's context)."""
        return self._timing.Eval(context)

    def guidance_observation(self, context) -> GuidanceObservation:
        """The step's :class:`~fpm_drake.fpm.guidance_step.GuidanceObservation`."""
        tracks = self.tracks_input
        return GuidanceObservation(
            time=context.get_time(), robot_state=self.robot_state_input.Eval(context),
            goal=self.goal_input.Eval(context), occupancy=self.occupancy_input.Eval(context),
            tracks=tracks.Eval(context) if tracks is not None and tracks.HasValue(context)
            else None)

    def _update(self, context, state):
        observation = self.guidance_observation(context)
        memory = context.get_abstract_state(self._memory).get_value()
        start = time.perf_counter()
        memory, output = guidance_step(self._config, memory, observation)
        self._timing.Eval(context).record(context, start)
        state.get_mutable_abstract_state(self._memory).set_value(memory)
        state.get_mutable_discrete_state(self._carrot).SetFromVector(output.carrot)
        state.get_mutable_discrete_state(self._heading).SetFromVector([output.planned_heading])
        state.get_mutable_discrete_state(self._admissible).SetFromVector(
            output.admissible_headings)
        state.get_mutable_discrete_state(self._clearance).SetFromVector(
            [output.planned_clearance])
        state.get_mutable_discrete_state(self._status).SetFromVector(output.status)
        return EventStatus.Succeeded()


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
