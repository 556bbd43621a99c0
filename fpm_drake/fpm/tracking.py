"""Moving obstacles (ours): tracks from detections, and what the FPM does with
them — a notch where a mover will be at the closest approach, an evasive move
when something is about to strike the robot.

The paper's FPM sees only where obstacles are now (eqs. 4–11). A mover that
crosses the robot's path, or drives into a robot at rest, is avoided only once
it is close — too late when it is as fast as the robot. Here the detections
of each control step (circles, and clusters of scan points the size of a
robot or smaller) are associated with tracks, whose velocities an alpha-beta
filter estimates; the controllers never read the simulator's velocities.

All positions and velocities are in the world frame W unless named ``_R``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from fpm_drake.fpm.backend import kernel
from fpm_drake.fpm.capsule import Capsule, capsule_signed_distance
from fpm_drake.fpm.planar_scene import (
    robot_to_world,
    vectors_to_robot,
    vectors_to_world,
    world_to_robot,
)
from fpm_drake.fpm.values import SharedArrays


def _empty(*shape) -> np.ndarray:
    return np.zeros((0, *shape))


@dataclass
class Tracks(SharedArrays):
    """The tracked obstacles.

    Attributes:
        ids: (n,) track numbers (never reused).
        position: (n, 2) filtered centres [m].
        velocity: (n, 2) estimated velocities [m/s].
        radius: (n,) radii [m] (a scan-point cluster's: its half extent).
        last_seen: (n,) when each was last detected [s].
        hits: (n,) how many times each was detected.
        next_id: the number of the next new track.
        agent: (n,) True for a track seen as a movable scan object (another
            robot), which may move at any time even when it stands.
        stamp: the time the positions are for [s] (the last update; default
            the latest ``last_seen``). A track not seen then was predicted to
            it.
    """

    ids: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    position: np.ndarray = field(default_factory=lambda: _empty(2))
    velocity: np.ndarray = field(default_factory=lambda: _empty(2))
    radius: np.ndarray = field(default_factory=lambda: np.zeros(0))
    last_seen: np.ndarray = field(default_factory=lambda: np.zeros(0))
    hits: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    next_id: int = 0
    agent: np.ndarray | None = None
    stamp: float | None = None

    def __post_init__(self):
        if self.agent is None:
            self.agent = np.zeros(len(self.ids), dtype=bool)
        if self.stamp is None:
            self.stamp = float(self.last_seen.max()) if len(self.ids) else -math.inf

    def __len__(self) -> int:
        return len(self.ids)

    def select(self, keep) -> Tracks:
        keep = np.asarray(keep)
        return Tracks(self.ids[keep], self.position[keep], self.velocity[keep],
                      self.radius[keep], self.last_seen[keep], self.hits[keep], self.next_id,
                      self.agent[keep], self.stamp)

    def moving(self, params) -> np.ndarray:
        """Confirmed tracks faster than the moving threshold (bool mask)."""
        return (self.hits >= params.confirm_hits) & (self._speed() >= params.moving_speed)

    def movers(self, params) -> np.ndarray:
        """The moving tracks that are not other robots: those predicted and
        evaded (other robots steer themselves, :func:`passing_offset`)."""
        return self.moving(params) & ~self.agent

    def dynamic(self, params) -> bool:
        """Whether a track is another robot or moves: without one the scene
        is static, and no rule of the control step that reads the tracks
        (prediction, evasion, passing, making room, the notches for ever)
        finds anything to act on."""
        return bool(len(self)) and bool((self.agent | self.moving(params)).any())

    def transient(self, params) -> np.ndarray:
        """Tracks not known to stand still: moving, not yet confirmed (just come
        into range), or another robot (which may drive off at any time) — what
        a map of what stays leaves out (bool mask)."""
        return self.agent | ~((self.hits >= params.confirm_hits)
                              & (self._speed() < params.moving_speed))

    def _speed(self) -> np.ndarray:
        return np.hypot(self.velocity[:, 0], self.velocity[:, 1]) if len(self) else np.zeros(0)


def scan_blobs(ranges, hit_movable, directions_R, X_WR, gap: float, max_size: float,
               max_range: float) -> tuple[np.ndarray, np.ndarray]:
    """Whole objects among the scan's hits labelled movable (other robots;
    ``RangeScan.hit_movable``): runs of adjacent
    beams whose neighbouring hits lie within ``gap`` of each other, no larger
    than ``max_size`` across, and *in front of* what the beams just beside the
    run see (farther by more than ``gap``, or nothing while the run's end is
    more than ``gap`` inside ``max_range``) — another robot in a corridor, not
    the visible piece of a wall cut off by something nearer or by the range
    limit, nor a piece split off by a dropped beam (NaN: unknown).
    Each becomes a circle (centroid, half its largest extent), world frame.
    Long runs are structure, whose visible part's centroid moves with the
    viewpoint: not tracked."""
    ranges = np.asarray(ranges, dtype=float)
    hit = np.asarray(hit_movable, dtype=bool) & np.isfinite(ranges)
    n = len(ranges)
    if not hit.any():
        return _empty(2), np.zeros(0)
    angles = float(X_WR[2]) + np.asarray(directions_R, dtype=float)
    points = np.stack([X_WR[0] + ranges * np.cos(angles), X_WR[1] + ranges * np.sin(angles)],
                      axis=1)
    linked = hit & np.roll(hit, -1) & (np.hypot(*(np.roll(points, -1, axis=0)
                                                  - points).T) <= gap)
    centres, radii = [], []
    start_candidates = np.flatnonzero(hit & ~np.roll(linked, 1))
    if len(start_candidates) == 0:  # one run all the way round: structure
        return _empty(2), np.zeros(0)
    for start in start_candidates:
        members = [start]
        k = start
        while linked[k] and len(members) < n:
            k = (k + 1) % n
            members.append(k)
        members = np.array(members)
        cluster = points[members]
        extent = float(np.max(np.hypot(*(cluster[:, None] - cluster[None]).T))) \
            if len(cluster) > 1 else 0.0
        before, after = (members[0] - 1) % n, (members[-1] + 1) % n
        in_front = all(ranges[b] > ranges[m] + gap if ranges[b] < max_range
                       else ranges[b] == max_range and ranges[m] < max_range - gap
                       for b, m in ((before, members[0]), (after, members[-1])))
        if extent <= max_size and in_front:
            centre = cluster.mean(axis=0)
            centres.append(centre)
            radii.append(max(0.5 * extent, float(np.max(np.hypot(*(cluster - centre).T)))))
    return np.array(centres).reshape(-1, 2), np.array(radii)


def coast(tracks: Tracks, t: float, spread: float = 0.0) -> Tracks:
    """The tracks predicted to time ``t``: each moved at its velocity from
    ``tracks.stamp``, its radius grown by ``spread`` [m/s] times the time since
    it was last seen (how far its velocity estimate may be off: a robot that
    cannot see, e.g. with a frozen sensor, predicts what it tracked before,
    less surely the longer it has not seen it)."""
    elapsed = t - tracks.stamp
    if not len(tracks) or elapsed == 0.0:
        return tracks
    radius = tracks.radius
    if spread > 0.0:
        radius = radius + spread * np.maximum(t - tracks.last_seen, 0.0)
    return Tracks(tracks.ids, tracks.position + tracks.velocity * elapsed, tracks.velocity,
                  radius, tracks.last_seen, tracks.hits, tracks.next_id, tracks.agent, t)


def _greedy_matches(predicted, centres, gate) -> tuple[list, list]:
    """Greedy nearest-first association: of the (track, detection) pairs
    within each track's ``gate`` [m], the nearest pair is matched, both leave,
    and so on (ties to the lower track, then detection). Returns the matched
    track and detection indices, in matching order.

    (The candidate pairs sorted once, then one pass in Python: cheaper than
    repeated arg-mins over the whole distance matrix.)"""
    d_x = predicted[:, 0, None] - centres[None, :, 0]
    d_y = predicted[:, 1, None] - centres[None, :, 1]
    distance = np.hypot(d_x, d_y)
    track, detection = np.nonzero(distance <= gate[:, None])  # row-major order
    order = np.argsort(distance[track, detection], kind="stable")
    matched_track, matched_detection, used_track, used_detection = [], [], set(), set()
    for i, j in zip(track[order].tolist(), detection[order].tolist()):
        if i not in used_track and j not in used_detection:
            used_track.add(i)
            used_detection.add(j)
            matched_track.append(i)
            matched_detection.append(j)
    return matched_track, matched_detection


@kernel
def update_tracks(tracks: Tracks, centres, radii, t: float, params, agent=None) -> Tracks:
    """One step of the tracker: predict every track to ``t``, match detections
    to the nearest predicted tracks within the gate (greedy, nearest first),
    correct matched tracks with the alpha-beta filter, coast unmatched ones
    and drop those unseen for ``forget_after``, start a track for every
    unmatched detection. ``agent`` (bool per detection, default all False)
    marks detections of other robots; a track is an agent while its latest
    detection is one."""
    centres = np.asarray(centres, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    if t - tracks.stamp > params.forget_after:
        # No news for longer than forget_after (the sensor was blind or
        # frozen): what was tracked before is not matched to what is seen now
        # (the gate, grown with the time unseen, would match a mover to
        # anything metres away); tracking starts afresh.
        tracks = tracks.select(t - tracks.last_seen <= params.forget_after)
    agent = (np.zeros(len(centres), dtype=bool) if agent is None
             else np.asarray(agent, dtype=bool).reshape(-1))
    # Since each was last seen (the filter's gains and the gate), and the
    # positions predicted from the last update on (a track not seen then was
    # already predicted to it).
    dt = np.maximum(t - tracks.last_seen, 1e-6)
    predicted = coast(tracks, t).position
    matched_track, matched_detection = [], []
    if len(tracks) and len(centres):
        matched_track, matched_detection = _greedy_matches(
            predicted, centres, params.gate + params.max_speed * dt)
    position = predicted.copy()
    velocity = tracks.velocity.copy()
    radius = tracks.radius.copy()
    last_seen = tracks.last_seen.copy()
    hits = tracks.hits.copy()
    is_agent = tracks.agent.copy()
    if matched_track:
        i, j = np.array(matched_track), np.array(matched_detection)
        residual = centres[j] - predicted[i]
        position[i] = predicted[i] + params.alpha * residual
        velocity[i] = velocity[i] + (params.beta / dt[i])[:, None] * residual
        speed = np.hypot(velocity[i, 0], velocity[i, 1])
        velocity[i] *= np.minimum(1.0, params.max_speed / np.maximum(speed, 1e-12))[:, None]
        radius[i] = np.maximum(0.8 * radius[i], radii[j])
        last_seen[i] = t
        hits[i] += 1
        is_agent[i] = agent[j]  # what it was last seen as
    keep = t - last_seen <= params.forget_after
    unmatched = np.ones(len(centres), dtype=bool)
    unmatched[matched_detection] = False
    count = int(np.count_nonzero(unmatched))
    if count == 0 and keep.all():
        # Every detection matched a track and every track is kept (a static
        # scene): no new rows (the arrays above are this update's own copies).
        return Tracks(tracks.ids.copy(), position, velocity, radius, last_seen, hits,
                      tracks.next_id, is_agent, t)
    new = np.flatnonzero(unmatched)
    return Tracks(
        np.concatenate([tracks.ids[keep], tracks.next_id + np.arange(count)]),
        np.vstack([position[keep], centres[new]]),
        np.vstack([velocity[keep], np.zeros((count, 2))]),
        np.concatenate([radius[keep], radii[new]]),
        np.concatenate([last_seen[keep], np.full(count, t)]),
        np.concatenate([hits[keep], np.ones(count, dtype=int)]),
        tracks.next_id + count,
        np.concatenate([is_agent[keep], agent[new]]), t)


def detections_in_world(obstacles, scan, directions_R, max_range: float, params
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What the tracker associates, world frame: the detected circles and the
    whole movable objects among the scan's hits (:func:`scan_blobs`,
    ``max_range`` the scan's range cap), as (centres, radii, agent) — agent
    True for the scan objects (other robots)."""
    circles = obstacles.num_circles
    centres_W = robot_to_world(obstacles.p_RQ[:circles], scan.X_WR).reshape(-1, 2)
    blob_centres, blob_radii = scan_blobs(scan.ranges, scan.hit_movable, directions_R, scan.X_WR,
                                          params.cluster_gap, params.max_blob_size, max_range)
    return (np.vstack([centres_W, blob_centres]),
            np.concatenate([obstacles.radii[:circles], blob_radii]),
            np.concatenate([np.zeros(circles, dtype=bool), np.ones(len(blob_radii), dtype=bool)]))


def movers_in_sight(tracks: Tracks, X_WR, params, sensing_range: float,
                    robots: bool = True) -> bool:
    """A track that moves or is another robot lies within ``sensing_range``
    of the robot at ``X_WR``: the scene is not static, and the FPM's notches
    stay those of eq. (6), for ever (``translational.travel`` assumes that
    what lies beyond the move stays where it is). Without ``robots``, only
    a mover that is not another robot counts."""
    if not len(tracks):
        return False
    moving = tracks.agent | tracks.moving(params) if robots else tracks.movers(params)
    if not moving.any():
        return False
    offset = tracks.position[moving] - np.asarray(X_WR[:2], dtype=float)
    return bool((np.hypot(offset[:, 0], offset[:, 1]) < sensing_range).any())


def closest_approach(p_R, v_rel_R, horizon: float) -> np.ndarray:
    """Time [s] in [0, horizon] at which points at ``p_R`` moving at ``v_rel_R``
    (relative to the robot) come closest to it. (n,)."""
    p = np.asarray(p_R, dtype=float).reshape(-1, 2)
    v = np.asarray(v_rel_R, dtype=float).reshape(-1, 2)
    speed2 = np.sum(v * v, axis=1)
    t = -np.sum(p * v, axis=1) / np.maximum(speed2, 1e-12)
    return np.minimum(np.maximum(np.where(speed2 > 1e-12, t, 0.0), 0.0), horizon)


def time_to_distance(p_R, v_rel_R, distance) -> np.ndarray:
    """The first time [s] at which points at ``p_R`` moving at ``v_rel_R``
    come within ``distance`` of the robot (0 if already; +inf if never). (n,)."""
    p = np.asarray(p_R, dtype=float).reshape(-1, 2)
    v = np.asarray(v_rel_R, dtype=float).reshape(-1, 2)
    d = np.broadcast_to(np.asarray(distance, dtype=float), (len(p),))
    a = np.sum(v * v, axis=1)
    b = 2.0 * np.sum(p * v, axis=1)
    c = np.sum(p * p, axis=1) - d * d
    disc = b * b - 4.0 * a * c
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (-b - np.sqrt(np.maximum(disc, 0.0))) / (2.0 * a)
    t = np.where((disc >= 0.0) & (a > 1e-12) & (t >= 0.0), t, np.inf)
    return np.where(c <= 0.0, 0.0, t)


def predicted_obstacles(tracks: Tracks, X_WR, v_robot_W, params, capsule_reach: float = 0.0):
    """Where each moving track will be when it comes closest to the robot
    (its velocity relative to the robot's, over the prediction horizon), but
    no nearer than the capsule's reach plus its radius plus ``keep_off`` —
    shifted to the robot's left of its bearing by ``keep_right`` when it comes
    head on, so that the robot passes it on its right — as (p_RQ (m, 2),
    radii (m,)), robot frame; empty without movers. Other robots (agent
    tracks) get no predicted notch: they steer themselves (a notch where one
    would be made both robots of a corridor meeting back away), they are
    passed by :func:`passing_offset`, and the scan shows where they are."""
    moving = tracks.movers(params)
    if not moving.any():
        return _empty(2), np.zeros(0)
    theta = float(X_WR[2])
    p_R = world_to_robot(tracks.position[moving], X_WR[:3])
    v_R = vectors_to_robot(tracks.velocity[moving], theta)
    v_rel = v_R - vectors_to_robot(np.asarray(v_robot_W, dtype=float).reshape(1, 2), theta)
    t_ca = closest_approach(p_R, v_rel, params.horizon)
    # Not nearer than keep_off: a mover on a collision course would otherwise
    # be predicted onto the robot, and its notch would cover every direction
    # (the evasion handles what is imminent).
    keep_off = capsule_reach + tracks.radius[moving] + params.keep_off
    t_ca = np.minimum(t_ca, time_to_distance(p_R, v_rel, keep_off))
    future = p_R + v_R * t_ca[:, None]
    # Head on: the mover comes toward the robot from ahead of its bearing.
    distance = np.hypot(p_R[:, 0], p_R[:, 1])
    bearing = p_R / np.maximum(distance, 1e-9)[:, None]
    closing = -np.sum(v_R * bearing, axis=1)
    speed = np.hypot(v_R[:, 0], v_R[:, 1])
    head_on = closing > math.cos(params.head_on_angle) * np.maximum(speed, 1e-9)
    left = np.stack([-bearing[:, 1], bearing[:, 0]], axis=1)
    future = future + np.where(head_on, params.keep_right, 0.0)[:, None] * left
    return future, tracks.radius[moving]


def met_agent(tracks: Tracks, X_WR, p_RG, params, beside: float = 0.0
              ) -> tuple[np.ndarray, float] | None:
    """The nearest other robot met on the way to the target ``p_RG`` (robot
    frame): an agent track, confirmed, standing or moving but not moving away,
    within ``meet_distance`` and ``head_on_angle`` of the direction to the
    target, or beside the robot: along the way no further back than
    ``beside`` [m] plus its radius and not going the robot's way (a robot
    being passed, not one following) — as (its position, robot frame; its
    radius); None if none is met."""
    p_RG = np.asarray(p_RG, dtype=float)
    to_target = float(np.hypot(p_RG[0], p_RG[1]))
    met = tracks.agent & (tracks.hits >= params.confirm_hits)
    if to_target < 1e-9 or not met.any():
        return None
    p_R = world_to_robot(tracks.position[met], X_WR[:3])
    v_R = vectors_to_robot(tracks.velocity[met], float(X_WR[2]))
    distance = np.hypot(p_R[:, 0], p_R[:, 1])
    along = p_R @ (p_RG / to_target)
    receding = np.sum(v_R * p_R, axis=1) / np.maximum(distance, 1e-9) > params.moving_speed
    radius = tracks.radius[met]
    following = v_R @ (p_RG / to_target) > params.moving_speed
    ahead = ((distance < params.meet_distance) & ~receding
             & ((along > math.cos(params.head_on_angle) * distance)
                | ((beside > 0.0) & (along > -(beside + radius)) & ~following)))
    if not ahead.any():
        return None
    k = int(np.flatnonzero(ahead)[np.argmin(distance[ahead])])
    return p_R[k], float(radius[k])


def passing_offset(tracks: Tracks, X_WR, p_RG, params) -> np.ndarray:
    """The keep-right rule for robots meeting: when another robot is met
    (:func:`met_agent`) the target is moved ``pass_offset`` (at most half the
    distance to it) to the robot's right of the direction to it, so two robots
    meeting head on both keep right and pass (each deciding alone by the same
    rule: the deadlock is broken without talking).
    Returns the shift of ``p_RG`` (2,), robot frame; zeros when no one is met."""
    if met_agent(tracks, X_WR, p_RG, params) is None:
        return np.zeros(2)
    p_RG = np.asarray(p_RG, dtype=float)
    to_target = float(np.hypot(p_RG[0], p_RG[1]))
    u = p_RG / to_target
    # Never more than half the way to the target: near its goal the robot
    # still converges on it.
    return min(params.pass_offset, 0.5 * to_target) * np.array([u[1], -u[0]])


def lateral_distance(met, p_RG) -> float:
    """[m] how far across the way to ``p_RG`` (robot frame) the robot met
    (``met`` of :func:`met_agent`) stands from the robot."""
    position, _ = met
    u = np.asarray(p_RG, dtype=float) / max(math.hypot(p_RG[0], p_RG[1]), 1e-12)
    return abs(u[0] * position[1] - u[1] * position[0])


def room_to_pass(capsule: Capsule, met, p_RG, safety_distance: float,
                 broadside: bool = False) -> float:
    """How much further apart, across the way to ``p_RG``, the robot and the
    robot it meets (``met`` of :func:`met_agent`) must be to pass each other
    with ``safety_distance`` [m] between them, the robot at its current
    heading (with ``broadside``: its long axis across the way): the
    capsule's half-extent across the way (Ca + max(CL, CR)·|cos ψ| for the
    way's direction ψ, robot frame; broadside Ca + max(CL, CR)), the
    other's radius and d_s, less their lateral distance now; ≤ 0 when they
    can pass."""
    across = 1.0 if broadside else abs(p_RG[0]) / max(math.hypot(p_RG[0], p_RG[1]), 1e-12)
    half_extent = capsule.radius + max(capsule.left, capsule.right) * across
    return half_extent + met[1] + safety_distance - lateral_distance(met, p_RG)


def strike_risk(capsule: Capsule, tracks: Tracks, X_WR, v_robot_W, params,
                stand_for: float = 0.0) -> tuple[float, int]:
    """(the least predicted clearance [m] between the capsule — moving with
    ``v_robot_W`` over the evasion horizon, then standing where that leaves it
    for ``stand_for`` [s] — and any moving track, the index of that track
    among the moving ones; +inf, −1 without movers). Other robots
    are left out, as in :func:`predicted_obstacles`: evading one that steers
    by the same rule made two robots meeting in a corridor both retreat."""
    if stand_for < 0.0:
        raise ValueError(f"stand_for must be >= 0 (got {stand_for})")
    moving = np.flatnonzero(tracks.movers(params))
    if len(moving) == 0:
        return math.inf, -1
    horizon = params.evade_horizon
    times = np.linspace(0.0, horizon + stand_for, 16 + int(round(15 * stand_for / horizon)))
    # Each mover over time relative to the robot as it moves (the robot's
    # frame at its current pose, carried along with it), for the horizon and
    # then standing for stand_for.
    future_W = (tracks.position[moving][None, :, :]
                + times[:, None, None] * tracks.velocity[moving][None, :, :]
                - np.minimum(times, horizon)[:, None, None]
                * np.asarray(v_robot_W, float)[None, None, :])
    rel_R = world_to_robot(future_W, X_WR[:3])
    clearance = capsule_signed_distance(capsule, rel_R) - tracks.radius[moving][None, :]
    worst = np.unravel_index(np.argmin(clearance), clearance.shape)
    return float(clearance[worst]), int(worst[1])


MIN_EVASION_SPEED = 0.05
"""[m/s] an evasive move slower than this (too little room) is not tried."""


def evasive_direction(capsule: Capsule, tracks: Tracks, X_WR, static_clearance, params,
                      speed: float, directions_R, less_room: bool = False
                      ) -> tuple[float, float, float] | None:
    """The robot-frame direction, among ``directions_R``, in which moving over
    the evasion horizon and then standing as long again keeps the capsule
    farthest from every mover (a move out of a mover's path, not one that
    only runs ahead of it: judged over the move alone, the robot backed along
    the path of a mover coming at it, 2 m in the median over 10 s of a
    blind campaign run, 1.1 m judged so), as
    (direction, speed, predicted clearance); None if no direction beats
    standing still. A direction whose ``static_clearance`` (the capsule's
    clearance to everything else along it, [m]) has ``evade_room`` (or the
    whole move) is tried at ``speed``; with ``less_room`` (few directions to
    choose from: a seized wheel leaves two) one with less room is tried too,
    at the speed that uses what it has, ``evade_margin`` kept, over the
    horizon."""
    theta = float(X_WR[2])
    after = params.evade_horizon
    still, _ = strike_risk(capsule, tracks, X_WR, (0.0, 0.0), params, after)
    best = None
    travel = speed * params.evade_horizon
    for direction, free in zip(directions_R, static_clearance):
        if free >= min(travel, params.evade_room):
            along = speed
        elif less_room:
            along = min(speed, (free - params.evade_margin) / params.evade_horizon)
            if along < MIN_EVASION_SPEED:
                continue
        else:
            continue
        v_W = vectors_to_world(along * np.array([math.cos(direction), math.sin(direction)]),
                                theta)
        risk, _ = strike_risk(capsule, tracks, X_WR, v_W, params, after)
        if risk > still + 0.05 and (best is None or risk > best[2]):
            best = (float(direction), float(along), risk)
    return best
