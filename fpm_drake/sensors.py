"""Sensing systems. Every one reads SceneGraph's ``query_object`` input port —
never the plant's state of other bodies — and evaluates it afresh in each
callback (the only memory is the frame an injected "frozen sensor" fault
keeps repeating, held in the context's state).

- :class:`RangeSensor`: a planar scan of N beams from the robot centre.
- :class:`ObstacleDetector`: circles (cylinders, spheres) within the range and
  scan points (anything else) in the robot frame.
- :class:`ClearanceMonitor`: the minimum signed distance between the robot's
  collision geometry and everything else — the ground truth for "no collision".

Drake has no ray-cast query, so the scan is computed exactly in numpy
(:mod:`fpm_drake.fpm.planar_scene`) from the poses the query object reports and
the shapes the inspector knows; anchored geometry is converted once.
"""

from __future__ import annotations

import math
import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Box, Cylinder, HalfSpace, QueryObject, Role, Sphere
from pydrake.systems.framework import EventStatus, LeafSystem

from fpm_drake.fpm.directions import direction_grid
from fpm_drake.fpm.planar_scene import (
    DetectedObstacles,
    PlanarScene,
    RangeScan,
    detect_obstacles,
    range_scan,
)
from fpm_drake.fpm.tracking import Tracks, detections_in_world, update_tracks
from fpm_drake.fpm.validation import ParameterError, require_range
from fpm_drake.timing import declare_step_timing

UPRIGHT_TOLERANCE = 1e-6
"""|1 − z_G·z_W| below which a cylinder counts as upright (a circle in the plane)."""


def planar_pose(X_WF) -> np.ndarray:
    """(x, y, yaw) of a RigidTransform (the yaw of its x axis in the floor plane)."""
    X = X_WF.GetAsMatrix34()
    return np.array([X[0, 3], X[1, 3], math.atan2(X[1, 0], X[0, 0])])


def _planar_primitive(shape, X_WG):
    """('circle', [x, y, r], z_range) or ('box', [x, y, yaw, hx, hy], z_range).

    Upright cylinders and spheres become circles; upright boxes rectangles;
    tilted shapes the rectangle bounding their floor projection (conservative).
    Returns None for a HalfSpace (a floor is not an obstacle in the plane).
    """
    R = X_WG.rotation().matrix()
    p = X_WG.translation()
    if isinstance(shape, HalfSpace):
        return None
    if isinstance(shape, Sphere):
        r = shape.radius()
        return "circle", [p[0], p[1], r], (p[2] - r, p[2] + r)
    if isinstance(shape, Cylinder):
        r, half_length = shape.radius(), 0.5 * shape.length()
        if abs(1.0 - abs(R[2, 2])) < UPRIGHT_TOLERANCE:
            return "circle", [p[0], p[1], r], (p[2] - half_length, p[2] + half_length)
        half = np.array([r, r, half_length])
    elif isinstance(shape, Box):
        half = 0.5 * np.asarray(shape.size())
        if abs(1.0 - abs(R[2, 2])) < UPRIGHT_TOLERANCE:
            yaw = math.atan2(R[1, 0], R[0, 0])
            return "box", [p[0], p[1], yaw, half[0], half[1]], (p[2] - half[2], p[2] + half[2])
    else:
        raise ParameterError(
            f"sensing supports Box, Cylinder and Sphere obstacles; got {type(shape).__name__} "
            "(give it a proximity role only if it can be sensed, or approximate it)")
    # Tilted box or cylinder: the world-axis-aligned bounds of its hull.
    extent = np.abs(R) @ half
    return "box", [p[0], p[1], 0.0, extent[0], extent[1]], (p[2] - extent[2], p[2] + extent[2])


class SceneReader:
    """Builds the :class:`PlanarScene` a robot senses from a query object.

    Constructed once the world is complete (plant finalized, every obstacle
    registered). Anchored geometry is converted here, once; geometry on moving
    frames (moving obstacles, other robots) is re-posed on every :meth:`read`.
    Only geometry with a proximity role that reaches into the robot's height
    band is sensed; the robot's own geometry is excluded.
    """

    def __init__(self, inspector, own_geometry_ids, height_band):
        own = set(own_geometry_ids)
        self._band = height_band
        world = inspector.world_frame_id()
        anchored = []
        self._dynamic = []
        for geometry_id in inspector.GetAllGeometryIds(Role.kProximity):
            if geometry_id in own:
                continue
            shape = inspector.GetShape(geometry_id)
            if inspector.GetFrameId(geometry_id) == world:
                primitive = _planar_primitive(shape, inspector.GetPoseInFrame(geometry_id))
                if primitive is not None and self._in_band(primitive[2]):
                    anchored.append(primitive)
            elif not isinstance(shape, HalfSpace):
                _planar_primitive(shape, inspector.GetPoseInFrame(geometry_id))  # validates
                self._dynamic.append((geometry_id, shape))
        self._anchored = PlanarScene(
            circles=[p[1] for p in anchored if p[0] == "circle"],
            boxes=[p[1] for p in anchored if p[0] == "box"])

    def _in_band(self, z_range) -> bool:
        return z_range[1] >= self._band[0] and z_range[0] <= self._band[1]

    def read(self, query_object) -> PlanarScene:
        if not self._dynamic:
            return self._anchored
        circles, boxes = [], []
        for geometry_id, shape in self._dynamic:
            kind, row, z_range = _planar_primitive(shape, query_object.GetPoseInWorld(geometry_id))
            if self._in_band(z_range):
                (circles if kind == "circle" else boxes).append(row)
        moving = PlanarScene(circles, boxes, np.ones(len(boxes), dtype=bool))
        return PlanarScene.concatenate([self._anchored, moving])


FROZEN_PERIOD = 1e9
"""[s] the period of the freeze event: it fires once, at ``freeze_at``."""


def declare_freeze(system, freeze_at: float, unset_value, compute):
    """For an injected "frozen sensor" fault: an abstract state that an event at
    ``freeze_at`` fills with ``compute(context)``; from then on the output is
    that value (:func:`frozen_value`). Returns the state index."""
    index = system.DeclareAbstractState(AbstractValue.Make(unset_value))

    def freeze(context, state):
        state.get_mutable_abstract_state(index).set_value(compute(context))

    system.DeclarePeriodicUnrestrictedUpdateEvent(FROZEN_PERIOD, freeze_at, freeze)
    return index


def frozen_value(system, context):
    """The value captured by the freeze event, or None before it."""
    if system._frozen is None:
        return None
    value = context.get_abstract_state(system._frozen).get_value()
    return value if value.stamp > -math.inf else None


def _query_object_port(system):
    return system.DeclareAbstractInputPort("query_object", AbstractValue.Make(QueryObject()))


def declare_scan_input(system, num_beams: int):
    """Declares ``system``'s abstract input ``range_scan`` (a RangeScan of
    ``num_beams``) and returns it."""
    return system.DeclareAbstractInputPort("range_scan",
                                           AbstractValue.Make(RangeScan.empty(num_beams)))


def declare_obstacles_input(system):
    """Declares ``system``'s abstract input ``obstacles`` (DetectedObstacles)
    and returns it."""
    return system.DeclareAbstractInputPort("obstacles",
                                           AbstractValue.Make(DetectedObstacles.empty()))


class RangeSensor(LeafSystem):
    """A planar scan of N beams from the robot centre, capped at ``max_range``.

    .. pydrake_system::

        name: RangeSensor
        input_ports:
        - query_object
        output_ports:
        - range_scan
        - ranges

    Beam k points along the robot-frame grid direction ψ_k of
    :func:`fpm_drake.fpm.directions.direction_grid`, so the scan is the range
    profile d(ψ) of eqs. (16)–(17). Optional seeded Gaussian noise (σ
    ``noise_std``, on the beams that return something: one that returns
    nothing reads the maximum range exactly) and drop-outs (probability
    ``dropout_probability``; a dropped beam reads NaN: no valid return) are
    drawn from a generator seeded by (seed, time in µs), so a scan depends
    only on the seed and the time.
    Each scan carries its time (``stamp``). Injected faults: from
    ``freeze_at`` on, the frame taken then is repeated (with its old stamp,
    kept in the context's state); from ``blackout_at`` on, every beam reads
    NaN.

    Input: ``query_object``. Outputs: ``ranges`` (N) and ``range_scan`` (a
    :class:`fpm_drake.fpm.planar_scene.RangeScan`, which also flags the beams that
    hit a non-circle).
    """

    def __init__(self, reader: SceneReader, robot_frame_id, num_beams: int, max_range: float,
                 noise_std: float = 0.0, dropout_probability: float = 0.0, seed: int = 0,
                 freeze_at: float = -1.0, blackout_at: float = -1.0):
        super().__init__()
        self._freeze_at = freeze_at
        self._blackout_at = blackout_at
        require_range("sensors.range_noise_std", noise_std, low=0.0)
        require_range("sensors.dropout_probability", dropout_probability, low=0.0, high=1.0)
        self._reader = reader
        self._frame_id = robot_frame_id
        self._directions = direction_grid(num_beams)
        self._max_range = max_range
        self._noise_std = noise_std
        self._dropout = dropout_probability
        self._seed = int(seed)
        self.query_object_input = _query_object_port(self)
        self.scan_output = self.DeclareAbstractOutputPort(
            "range_scan", lambda: AbstractValue.Make(RangeScan.empty(num_beams)),
            self._calc_scan)
        self.ranges_output = self.DeclareVectorOutputPort("ranges", num_beams, self._calc_ranges)
        self._frozen = None
        if freeze_at >= 0.0:
            # The frame taken at freeze_at, kept in the context's state.
            self._frozen = declare_freeze(self, freeze_at, RangeScan(
                np.zeros(num_beams), np.zeros(num_beams, bool), stamp=-math.inf), self._scan)

    @property
    def reader(self) -> SceneReader:
        return self._reader

    def robot_pose(self, query_object) -> np.ndarray:
        return planar_pose(query_object.GetPoseInWorld(self._frame_id))

    def _calc_scan(self, context, output):
        frozen = frozen_value(self, context)
        output.set_value(frozen if frozen is not None else self._scan(context))

    def _scan(self, context) -> RangeScan:
        t = context.get_time()
        query_object = self.query_object_input.Eval(context)
        scan = range_scan(self._reader.read(query_object), self.robot_pose(query_object),
                          self._directions, self._max_range)
        scan.stamp = t
        if 0.0 <= self._blackout_at <= t:
            scan = RangeScan(np.full(len(self._directions), np.nan),
                             np.zeros(len(self._directions), dtype=bool), scan.X_WR, t)
        if self._noise_std > 0.0 or self._dropout > 0.0:
            rng = np.random.default_rng([self._seed, int(round(context.get_time() * 1e6))])
            ranges = scan.ranges
            if self._noise_std > 0.0:
                # Noise on the returns; a beam that returned nothing reads the
                # maximum range exactly (no return, not a noisy echo).
                noisy = np.clip(ranges + rng.normal(0.0, self._noise_std, ranges.shape), 0.0,
                                self._max_range)
                ranges = np.where(ranges < self._max_range, noisy, ranges)
            if self._dropout > 0.0:
                ranges = np.where(rng.random(ranges.shape) < self._dropout, np.nan, ranges)
            valid = np.isfinite(ranges)
            scan = RangeScan(ranges, scan.hit_box & valid, scan.X_WR, t,
                             scan.hit_movable & valid)
        return scan

    def _calc_ranges(self, context, output):
        output.SetFromVector(self.scan_output.Eval(context).ranges)


class ObstacleDetector(LeafSystem):
    """Obstacles within the sensing range, in the robot frame.

    .. pydrake_system::

        name: ObstacleDetector
        input_ports:
        - query_object
        - range_scan
        output_ports:
        - obstacles

    Cylinders and spheres become circles (centre, radius) when their centre is
    within ``sensing_range`` (eq. 8); every other shape (walls, boxes, another
    robot) reaches the translational PMF as the range scan's hit points, radius
    0 (docs/design.md §6.2).

    The detection carries the scan's stamp; a blind scan (no valid beam)
    detects nothing; with an injected freeze (``freeze_at``) the detection made
    then is repeated, like the scan.

    Inputs: ``query_object``, ``range_scan``. Output: ``obstacles`` (a
    :class:`fpm_drake.fpm.planar_scene.DetectedObstacles`).
    """

    def __init__(self, reader: SceneReader, robot_frame_id, num_beams: int,
                 sensing_range: float, freeze_at: float = -1.0):
        super().__init__()
        self._reader = reader
        self._frame_id = robot_frame_id
        self._directions = direction_grid(num_beams)
        self._sensing_range = sensing_range
        self.query_object_input = _query_object_port(self)
        self.scan_input = declare_scan_input(self, num_beams)
        self.obstacles_output = self.DeclareAbstractOutputPort(
            "obstacles", lambda: AbstractValue.Make(DetectedObstacles.empty()),
            self._calc_obstacles)
        self._frozen = None
        if freeze_at >= 0.0:
            self._frozen = declare_freeze(self, freeze_at, DetectedObstacles(
                np.zeros((0, 2)), np.zeros(0), 0, stamp=-math.inf), self._detect)

    def _calc_obstacles(self, context, output):
        frozen = frozen_value(self, context)
        output.set_value(frozen if frozen is not None else self._detect(context))

    def _detect(self, context) -> DetectedObstacles:
        scan = self.scan_input.Eval(context)  # also gives the pose and time it was taken
        if scan.valid_fraction == 0.0:  # blind: nothing is detected
            return DetectedObstacles(np.zeros((0, 2)), np.zeros(0), 0, scan.stamp)
        scene = self._reader.read(self.query_object_input.Eval(context))
        return detect_obstacles(scene, scan.X_WR, self._sensing_range, scan, self._directions)


class ClearanceMonitor(LeafSystem):
    """Minimum signed distance [m] between the robot's collision geometry and
    every other proximity geometry (Drake's signed-distance queries).

    .. pydrake_system::

        name: ClearanceMonitor
        input_ports:
        - query_object
        output_ports:
        - clearance
        - closest

    ≤ 0 means contact. Distances beyond ``max_distance`` are reported as
    ``max_distance`` (the query prunes farther pairs, which keeps it cheap).
    Pairs excluded from contact by a collision filter (the robot and the
    moving obstacles, which the plant cannot touch) are queried one by one,
    so they still count.

    Input: ``query_object``. Outputs: ``clearance`` (1); ``closest`` (3:
    the clearance and the unit vector, world frame, from the robot toward the
    nearest geometry — the contact normal when in contact).
    """

    def __init__(self, robot_geometry_ids, filtered_geometry_ids=(), max_distance: float = 1.0):
        super().__init__()
        self._robot = set(robot_geometry_ids)
        self._pairs = [(a, b) for a in robot_geometry_ids for b in filtered_geometry_ids]
        self._max_distance = max_distance
        self.query_object_input = _query_object_port(self)
        self.clearance_output = self.DeclareVectorOutputPort("clearance", 1,
                                                             self._calc_clearance)
        self.closest_output = self.DeclareVectorOutputPort("closest", 3, self._calc_closest)

    def _pairs_with_robot(self, query_object):
        for pair in query_object.ComputeSignedDistancePairwiseClosestPoints(self._max_distance):
            if (pair.id_A in self._robot) != (pair.id_B in self._robot):
                yield pair
        for id_A, id_B in self._pairs:
            yield query_object.ComputeSignedDistancePairClosestPoints(id_A, id_B)

    def clearance(self, query_object) -> float:
        return min((pair.distance for pair in self._pairs_with_robot(query_object)),
                   default=self._max_distance)

    def closest(self, query_object) -> np.ndarray:
        """[clearance, u_x, u_y]: u points from the robot toward the nearest geometry."""
        best, direction = self._max_distance, np.zeros(2)
        for pair in self._pairs_with_robot(query_object):
            if pair.distance < best:
                # nhat_BA_W points from B toward A.
                n = np.asarray(pair.nhat_BA_W)[:2]
                best, direction = pair.distance, (-n if pair.id_A in self._robot else n)
        norm = float(np.hypot(*direction))
        return np.array([min(best, self._max_distance), *(direction / norm if norm > 0 else
                                                            direction)])

    def _calc_clearance(self, context, output):
        output.SetAtIndex(0, min(self.clearance(self.query_object_input.Eval(context)),
                                 self._max_distance))

    def _calc_closest(self, context, output):
        output.SetFromVector(self.closest(self.query_object_input.Eval(context)))


class ObstacleTracker(LeafSystem):
    """Tracks of the obstacles the robot detects (:mod:`fpm_drake.fpm.tracking`).

    .. pydrake_system::

        name: ObstacleTracker
        input_ports:
        - obstacles
        - range_scan
        output_ports:
        - tracks

    At the control rate the detections — circles, and whole small objects
    among the scan's other hits (another robot) — are associated with the
    tracks, whose positions and velocities an alpha-beta filter estimates
    (:func:`fpm_drake.fpm.tracking.update_tracks`); a track coasts through a
    short occlusion and is forgotten after ``forget_after``. A frame that is
    not new (a frozen sensor) or that sees too little (fewer valid beams than
    ``min_valid_fraction``: a blackout) changes nothing: the robot, blind, has
    no news of what it tracked, not news that it went. ``tracks`` is a
    :class:`fpm_drake.fpm.tracking.Tracks` (world frame), held. Nothing here
    reads a velocity from the simulator.
    """

    def __init__(self, params, num_beams: int, max_range: float, period: float,
                 min_valid_fraction: float = 0.0):
        super().__init__()
        self._params = params
        self._max_range = max_range
        self._min_valid_fraction = min_valid_fraction
        self._directions = direction_grid(num_beams)
        self.obstacles_input = declare_obstacles_input(self)
        self.scan_input = declare_scan_input(self, num_beams)
        self._tracks = self.DeclareAbstractState(AbstractValue.Make(Tracks()))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        self.DeclareInitializationUnrestrictedUpdateEvent(self._update)
        self.tracks_output = self.DeclareStateOutputPort("tracks", self._tracks)
        self._timing = declare_step_timing(self)

    def step_timing(self, context):
        """The :class:`fpm_drake.timing.StepTiming` of the updates made so far
        in ``context`` (this system's context); the sensors' outputs it reads
        are evaluated before each update's clock starts."""
        return self._timing.Eval(context)

    def _update(self, context, state):
        scan = self.scan_input.Eval(context)
        obstacles = self.obstacles_input.Eval(context)
        start = time.perf_counter()
        tracks = context.get_abstract_state(self._tracks).get_value()
        if scan.stamp <= tracks.stamp or scan.valid_fraction < self._min_valid_fraction:
            self._timing.Eval(context).record(context, start)
            return EventStatus.DidNothing()  # no new frame (frozen), or blind
        centres, radii, agent = detections_in_world(
            obstacles, scan, self._directions, self._max_range, self._params)
        state.get_mutable_abstract_state(self._tracks).set_value(
            update_tracks(tracks, centres, radii, scan.stamp, self._params, agent))
        self._timing.Eval(context).record(context, start)
        return EventStatus.Succeeded()
