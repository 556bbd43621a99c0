"""The vectors one control step reads and writes, by name: the one source of
their slots.

Each is a :class:`typing.NamedTuple` whose fields default to 0; the step reads
a held vector as ``TranslationalCommand(*vector)`` and writes one as
``as_vector(TranslationalCommand(v_x=…))``. :mod:`fpm_drake.signals` makes the
Drake ports' named vectors and the log's columns from the same fields.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


def as_vector(values: tuple) -> np.ndarray:
    """A named tuple as the float vector of its fields, in order."""
    return np.array(values, dtype=float)


class RobotState(NamedTuple):
    """A robot's planar state, world frame: position [m], heading θ [rad] and
    the world-frame twist [m/s, m/s, rad/s]."""

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    v_x: float = 0.0
    v_y: float = 0.0
    omega: float = 0.0


class Goal(NamedTuple):
    """A goal pose [m, m, rad], world frame."""

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0


class WheelSpeeds(NamedTuple):
    """Wheel surface speeds [m/s] in eq. (23)'s order: front-right, front-left,
    back-left, back-right."""

    wheel_1: float = 0.0
    wheel_2: float = 0.0
    wheel_3: float = 0.0
    wheel_4: float = 0.0


class Twist(NamedTuple):
    """A body twist in the robot frame R [m/s, m/s, rad/s]."""

    v_x: float = 0.0
    v_y: float = 0.0
    omega: float = 0.0


class TranslationalCommand(NamedTuple):
    """The held translational command: (v_x, v_y) [m/s] and φ_out in the robot
    frame, v_out of eq. (15) [m/s], and the direction of motion θ + φ_out in
    the world frame (NaN before the first decision)."""

    v_x: float = 0.0
    v_y: float = 0.0
    phi_out: float = 0.0
    v_out: float = 0.0
    direction: float = 0.0


class RotationalCommand(NamedTuple):
    """The held rotational command: ω [rad/s], φ_ori (robot frame), the target
    orientation θ + φ_ori and the desired heading of μ_g^r, both in the world
    frame [rad] (target NaN before the first decision)."""

    omega: float = 0.0
    phi_ori: float = 0.0
    target_heading: float = 0.0
    desired_heading: float = 0.0


class SafetyStatus(NamedTuple):
    """The governor's status code (:data:`fpm_drake.fpm.safety.STATUS_NAMES`)
    and the factor applied to the command."""

    status: float = 0.0
    scale: float = 0.0


class ActuatorStatus(NamedTuple):
    """The wheel found seized (1–4, 0 none) and the response (0 none, 2
    stopped)."""

    failed_wheel: float = 0.0
    response: float = 0.0


class AlignmentStatus(NamedTuple):
    """Passage alignment (:mod:`fpm_drake.fpm.passage`): 1 while aligning, the
    committed side (+1 counter-clockwise, −1, 0), the narrow outline's best
    direction and the aligned target heading, world frame [rad] (NaN when there
    is none), and where the robot was when the mode began [m]."""

    aligning: float = 0.0
    side: float = 0.0
    narrow_direction: float = 0.0
    target_heading: float = 0.0
    entry_x: float = 0.0
    entry_y: float = 0.0


class GuidanceStatus(NamedTuple):
    """The path guidance's status: 1 with a path, the path length still ahead
    [m] (−1 without a path), the number of plans made and of penalised places,
    and how much replans have added to the remaining path where the robot
    stood [m] (what the map showed since: neither progress nor a lack of it)."""

    has_path: float = 0.0
    remaining: float = 0.0
    replans: float = 0.0
    penalties: float = 0.0
    news: float = 0.0
