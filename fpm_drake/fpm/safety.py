"""The safety governor: what the FPM's command may do given what the sensors
see now (ours, not the paper's). Plain numpy, called by the controllers.

Safe behaviour, by case (documented in README "Reliability"):

- **stale scan** (older than ``stale_timeout``, e.g. a frozen driver): stop —
  no translation, no rotation — until fresh data arrives;
- **blackout** (fewer valid beams than ``min_valid_fraction``): stop;
- stopped by either, the robot still evades a mover it tracked before (its
  last velocity, the last good scan carried to where the robot is now:
  status EVADING_BLIND, :class:`fpm_drake.controllers.FpmController`);
- **invalid beams** (NaN, −inf, negative: no valid return; +inf means
  "nothing within range" and is valid) are never free space: in the
  rotational PMF they count as an obstacle at the robot
  (:data:`fpm_drake.fpm.rotational.RANGE_UNKNOWN`); here, if most beams around
  the direction of motion are invalid, the robot does not translate;
- **a non-finite pose or goal**: stop;
- **close obstacles**: translation toward anything nearer the capsule than
  ``slow_clearance`` is scaled down, to zero at ``stop_clearance``; a
  rotation that would sweep the capsule nearer than ``stop_clearance`` to
  something is held.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fpm_drake.fpm.backend import kernel
from fpm_drake.fpm.capsule import Capsule, capsule_contour_on_grid, capsule_signed_distance
from fpm_drake.fpm.directions import grid_unit_vectors, neighbourhood_indices
from fpm_drake.fpm.planar_scene import valid_beams

(OK, SLOWED, STOPPED_OBSTACLE, STOPPED_STALE, STOPPED_BLACKOUT, ROTATION_HELD,
 STOPPED_INVALID_INPUT, EVADING, MAKING_ROOM, EVADING_BLIND, SLIDING) = range(11)
STATUS_NAMES = {OK: "ok", SLOWED: "slowed", STOPPED_OBSTACLE: "stopped: obstacle",
                STOPPED_STALE: "stopped: stale scan", STOPPED_BLACKOUT: "stopped: blackout",
                ROTATION_HELD: "rotation held",
                STOPPED_INVALID_INPUT: "stopped: non-finite pose or goal",
                EVADING: "evading a mover", MAKING_ROOM: "making room for a robot met",
                EVADING_BLIND: "evading a mover tracked before the sensor failed",
                SLIDING: "held by the governor for a while: the nearest move it lets through"}
"""The status codes in the controllers' ``safety`` outputs (and the CSV's
``translational_safety_status`` / ``rotational_safety_status`` columns)."""


def sensor_fault(scan_stamp: float, valid_fraction: float, now: float, params) -> int:
    """STOPPED_STALE, STOPPED_BLACKOUT or OK for a scan seen at ``now``."""
    if now - scan_stamp > params.stale_timeout + 1e-9:
        return STOPPED_STALE
    if valid_fraction < params.min_valid_fraction:
        return STOPPED_BLACKOUT
    return OK


@kernel
def sector_clearance(capsule: Capsule, ranges, direction: float, half_width: float
                     ) -> float | None:
    """The smallest capsule clearance (range − l(ψ)) over the valid beams
    within ``half_width`` of ``direction`` (robot frame) [m]; None if fewer
    than half of them are valid (it cannot see there)."""
    ranges = np.asarray(ranges, dtype=float)
    n = len(ranges)
    sector = neighbourhood_indices(direction, n, half_width)
    valid = valid_beams(ranges[sector])
    if 2 * np.count_nonzero(valid) < len(sector):
        return None
    return float((ranges[sector] - capsule_contour_on_grid(capsule, n)[sector])[valid].min())


def translation_scale(capsule: Capsule, ranges, direction: float, params) -> tuple[float, int]:
    """(factor in [0, 1], status) for moving along ``direction`` (robot frame).

    The clearance is the smallest capsule clearance over the valid beams
    within ``sector_half_width`` of the direction of motion.
    """
    nearest = sector_clearance(capsule, ranges, direction, params.sector_half_width)
    if nearest is None:
        return 0.0, STOPPED_BLACKOUT  # cannot see where it is going
    if nearest <= params.stop_clearance:
        return 0.0, STOPPED_OBSTACLE
    if nearest >= params.slow_clearance:
        return 1.0, OK
    return ((nearest - params.stop_clearance) / (params.slow_clearance - params.stop_clearance),
            SLOWED)


@dataclass(frozen=True)
class ScanReturns:
    """A scan's returns as the safety governor judges motions by them
    (:func:`scan_returns`): made once per scan and capsule, shared by every
    motion tested against it in a control step.

    Attributes:
        points: (n, 2) the end points of the valid, finite beams, robot frame [m].
        clearance: [m] the capsule's least signed distance to them (+inf if none).
        seeing: some beam is valid (+inf counts: nothing within range).
    """

    points: np.ndarray
    clearance: float
    seeing: bool


@kernel
def scan_returns(capsule: Capsule, ranges) -> ScanReturns:
    """The :class:`ScanReturns` of ``ranges`` (over the direction grid) for ``capsule``."""
    ranges = np.asarray(ranges, dtype=float)
    valid = valid_beams(ranges)
    seeing = bool(valid.any())
    valid &= np.isfinite(ranges)
    if not valid.any():
        return ScanReturns(np.zeros((0, 2)), math.inf, seeing)
    points = ranges[valid, None] * grid_unit_vectors(len(ranges))[valid]
    return ScanReturns(points, float(capsule_signed_distance(capsule, points).min()), seeing)


@kernel
def motion_allowed(capsule: Capsule, ranges, params, rotation: float = 0.0,
                   translation_R=(0.0, 0.0), returns: ScanReturns | None = None) -> bool:
    """False if turning the capsule by ``rotation`` [rad] while moving it by
    ``translation_R`` (robot frame [m]) — the motion of the next control
    period and the coast after it — would bring it nearer than
    ``stop_clearance`` to a scan return while reducing its clearance.

    The clearance is the exact distance from each return (the end point of a
    valid beam) to the capsule (:func:`fpm_drake.fpm.capsule.capsule_signed_distance`),
    at fractions of the motion — the capsule turned and moved together. (A
    radial test, beam range against the turned contour, and the sector test of
    :func:`translation_scale` alone underrated how near a wall met at a grazing
    angle came: in an office floor a 1 rad/s turn took the body from 0.05 to
    0.01 m, a slow drift then to 0.001 m, and a later turn into the wall.)
    ``returns``: :func:`scan_returns` of these ranges and capsule, if made
    already (the same answer)."""
    if rotation == 0.0 and translation_R[0] == 0.0 and translation_R[1] == 0.0:
        return True
    if returns is None:
        returns = scan_returns(capsule, ranges)
    if not returns.seeing:
        return False  # nothing valid to judge by
    points, now = returns.points, returns.clearance
    if len(points) == 0:
        return True  # nothing within range
    n = len(ranges)
    travel = float(np.hypot(*translation_R))
    if now - travel - abs(rotation) * capsule.reach >= params.stop_clearance:
        return True  # this motion cannot come that near anything
    # Sampled at least every beam spacing of turn and every 1 cm of travel.
    steps = max(1, int(math.ceil(abs(rotation) / (2.0 * math.pi / n))),
                int(math.ceil(travel / 0.01)))
    fractions = np.arange(1, steps + 1) / steps
    angle = -rotation * fractions  # the returns seen from the turned and moved robot
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    d_x = points[None, :, 0] - fractions[:, None] * translation_R[0]
    d_y = points[None, :, 1] - fractions[:, None] * translation_R[1]
    moved = np.stack([c * d_x - s * d_y, s * d_x + c * d_y], axis=-1)
    after = float(capsule_signed_distance(capsule, moved).min())
    return not (after < params.stop_clearance and after < now)


def rotation_allowed(capsule: Capsule, ranges, rotation: float, params,
                     translation_R=(0.0, 0.0), returns: ScanReturns | None = None) -> bool:
    """False if turning the capsule by ``rotation`` (rad, over the next control
    period and the coast after it) while it moves by ``translation_R`` would
    bring it nearer than ``stop_clearance`` to a return while reducing its
    clearance (:func:`motion_allowed`); True without a rotation."""
    if rotation == 0.0:
        return True
    return motion_allowed(capsule, ranges, params, rotation, translation_R, returns)
