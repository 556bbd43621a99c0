"""The named vectors that flow between the systems, one place for their slots.

Each is a field tuple and a :func:`pydrake.common.containers.namedview` of it:
systems read and write these vectors by name (``state.theta``,
``command.phi_out``), and the trajectory log derives its column names from the
same tuples (:data:`fpm_drake.simulation.LOG_CHANNELS`).
"""

import functools

import numpy as np
from pydrake.common.containers import namedview


@functools.cache
def _slots(view) -> dict:
    return {name: index for index, name in enumerate(view.get_fields())}


def make_vector(view, **values):
    """A float vector of the namedview ``view`` with the given fields set (the
    others 0): ``make_vector(SafetyStatus, status=0.0, scale=1.0)``."""
    slots = _slots(view)
    vector = [0.0] * len(slots)
    for name, value in values.items():
        if name not in slots:
            unknown = sorted(set(values) - set(slots))
            raise KeyError(f"{view.__name__} has no field(s) {unknown}")
        vector[slots[name]] = value
    return view(np.array(vector, dtype=float))


ROBOT_STATE = ("x", "y", "theta", "v_x", "v_y", "omega")
"""A robot's planar state, world frame: position [m], heading θ [rad] and the
world-frame twist [m/s, m/s, rad/s]."""
RobotState = namedview("RobotState", ROBOT_STATE)

GOAL = ("x", "y", "theta")
"""A goal pose [m, m, rad], world frame."""
Goal = namedview("Goal", GOAL)

WHEEL_SPEEDS = ("wheel_1", "wheel_2", "wheel_3", "wheel_4")
"""Wheel surface speeds [m/s] in eq. (23)'s order: front-right, front-left,
back-left, back-right."""
WheelSpeeds = namedview("WheelSpeeds", WHEEL_SPEEDS)

TWIST = ("v_x", "v_y", "omega")
"""A body twist in the robot frame R [m/s, m/s, rad/s]."""
Twist = namedview("Twist", TWIST)

TRANSLATIONAL_COMMAND = ("v_x", "v_y", "phi_out", "v_out", "direction")
"""The translational controller's held ``command``: (v_x, v_y) [m/s] and φ_out
in the robot frame, v_out of eq. (15) [m/s], and the direction of motion
θ + φ_out in the world frame (NaN before the first decision)."""
TranslationalCommand = namedview("TranslationalCommand", TRANSLATIONAL_COMMAND)

ROTATIONAL_COMMAND = ("omega", "phi_ori", "target_heading", "desired_heading")
"""The rotational controller's held ``command``: ω [rad/s], φ_ori (robot
frame), the target orientation θ + φ_ori and the desired heading of μ_g^r,
both in the world frame [rad] (target NaN before the first decision)."""
RotationalCommand = namedview("RotationalCommand", ROTATIONAL_COMMAND)

SAFETY_STATUS = ("status", "scale")
"""The controllers' held ``safety``: the governor's status code
(:data:`fpm_drake.fpm.safety.STATUS_NAMES`) and the factor applied to the
command."""
SafetyStatus = namedview("SafetyStatus", SAFETY_STATUS)

ACTUATOR_STATUS = ("failed_wheel", "response")
"""The IK's held ``actuator_status``: the wheel found seized (1–4, 0 none) and
the response (0 none, 2 stopped)."""
ActuatorStatus = namedview("ActuatorStatus", ACTUATOR_STATUS)

CLOSEST = ("clearance", "u_x", "u_y")
"""The clearance monitor's ``closest``: the minimum signed distance body ↔
world [m] and the unit vector (world frame) from the robot toward the nearest
geometry."""
Closest = namedview("Closest", CLOSEST)

ALIGNMENT_STATUS = ("aligning", "side", "narrow_direction", "target_heading", "entry_x",
                    "entry_y")
"""The rotational controller's passage alignment (:mod:`fpm_drake.fpm.passage`):
1 while aligning, the committed side (+1 counter-clockwise, −1, 0), the
narrow outline's best direction and the aligned target heading, world frame
[rad] (NaN when there is none), and where the robot was when the mode began
[m]."""
AlignmentStatus = namedview("AlignmentStatus", ALIGNMENT_STATUS)

GUIDANCE_STATUS = ("has_path", "remaining", "replans", "penalties", "news")
"""The path guidance's ``status``: 1 with a path, the path length still ahead
[m] (−1 without a path), the number of plans made and of penalised places, and
how much replans have added to the remaining path where the robot stood [m]
(what the map showed since: neither progress nor a lack of it)."""
GuidanceStatus = namedview("GuidanceStatus", GUIDANCE_STATUS)
