"""The scenario's one-line error and the limits its fields are checked against."""

import re
from pathlib import Path

from fpm_drake.fpm.validation import (
    ParameterError,
    require_range,
    shown,
)


class ScenarioError(ParameterError):
    """A scenario file or value is invalid (a ``ValueError``)."""


SAFE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]{0,99}")
"""A name that becomes a folder: letters, digits and ``_ . + -``, starting with
a letter or digit, at most 100 characters — no separator, no ``..``, never
absolute, so the folder always lies inside the output root."""


def require_safe_name(where: str, name) -> None:
    """Raises ScenarioError unless ``name`` is a :data:`SAFE_NAME`."""
    if not isinstance(name, str) or not SAFE_NAME.fullmatch(name) or ".." in name:
        raise ScenarioError(
            f"{where} must be 1-100 characters of letters, digits and _ . + - starting with "
            f"a letter or digit, without '..' (it names a folder; got {shown(name)})")


def folder_inside(root, name: str, where: str = "name") -> Path:
    """``root / name`` for a safe ``name``, checked to lie inside ``root``."""
    require_safe_name(where, name)
    root = Path(root)
    folder = root / name
    if folder.resolve().parent != root.resolve():
        raise ScenarioError(f"{where} {name!r} would leave the output folder {root}")
    return folder


WORLD_LIMIT = 1e4
"""[m] every coordinate lies within ±this (10 km): farther, the maps and the
metrics' grids would not fit in memory."""


SIZE_LIMIT = 1e3
"""[m] the largest obstacle size."""


DURATION_LIMIT = 86400.0
"""[s] the longest run (a day of simulated time)."""


SPEED_LIMIT = 100.0
"""[m/s] the fastest a moving obstacle may be."""


ANGLE_LIMIT = 100.0
"""[rad] every angle lies within ±this (16 turns): beyond, a double has too
few digits left for the fraction of a turn."""


MAX_OBSTACLES = 5000
"""The most obstacles (static and moving) a world may hold: Drake's collision
filter makes registering them quadratic (about 15 s for 5000 here)."""


OBSTACLE_GROUPS = ("cylinders", "boxes", "walls", "moving_cylinders")


def require_world_size(prefix: str, counts: dict) -> None:
    """Raises ScenarioError if the obstacle lists (group → count) hold more
    than MAX_OBSTACLES in all."""
    total = sum(counts.values())
    if total > MAX_OBSTACLES:
        listed = ", ".join(f"{count} {group}" for group, count in counts.items() if count)
        raise ScenarioError(f"{prefix} holds {total} obstacles ({listed}); at most "
                            f"{MAX_OBSTACLES} are accepted (a larger world takes too long "
                            f"to build)")


def require_coordinate(name: str, value) -> None:
    require_range(name, value, low=-WORLD_LIMIT, high=WORLD_LIMIT)


def require_point(name: str, value) -> None:
    """Raises ScenarioError unless ``value`` is a point [x, y] inside the world
    limits."""
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ScenarioError(f"{name} must be a list [x, y] of two numbers (got {shown(value)})")
    for axis, coordinate in zip("xy", value):
        require_coordinate(f"{name}.{axis}", coordinate)
