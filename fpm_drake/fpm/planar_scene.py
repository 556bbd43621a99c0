"""A planar (2-D) cut of the world: circles and oriented rectangles, and exact
vectorised ray casting against them.

This is the sensing geometry in one place. The Drake sensors
(:mod:`fpm_drake.sensors`) build a :class:`PlanarScene` from SceneGraph's query
object every time they are evaluated; ``fpm-drake decide`` builds one from a
scenario file. Both then call :func:`range_scan` and :func:`detect_obstacles`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from fpm_drake.fpm.backend import kernel
from fpm_drake.fpm.directions import (
    MIN_DIRECTIONS,
    direction_grid,
    grid_cos_sin,
    grid_unit_vectors,
)


def _empty(columns: int) -> np.ndarray:
    return np.zeros((0, columns))


@dataclass
class PlanarScene:
    """Obstacles cut by the sensing plane, in the world frame W.

    Attributes:
        circles: (n, 3) rows ``[x, y, radius]`` [m] (cylinders, spheres).
        boxes: (m, 5) rows ``[x, y, yaw, half_length_x, half_length_y]``
            ([m], yaw in rad): rectangles such as boxes, walls, other robots.
        movable_boxes: (m,) True for a rectangle on a moving frame (another
            robot): what a scan's object detector would label movable.
    """

    circles: np.ndarray = field(default_factory=lambda: _empty(3))
    boxes: np.ndarray = field(default_factory=lambda: _empty(5))
    movable_boxes: np.ndarray | None = None

    def __post_init__(self):
        self.circles = np.asarray(self.circles, dtype=float).reshape(-1, 3)
        self.boxes = np.asarray(self.boxes, dtype=float).reshape(-1, 5)
        self.movable_boxes = (np.zeros(len(self.boxes), dtype=bool) if self.movable_boxes is None
                              else np.asarray(self.movable_boxes, dtype=bool).reshape(-1))

    def extent(self) -> np.ndarray:
        """(2, 2) rows: the least and the largest (x, y) [m] of every obstacle's
        outline; (0, 2) for an empty scene."""
        c, b = self.circles, self.boxes
        cos, sin = np.abs(np.cos(b[:, 2])), np.abs(np.sin(b[:, 2]))
        centres = np.concatenate([c[:, :2], b[:, :2]])
        if len(centres) == 0:
            return _empty(2)
        reach = np.concatenate([np.column_stack([c[:, 2], c[:, 2]]),
                                np.column_stack([cos * b[:, 3] + sin * b[:, 4],
                                                 sin * b[:, 3] + cos * b[:, 4]])])
        return np.array([(centres - reach).min(axis=0), (centres + reach).max(axis=0)])

    @staticmethod
    def concatenate(scenes) -> PlanarScene:
        scenes = list(scenes)
        return PlanarScene(
            np.concatenate([s.circles for s in scenes] + [_empty(3)]),
            np.concatenate([s.boxes for s in scenes] + [_empty(5)]),
            np.concatenate([s.movable_boxes for s in scenes] + [np.zeros(0, dtype=bool)]),
        )


def valid_beams(ranges) -> np.ndarray:
    """True where a beam has a valid reading: not NaN and not negative (so −inf
    is invalid, while +inf — nothing within range — is valid)."""
    return np.asarray(ranges, dtype=float) >= 0.0  # False for NaN


def ray_circle_distances(origin, directions_W, circles) -> np.ndarray:
    """Distance along each ray to each circle, (n, N) [m]; inf for a miss.

    0 where the origin is inside (or on) the circle.
    """
    directions_W = np.asarray(directions_W, dtype=float)
    return _ray_circles(np.asarray(origin, dtype=float), np.cos(directions_W),
                        np.sin(directions_W), np.asarray(circles, dtype=float).reshape(-1, 3))


def _ray_circles(origin, u_x, u_y, circles) -> np.ndarray:
    c_x = circles[:, 0] - origin[0]
    c_y = circles[:, 1] - origin[1]
    b = c_x[:, None] * u_x + c_y[:, None] * u_y  # the centre projected on each ray
    c = c_x * c_x + c_y * c_y - circles[:, 2] ** 2  # > 0: the origin is outside
    disc = b * b - c[:, None]
    t = b - np.sqrt(np.maximum(disc, 0.0))
    distance = np.where((disc >= 0.0) & (t >= 0.0), t, np.inf)
    if np.any(c <= 0.0):
        distance[c <= 0.0] = 0.0
    return distance


WINDOWED_CIRCLES = 20
"""From this many circles in range, :func:`range_scan` casts each circle only
against the beams it can hit (:func:`_ray_circles_windowed`); below, against
all beams at once (fewer, larger numpy calls win)."""


def _beam_window_pairs(bearing_W, low, high, theta: float, num_beams: int,
                       every_beam=None) -> tuple[np.ndarray, np.ndarray]:
    """(owner, beam): one pair for each shape and each beam of the direction
    grid turned by ``theta`` within its window — the world bearings
    ``bearing_W + low … bearing_W + high`` [rad] and a beam more either side,
    at most all N; all N where ``every_beam``."""
    step = 2.0 * math.pi / num_beams
    # Grid beam k points at −π + k·step in the robot frame (direction_grid).
    # θ reduced as the beams are turned, by its cos and sin (math.remainder by
    # the float 2π drifts off the true angle for a |θ| of 1e12 and more).
    heading = math.atan2(math.sin(theta), math.cos(theta))
    centre = (bearing_W - heading + math.pi) / step
    first = np.floor(centre + low / step - 1.0).astype(np.int64)
    count = np.minimum(np.ceil(centre + high / step + 1.0).astype(np.int64) - first + 1,
                       num_beams)
    if every_beam is not None:
        first, count = np.where(every_beam, 0, first), np.where(every_beam, num_beams, count)
    owner = np.repeat(np.arange(len(first)), count)
    beam = (first[owner] + np.arange(int(count.sum()))
            - np.repeat(np.cumsum(count) - count, count)) % num_beams
    return owner, beam


def _ray_circles_windowed(origin, theta: float, u_x, u_y, circles) -> np.ndarray:
    """The nearest circle along each beam of the direction grid turned by
    ``theta`` — world-frame beam directions ``u_x``, ``u_y`` (N,) — [m], inf
    for a miss: each circle is cast only against the beams within its angular
    half-width asin(r/d) (and a beam more either side), so the cost grows
    with the beams the circles cover, not with circles × beams. Bit for bit
    :func:`_ray_circles`'s nearest distances (``tests/test_planar_scene.py``)."""
    num_beams = len(u_x)
    ranges = np.full(num_beams, np.inf)
    if len(circles) == 0:
        return ranges
    c_x = circles[:, 0] - origin[0]
    c_y = circles[:, 1] - origin[1]
    c = c_x * c_x + c_y * c_y - circles[:, 2] ** 2  # > 0: the origin is outside
    if np.any(c <= 0.0):
        return np.zeros(num_beams)  # the origin in (or on) a circle
    half = np.arcsin(np.minimum(circles[:, 2] / np.sqrt(c_x * c_x + c_y * c_y), 1.0))
    owner, beam = _beam_window_pairs(np.arctan2(c_y, c_x), -half, half, theta, num_beams)
    b = c_x[owner] * u_x[beam] + c_y[owner] * u_y[beam]  # the centre projected on the beam
    disc = b * b - c[owner]
    t = b - np.sqrt(np.maximum(disc, 0.0))
    hit = (disc >= 0.0) & (t >= 0.0)
    np.minimum.at(ranges, beam[hit], t[hit])
    return ranges


def ray_box_distances(origin, directions_W, boxes) -> np.ndarray:
    """Distance along each ray to each oriented rectangle (slab method), (m, N).

    inf for a miss, 0 where the origin is inside the rectangle.
    """
    directions_W = np.asarray(directions_W, dtype=float)
    return _ray_boxes(np.asarray(origin, dtype=float), np.cos(directions_W),
                      np.sin(directions_W), np.asarray(boxes, dtype=float).reshape(-1, 5))


def _ray_boxes(origin, u_x, u_y, boxes) -> np.ndarray:
    c, s = np.cos(boxes[:, 2]), np.sin(boxes[:, 2])
    d_x = origin[0] - boxes[:, 0]
    d_y = origin[1] - boxes[:, 1]
    # The origin and the ray directions in each box frame B.
    o_x = (c * d_x + s * d_y)[:, None]
    o_y = (c * d_y - s * d_x)[:, None]
    b_x = c[:, None] * u_x + s[:, None] * u_y
    b_y = c[:, None] * u_y - s[:, None] * u_x
    return _slab_distance(o_x, o_y, b_x, b_y, boxes[:, 3, None], boxes[:, 4, None])


def _slab_distance(o_x, o_y, b_x, b_y, h_x, h_y):
    """Distance along rays from ``(o_x, o_y)`` in direction ``(b_x, b_y)`` to
    the rectangles |x| ≤ h_x, |y| ≤ h_y of their frames (slab method,
    broadcast): inf for a miss, 0 from inside."""
    with np.errstate(divide="ignore", invalid="ignore"):
        inv_x, inv_y = 1.0 / b_x, 1.0 / b_y
        tx1, tx2 = (-h_x - o_x) * inv_x, (h_x - o_x) * inv_x
        ty1, ty2 = (-h_y - o_y) * inv_y, (h_y - o_y) * inv_y
    # A ray parallel to a slab: inside it for all t (±inf) or never (nan→miss).
    t_near = np.maximum(np.fmin(tx1, tx2), np.fmin(ty1, ty2))
    t_far = np.minimum(np.fmax(tx1, tx2), np.fmax(ty1, ty2))
    inside = (np.abs(o_x) <= h_x) & (np.abs(o_y) <= h_y)
    hit = (t_near <= t_far) & (t_far >= 0.0)
    return np.where(inside, 0.0, np.where(hit, np.maximum(t_near, 0.0), np.inf))


WINDOWED_BOXES = 20
"""From this many rectangles in range, :func:`range_scan` casts each one only
against the beams it can hit (:func:`_ray_boxes_windowed`); below, against
all beams at once: the measured crossover of the two (docs/design.md §6.2)."""

ON_OUTLINE = 1e-6
"""[m] an origin this near a rectangle counts as on it (:func:`_ray_boxes_windowed`)."""
_CORNER_SIGNS = (np.array([1.0, 1.0, -1.0, -1.0]), np.array([1.0, -1.0, 1.0, -1.0]))


def _ray_boxes_windowed(origin, theta: float, u_x, u_y, boxes) -> tuple[np.ndarray, np.ndarray]:
    """The nearest rectangle along each beam of the direction grid turned by
    ``theta`` (world-frame beam directions ``u_x``, ``u_y``): (distance (N,)
    [m], inf for a miss; the index of the rectangle, 0 for a miss). Each
    rectangle is cast only against the beams within the bearings of its
    corners (a beam more either side; all beams if the origin is inside it or
    on its outline), by :func:`_ray_boxes`'s slab method pair by pair: bit
    for bit the minimum and first argmin over its (m, N) distances."""
    num_beams, count_boxes = len(u_x), len(boxes)
    c, s = np.cos(boxes[:, 2]), np.sin(boxes[:, 2])
    d_x = origin[0] - boxes[:, 0]
    d_y = origin[1] - boxes[:, 1]
    o_x, o_y = c * d_x + s * d_y, c * d_y - s * d_x  # the origin in each box frame
    h_x, h_y = boxes[:, 3], boxes[:, 4]
    # Inside or on the outline (within rounding: at a corner its bearing means
    # nothing) the rectangle is cast against every beam.
    every_beam = (np.abs(o_x) <= h_x + ON_OUTLINE) & (np.abs(o_y) <= h_y + ON_OUTLINE)
    # The corners' bearings about the centre's: a convex shape the origin is
    # outside of spans less than π, so they need no wrapping round the circle.
    e_x, e_y = _CORNER_SIGNS[0] * h_x[:, None], _CORNER_SIGNS[1] * h_y[:, None]
    corner_x = (c[:, None] * e_x - s[:, None] * e_y) - d_x[:, None]
    corner_y = (s[:, None] * e_x + c[:, None] * e_y) - d_y[:, None]
    centre_bearing = np.arctan2(-d_y, -d_x)
    relative = np.remainder(np.arctan2(corner_y, corner_x) - centre_bearing[:, None] + math.pi,
                            2.0 * math.pi) - math.pi
    owner, beam = _beam_window_pairs(centre_bearing, relative.min(axis=1),
                                     relative.max(axis=1), theta, num_beams, every_beam)
    b_x = c[owner] * u_x[beam] + s[owner] * u_y[beam]
    b_y = c[owner] * u_y[beam] - s[owner] * u_x[beam]
    distance = _slab_distance(o_x[owner], o_y[owner], b_x, b_y, h_x[owner], h_y[owner])
    nearest_distance = np.full(num_beams, np.inf)
    np.minimum.at(nearest_distance, beam, distance)
    # The first rectangle at that distance (np.argmin's choice); 0 for a miss.
    nearest = np.full(num_beams, count_boxes)
    at_nearest = (distance == nearest_distance[beam]) & np.isfinite(distance)
    np.minimum.at(nearest, beam[at_nearest], owner[at_nearest])
    return nearest_distance, np.where(nearest == count_boxes, 0, nearest)


@dataclass
class RangeScan:
    """A planar range scan from the robot centre.

    Attributes:
        ranges: (N,) distance to the first surface along each beam, capped at
            the maximum range [m].
        hit_box: (N,) True where that first surface belongs to a rectangle
            (reported to the translational PMF as a scan point).
        X_WR: the pose (x, y, θ) the scan was taken from.
        stamp: the time it was taken [s].
        hit_movable: (N,) True where that rectangle is movable
            (``PlanarScene.movable_boxes``): the label a scan's object detector
            gives, which the obstacle tracker segments; all False if unknown.
    """

    ranges: np.ndarray
    hit_box: np.ndarray
    X_WR: np.ndarray = field(default_factory=lambda: np.zeros(3))
    stamp: float = 0.0
    hit_movable: np.ndarray | None = None

    def __post_init__(self):
        if self.hit_movable is None:
            self.hit_movable = np.zeros(len(self.ranges), dtype=bool)

    @staticmethod
    def empty(num_beams: int) -> RangeScan:
        """A scan of ``num_beams`` zero ranges, no hits (a port's model value)."""
        return RangeScan(np.zeros(num_beams), np.zeros(num_beams, dtype=bool))

    @functools.cached_property
    def valid_fraction(self) -> float:
        """The share of valid beams (:func:`valid_beams`); computed once per scan
        (the ranges are not changed after the scan)."""
        return float(np.count_nonzero(valid_beams(self.ranges)) / len(self.ranges))


@kernel
def range_scan(scene: PlanarScene, X_WR, directions_R, max_range: float) -> RangeScan:
    """Casts one ray per robot-frame direction from the robot centre.

    Args:
        scene: the obstacles (world frame).
        X_WR: robot pose ``(x, y, theta)`` in the world [m, m, rad].
        directions_R: beam directions in the robot frame [rad, CCW].
        max_range: the range cap a [m].
    """
    x, y, theta = map(float, X_WR)
    directions_R = np.asarray(directions_R, dtype=float)
    n_beams = directions_R.shape[0]
    c, s = math.cos(theta), math.sin(theta)
    if _is_grid(directions_R):
        cos_R, sin_R = grid_cos_sin(n_beams)
    else:
        cos_R, sin_R = np.cos(directions_R), np.sin(directions_R)
    u_x, u_y = c * cos_R - s * sin_R, s * cos_R + c * sin_R  # beams in the world
    origin = np.array([x, y])
    # Only shapes that can be hit within the range are cast against.
    circles = scene.circles
    if len(circles):
        circles = circles[np.hypot(circles[:, 0] - x, circles[:, 1] - y)
                          < max_range + circles[:, 2]]
    boxes, movable = scene.boxes, scene.movable_boxes
    if len(boxes):
        in_range = (np.hypot(boxes[:, 0] - x, boxes[:, 1] - y)
                    < max_range + np.hypot(boxes[:, 3], boxes[:, 4]))
        boxes, movable = boxes[in_range], movable[in_range]
    if len(circles) >= WINDOWED_CIRCLES and _is_grid(directions_R):
        to_circles = _ray_circles_windowed(origin, theta, u_x, u_y, circles)
    else:
        to_circles = (_ray_circles(origin, u_x, u_y, circles).min(axis=0) if len(circles)
                      else np.full(n_beams, np.inf))
    if len(boxes) >= WINDOWED_BOXES and _is_grid(directions_R):
        to_boxes, nearest_box = _ray_boxes_windowed(origin, theta, u_x, u_y, boxes)
    elif len(boxes):
        to_each_box = _ray_boxes(origin, u_x, u_y, boxes)
        nearest_box = np.argmin(to_each_box, axis=0)
        to_boxes = to_each_box[nearest_box, np.arange(n_beams)]
    else:
        nearest_box, to_boxes = np.zeros(n_beams, dtype=int), np.full(n_beams, np.inf)
    ranges = np.minimum(np.minimum(to_circles, to_boxes), max_range)
    hit_box = (to_boxes <= to_circles) & (to_boxes < max_range)
    hit_movable = hit_box & movable[nearest_box] if len(boxes) else np.zeros(n_beams, bool)
    return RangeScan(ranges, hit_box, np.array([x, y, theta]), hit_movable=hit_movable)


def ranges_seen_from(ranges, X_WS, X_WR) -> np.ndarray:
    """A range profile taken from pose ``X_WS`` over :func:`direction_grid`,
    as it would read from pose ``X_WR``: each valid beam's end (a return, or
    the range cap: nothing nearer) carried into the frame at ``X_WR`` and
    kept, nearest first, in the grid beam nearest its bearing; a beam that no
    end falls in between two that have one takes the nearer of theirs (a turn
    of half a beam spacing leaves every other beam empty); other beams are
    unknown (NaN). What a robot that cannot see now knows of what stands
    around it, from where it last saw (a nearby ``X_WR``: the ends are the
    surfaces' samples, so an end's distance is exact and only its bearing is
    rounded to the grid; a surface the old pose did not see is not there).
    """
    ranges = np.asarray(ranges, dtype=float)
    n = len(ranges)
    valid = valid_beams(ranges) & np.isfinite(ranges)
    ends_S = ranges[valid, None] * grid_unit_vectors(n)[valid]
    p_R = world_to_robot(robot_to_world(ends_S, X_WS), X_WR)
    k = np.rint((np.arctan2(p_R[:, 1], p_R[:, 0]) + math.pi) * n / (2.0 * math.pi)
                ).astype(int) % n
    seen = np.full(n, np.nan)
    np.fmin.at(seen, k, np.hypot(p_R[:, 0], p_R[:, 1]))
    before, after = np.roll(seen, 1), np.roll(seen, -1)
    gap = np.isnan(seen) & ~np.isnan(before) & ~np.isnan(after)
    seen[gap] = np.minimum(before[gap], after[gap])
    return seen


def _is_grid(directions) -> bool:
    """True for the (cached) array of ``direction_grid(N)``: its cos/sin are cached too."""
    n = directions.shape[0]
    return n >= MIN_DIRECTIONS and directions is direction_grid(n)


@dataclass
class DetectedObstacles:
    """Obstacles as the translational PMF sees them, in the robot frame.

    Attributes:
        p_RQ: (n, 2) centres [m]: circles first, then scan points.
        radii: (n,) radii r_o [m]; 0 for scan points.
        num_circles: how many of the rows are circles.
        stamp: when the observation was made [s].
    """

    p_RQ: np.ndarray
    radii: np.ndarray
    num_circles: int
    stamp: float = 0.0

    @staticmethod
    def empty() -> DetectedObstacles:
        """No obstacles (a port's model value)."""
        return DetectedObstacles(_empty(2), np.zeros(0), 0)


def world_to_robot(points_W, X_WR) -> np.ndarray:
    """Expresses world points (…, 2) in the robot frame: p_RQ = R_WRᵀ(p_WQ − p_WR)."""
    x, y, theta = map(float, X_WR)
    c, s = math.cos(theta), math.sin(theta)
    p = np.asarray(points_W, dtype=float)
    d_x, d_y = p[..., 0] - x, p[..., 1] - y
    # Written into one array: np.stack costs more than the arithmetic on a few points.
    p_RQ = np.empty(p.shape)
    p_RQ[..., 0] = c * d_x + s * d_y
    p_RQ[..., 1] = -s * d_x + c * d_y
    return p_RQ


def robot_to_world(points_R, X_WR) -> np.ndarray:
    """Expresses robot-frame points (…, 2) in the world: p_WQ = p_WR + R_WR p_RQ
    (the inverse of :func:`world_to_robot`)."""
    x, y, theta = map(float, X_WR)
    c, s = math.cos(theta), math.sin(theta)
    p = np.asarray(points_R, dtype=float)
    p_x, p_y = p[..., 0], p[..., 1]
    p_WQ = np.empty(p.shape)
    p_WQ[..., 0] = x + c * p_x - s * p_y
    p_WQ[..., 1] = y + s * p_x + c * p_y
    return p_WQ


def vectors_to_robot(vectors_W, theta: float) -> np.ndarray:
    """World-frame vectors (…, 2) (velocities) in the robot frame at heading
    ``theta``: R_WRᵀ v."""
    return world_to_robot(vectors_W, (0.0, 0.0, theta))


def vectors_to_world(vectors_R, theta: float) -> np.ndarray:
    """Robot-frame vectors (…, 2) in the world frame: R_WR v."""
    return robot_to_world(vectors_R, (0.0, 0.0, theta))


@kernel
def detect_obstacles(scene: PlanarScene, X_WR, sensing_range: float, scan: RangeScan,
                     directions_R) -> DetectedObstacles:
    """Circles whose centre lies within ``sensing_range`` (eq. 8) as circles;
    the scan's hits on rectangles as points of radius 0 (docs/design.md §6.2).

    Circle detection is not occluded (the paper's omnidirectional camera sees
    every column); scan points are, since they come from the range scan.
    """
    centres_R = world_to_robot(scene.circles[:, :2], X_WR)
    in_range = np.hypot(centres_R[:, 0], centres_R[:, 1]) < sensing_range
    beams = np.flatnonzero(scan.hit_box)
    d = scan.ranges[beams]
    directions_R = np.asarray(directions_R)
    if _is_grid(directions_R):
        points_R = d[:, None] * grid_unit_vectors(len(directions_R))[beams]
    else:
        psi = directions_R[beams]
        points_R = np.stack([d * np.cos(psi), d * np.sin(psi)], axis=-1)
    return DetectedObstacles(
        p_RQ=np.concatenate([centres_R[in_range], points_R]),
        radii=np.concatenate([scene.circles[in_range, 2], np.zeros(len(beams))]),
        num_circles=int(np.count_nonzero(in_range)),
        stamp=scan.stamp,
    )


def _point_polygon_distance(points, polygon) -> np.ndarray:
    """Distance from points (m, 2) to a convex CCW polygon (k, 2); 0 inside."""
    a = polygon
    b = np.roll(polygon, -1, axis=0)
    edge = b - a
    rel = points[:, None, :] - a[None, :, :]
    t = np.clip(np.sum(rel * edge, axis=-1) / np.sum(edge * edge, axis=-1), 0.0, 1.0)
    nearest = a[None] + t[..., None] * edge[None]
    distance = np.min(np.hypot(*(points[:, None, :] - nearest).transpose(2, 0, 1)), axis=1)
    cross = edge[None, :, 0] * rel[..., 1] - edge[None, :, 1] * rel[..., 0]
    inside = np.all(cross >= 0.0, axis=1)
    return np.where(inside, 0.0, distance)


def _rectangle(box) -> np.ndarray:
    x, y, yaw, hx, hy = box
    return robot_to_world(np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]]), (x, y, yaw))


def convex_overlap(p, q) -> bool:
    """Separating-axis test for two convex polygons."""
    for polygon in (p, q):
        edges = np.roll(polygon, -1, axis=0) - polygon
        for nx, ny in np.column_stack([-edges[:, 1], edges[:, 0]]):
            a, b = p @ (nx, ny), q @ (nx, ny)
            if a.max() < b.min() or b.max() < a.min():
                return False
    return True


def overlapping_obstacles(scene: PlanarScene, polygons) -> list[tuple[str, int]]:
    """The obstacles that overlap any of the convex polygons (world frame):
    a list of ("circle" | "box", index)."""
    hits = []
    if len(scene.circles):
        inside = np.zeros(len(scene.circles), dtype=bool)
        for polygon in polygons:
            inside |= _point_polygon_distance(scene.circles[:, :2], polygon) < scene.circles[:, 2]
        hits += [("circle", int(i)) for i in np.flatnonzero(inside)]
    if len(scene.boxes):
        # Only boxes whose bounding circle reaches a polygon need the exact test.
        reach = np.hypot(scene.boxes[:, 3], scene.boxes[:, 4])
        near = np.zeros(len(scene.boxes), dtype=bool)
        for polygon in polygons:
            near |= _point_polygon_distance(scene.boxes[:, :2], polygon) < reach
        hits += [("box", int(i)) for i in np.flatnonzero(near)
                 if any(convex_overlap(_rectangle(scene.boxes[i]), p) for p in polygons)]
    return hits
