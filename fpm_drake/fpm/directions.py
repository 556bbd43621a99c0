"""Angle conventions and the direction grid (docs/design.md §1).

All angles in the API are counter-clockwise (CCW) positive radians, wrapped to
(-π, π]. The robot frame R has x pointing to the front and y to the left.

The paper measures directions *clockwise* from the robot's front (§3.1) and the
capsule contour of eq. (1) *clockwise from the robot's back*. Each of these
conversions lives here and only here.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from fpm_drake.fpm.validation import shown

MIN_DIRECTIONS = 36
MAX_DIRECTIONS = 3600
"""N beyond this buys nothing (0.1° steps) and costs memory in every PMF log."""


def wrap_angle(angle):
    """Wraps ``angle`` (scalar or array, rad) to the interval (-π, π]."""
    # remainder(π − x, 2π) lies in [0, 2π] in floating point (2π when π − x is a
    # tiny negative number), so π minus it lies in [−π, π]: −π is mapped to π.
    if isinstance(angle, (float, int)):
        wrapped = math.pi - (math.pi - angle) % (2.0 * math.pi)
        return math.pi if wrapped <= -math.pi else wrapped
    wrapped = np.pi - np.remainder(np.pi - np.asarray(angle, dtype=float), 2.0 * np.pi)
    return np.where(wrapped <= -np.pi, np.pi, wrapped)


@functools.lru_cache(maxsize=32)
def _cached_grid(num_directions: int) -> np.ndarray:
    grid = (2.0 * np.arange(num_directions) - num_directions) * (np.pi / num_directions)
    grid.setflags(write=False)
    return grid


def direction_grid(num_directions: int) -> np.ndarray:
    """Returns N equally spaced robot-frame directions over [-π, π) (rad, CCW).

    ``ψ_k = (2k − N)·π/N`` for k = 0…N−1. Writing the grid as an integer times a
    constant makes it exactly mirror-symmetric in floating point: ``−ψ_k`` equals
    ``ψ_{N−k}`` bit for bit, so mirrored situations give mirrored decisions.
    """
    validate_num_directions(num_directions)
    return _cached_grid(int(num_directions))


def validate_num_directions(num_directions) -> None:
    if (isinstance(num_directions, bool) or not isinstance(num_directions, (int, np.integer))
            or not MIN_DIRECTIONS <= num_directions <= MAX_DIRECTIONS):
        raise ValueError(f"num_directions must be an integer in [{MIN_DIRECTIONS}, "
                         f"{MAX_DIRECTIONS}]; got {shown(num_directions)}")


def ccw_to_paper_cw(angle):
    """A robot-frame CCW direction expressed as the paper reports it.

    The paper measures directions clockwise from the front (§3.1, Figs. 3, 7,
    12): paper_cw = −ccw (then wrapped); the conversion is its own inverse.
    """
    return wrap_angle(-np.asarray(angle, dtype=float))


def ccw_to_paper_contour_angle(angle):
    """The angle φ of eq. (1) for a robot-frame CCW direction ``angle``.

    Eq. (1) measures φ clockwise from the robot's *back*: the back (ψ = π) is
    φ = 0 and turning clockwise from the back swings toward the robot's left,
    so φ = π − ψ, taken in [0, 2π).
    """
    return np.mod(np.pi - np.asarray(angle, dtype=float), 2.0 * np.pi)


@functools.lru_cache(maxsize=32)
def grid_cos_sin(num_directions: int) -> tuple[np.ndarray, np.ndarray]:
    """(cos ψ, sin ψ) over :func:`direction_grid` (read-only, cached): the unit
    vectors of the beams, to turn a range profile into robot-frame points."""
    grid = direction_grid(num_directions)
    cos, sin = np.cos(grid), np.sin(grid)
    cos.setflags(write=False)
    sin.setflags(write=False)
    return cos, sin


@functools.lru_cache(maxsize=32)
def grid_unit_vectors(num_directions: int) -> np.ndarray:
    """(N, 2) the beams' unit vectors (cos ψ, sin ψ) over :func:`direction_grid`
    as rows (read-only, cached): ``ranges[:, None] * grid_unit_vectors(N)``
    are the ends of the beams in the robot frame."""
    units = np.column_stack(grid_cos_sin(num_directions))
    units.setflags(write=False)
    return units


@functools.lru_cache(maxsize=64)
def _offsets(num_directions: int, half_width: float) -> np.ndarray:
    half = max(1, int(round(half_width * num_directions / (2.0 * math.pi))))
    offsets = np.arange(-half, half + 1)
    offsets.setflags(write=False)
    return offsets


def neighbourhood_indices(angle: float, num_directions: int, half_width: float) -> np.ndarray:
    """Grid indices within ±``half_width`` [rad] of ``angle`` (at least ±1 step).

    The hysteresis of both FPM halves looks for its candidate here: around the
    previous step's choice.
    """
    return (grid_index(angle, num_directions) + _offsets(num_directions, float(half_width))) \
        % num_directions


def grid_index(angle: float, num_directions: int) -> int:
    """The index of the grid direction nearest to ``angle`` (rad, CCW)."""
    return round((angle + math.pi) * num_directions / (2.0 * math.pi)) % num_directions
