"""The wheels' part of a control step: eq. (23) with saturation, and the
seized-wheel check (docs/design.md §5.3, §8.4).

:func:`wheel_step` turns the step's twist into wheel speeds
(:func:`fpm_drake.fpm.kinematics.saturate_twist`: the whole twist scaled down
when a wheel would exceed its limit) after checking the wheels: a wheel that
stood still at two steps in a row while the motor model
(:func:`fpm_drake.fpm.kinematics.motor_response`) says it should turn is
seized, and stops the robot, which then makes only evasive moves along that
wheel's rollers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fpm_drake.fpm.backend import kernel
from fpm_drake.fpm.kinematics import motor_response, saturate_twist

SEIZED_SPEED = 0.01
"""[m/s] a wheel measured slower than this ..."""
SEIZED_TURNING = 0.05
"""[m/s] ... while the motor model says it should turn faster than this (under
the last command and the one before, either way), at two control steps with
no step between at which it was measured turning, is seized."""
STOPPED = 2
"""The response to a seized wheel (:data:`fpm_drake.signals.ACTUATOR_STATUS`)."""
ROLLER_TOLERANCE = 1e-9
"""[m/s] a roller move keeps the seized wheel still: its speed at most this."""


@dataclass(frozen=True)
class WheelStep:
    """What :func:`wheel_step` decides.

    Attributes:
        twist: (3,) the twist after saturation, robot frame.
        wheel_speeds: (n,) [m/s] eq. (23)'s wheel speeds for it.
        scale: (≥ 1) how much the twist was scaled down.
        failed_wheel: the seized wheel, 1-based (0: none).
        response: :data:`STOPPED` once a wheel is found seized, else 0.
        suspect_counts: (n,) per wheel, steps in a row it stood while it
            should turn.
    """

    twist: np.ndarray
    wheel_speeds: np.ndarray
    scale: float
    failed_wheel: int
    response: int
    suspect_counts: np.ndarray


@kernel
def wheel_step(jacobian, max_wheel_speed: float, control_period: float,
               motor_time_constant: float, now: float, failed_wheel: int, response: int,
               suspect_counts, last_measured, last_command, command_before_last, measured,
               twist_R, roller_move: bool = False) -> WheelStep:
    """Eq. (23) with saturation for the step's ``twist_R`` (v_x, v_y, ω),
    after the seized-wheel check.

    The check runs while no wheel has failed, after the first period, where
    a wheel is suspect or measured standing (``measured`` [m/s]): the motor
    model over one period from ``last_measured`` under ``last_command`` and
    ``command_before_last`` (the measurement may lag the command by a step,
    so a wheel is suspect only if both would have turned it), with the
    drive's lag ``motor_time_constant`` [s]. A wheel measured turning is
    cleared; one suspect at two steps is seized (``failed_wheel``, the
    first of the most suspect) and the robot stops (``response``). A robot
    stopped at an earlier step makes only a roller move (``roller_move``:
    ``twist_R`` is one, with no rotation) that leaves the seized wheel
    still; the seized wheel, free-rolling, is left out of the saturation.
    """
    failed, response = int(failed_wheel), int(response)
    suspects = np.array(suspect_counts, dtype=float)
    measured = np.asarray(measured, dtype=float)
    if (failed == 0 and now > control_period
            and (suspects.any() or np.abs(measured).min() < SEIZED_SPEED)):
        predicted = [motor_response(np.asarray(last_measured, dtype=float),
                                    np.array(command, dtype=float), control_period,
                                    motor_time_constant, max_wheel_speed)
                     for command in (last_command, command_before_last)]
        seized = ((np.abs(measured) < SEIZED_SPEED)
                  & (np.minimum(np.abs(predicted[0]), np.abs(predicted[1])) > SEIZED_TURNING))
        # Only a wheel measured turning is cleared: a step at which the
        # model expects it to stand tells nothing, and must not reset the
        # count (a seized wheel under a command that stops every third
        # step would never be caught).
        suspects = np.where(seized, suspects + 1,
                            np.where(np.abs(measured) >= SEIZED_SPEED, 0.0, suspects))
        if suspects.max() >= 2:
            failed, response = int(np.argmax(suspects)) + 1, STOPPED
    v_x, v_y, omega = map(float, twist_R)
    if response != STOPPED:
        twist = np.array([v_x, v_y, omega])
    else:
        twist = np.zeros(3)
        if roller_move:  # set only for a robot stopped at an earlier step
            move = np.array([v_x, v_y, 0.0])
            if abs(float(jacobian[failed - 1] @ move)) <= ROLLER_TOLERANCE:
                twist = move
    active = None if failed == 0 else [i for i in range(len(jacobian)) if i != failed - 1]
    twist, speeds, scale = saturate_twist(twist, jacobian, max_wheel_speed, active)
    return WheelStep(twist, speeds, float(scale), failed, response, suspects)
