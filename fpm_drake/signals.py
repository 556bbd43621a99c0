"""The named vectors that flow between the systems, one place for their slots.

Each is a field tuple and a :func:`pydrake.common.containers.namedview` of it
(the fields of the vectors a control step reads and writes are those of
:mod:`fpm_drake.fpm.commands`, where they are documented):
systems read and write these vectors by name (``state.theta``,
``command.phi_out``), and the trajectory log derives its column names from the
same tuples (:data:`fpm_drake.simulation.LOG_CHANNELS`).
"""

import functools

import numpy as np
from pydrake.common.containers import namedview

from fpm_drake.fpm import commands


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


ROBOT_STATE = commands.RobotState._fields
RobotState = namedview("RobotState", ROBOT_STATE)

GOAL = commands.Goal._fields
Goal = namedview("Goal", GOAL)

WHEEL_SPEEDS = commands.WheelSpeeds._fields
WheelSpeeds = namedview("WheelSpeeds", WHEEL_SPEEDS)


def wheel_speed_names(num_wheels: int) -> tuple:
    """The wheel-speed fields of a robot with ``num_wheels`` wheels (the
    paper's four: :data:`WHEEL_SPEEDS`), in its model's wheel order."""
    return tuple(f"wheel_{i + 1}" for i in range(num_wheels))

TWIST = commands.Twist._fields
Twist = namedview("Twist", TWIST)

TRANSLATIONAL_COMMAND = commands.TranslationalCommand._fields
TranslationalCommand = namedview("TranslationalCommand", TRANSLATIONAL_COMMAND)

ROTATIONAL_COMMAND = commands.RotationalCommand._fields
RotationalCommand = namedview("RotationalCommand", ROTATIONAL_COMMAND)

SAFETY_STATUS = commands.SafetyStatus._fields
SafetyStatus = namedview("SafetyStatus", SAFETY_STATUS)

ACTUATOR_STATUS = commands.ActuatorStatus._fields
ActuatorStatus = namedview("ActuatorStatus", ACTUATOR_STATUS)

CLOSEST = ("clearance", "u_x", "u_y")
"""The clearance monitor's ``closest``: the minimum signed distance body ↔
world [m] and the unit vector (world frame) from the robot toward the nearest
geometry."""
Closest = namedview("Closest", CLOSEST)

ALIGNMENT_STATUS = commands.AlignmentStatus._fields
AlignmentStatus = namedview("AlignmentStatus", ALIGNMENT_STATUS)

GUIDANCE_STATUS = commands.GuidanceStatus._fields
GuidanceStatus = namedview("GuidanceStatus", GUIDANCE_STATUS)
