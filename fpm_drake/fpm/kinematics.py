"""Omni-wheel kinematics (paper §3.6, eqs. 21–23).

A body twist ``V_R = (v_x, v_y, ω)`` is expressed in the robot frame R
(x front, y left; v in m/s, ω in rad/s). Wheel speeds are surface speeds
[m/s], positive in each wheel's drive direction.
"""

from __future__ import annotations

import functools
import math

import numpy as np


def wheel_angles(gradient_angle: float) -> np.ndarray:
    """β_i: the angular positions of the four wheels around the centre [rad].

    Eq. (23)'s rows ``(±cos δ, ±sin δ, R)`` are ``(−sin β_i, cos β_i, R)``: the
    drive direction of a wheel at β_i driving tangentially. Hence
    β = (δ − π/2, π/2 − δ, π/2 + δ, −π/2 − δ): front-right, front-left,
    back-left, back-right.
    """
    d = gradient_angle
    return np.array([d - np.pi / 2, np.pi / 2 - d, np.pi / 2 + d, -np.pi / 2 - d])


def wheel_positions(gradient_angle: float, half_diagonal: float) -> np.ndarray:
    """(4, 2) wheel centres p_RWi in the robot frame [m]."""
    beta = wheel_angles(gradient_angle)
    return half_diagonal * np.stack([np.cos(beta), np.sin(beta)], axis=1)


@functools.lru_cache(maxsize=64)
def wheel_jacobian(gradient_angle: float, half_diagonal: float) -> np.ndarray:
    """The 4×3 matrix of eq. (23), mapping (v_x, v_y, ω) to wheel speeds (read-only)."""
    c, s, R = math.cos(gradient_angle), math.sin(gradient_angle), half_diagonal
    jacobian = np.array([[c, s, R], [-c, s, R], [-c, -s, R], [c, -s, R]])
    jacobian.setflags(write=False)
    return jacobian


@functools.lru_cache(maxsize=64)
def _wheel_jacobian_pinv(gradient_angle: float, half_diagonal: float) -> np.ndarray:
    pinv = np.linalg.pinv(wheel_jacobian(gradient_angle, half_diagonal))
    pinv.setflags(write=False)
    return pinv


def inverse_kinematics(twist_R, gradient_angle: float, half_diagonal: float) -> np.ndarray:
    """Eq. (23): wheel speeds (…, 4) [m/s] for body twists (…, 3)."""
    J = wheel_jacobian(float(gradient_angle), float(half_diagonal))
    return np.asarray(twist_R, dtype=float) @ J.T


def forward_kinematics(wheel_speeds, gradient_angle: float, half_diagonal: float) -> np.ndarray:
    """Least-squares inverse of eq. (23): body twists (…, 3) from wheel speeds (…, 4).

    For four wheels the system is over-determined; the pseudo-inverse gives the
    twist that best explains the measured speeds (exact when they are
    consistent, e.g. produced by :func:`inverse_kinematics`).
    """
    J_pinv = _wheel_jacobian_pinv(float(gradient_angle), float(half_diagonal))
    return np.asarray(wheel_speeds, dtype=float) @ J_pinv.T


def saturation_scale(wheel_speeds, max_wheel_speed: float):
    """The factor s ≥ 1 such that wheel_speeds / s respects the limit."""
    peak = np.max(np.abs(np.asarray(wheel_speeds, dtype=float)), axis=-1)
    return np.maximum(peak / max_wheel_speed, 1.0)


def saturate_twist(twist_R, gradient_angle: float, half_diagonal: float,
                   max_wheel_speed: float, active=None):
    """Scales the whole twist so that no wheel exceeds ``max_wheel_speed``.

    Clipping wheels one by one would change the direction of motion; scaling
    the twist keeps it (docs/design.md §5.3). ``active`` (wheel indices) limits the
    check to the wheels that still drive (a failed, free-rolling wheel just
    follows).

    Returns:
        (twist_R, wheel_speeds, scale): the scaled twist (…, 3), its wheel
        speeds (…, 4) and the factor (≥ 1) it was divided by.
    """
    twist_R = np.asarray(twist_R, dtype=float)
    speeds = inverse_kinematics(twist_R, gradient_angle, half_diagonal)
    scale = saturation_scale(speeds if active is None else speeds[..., active], max_wheel_speed)
    scale_b = np.asarray(scale)[..., None]
    return twist_R / scale_b, speeds / scale_b, scale


def motor_response(wheel_speeds, command, dt: float, time_constant: float,
                   max_wheel_speed: float) -> np.ndarray:
    """One step of the wheel-motor model: a first-order lag toward the command
    (clamped to the speed limit), discretised exactly over ``dt``.

    ``v ← v + (1 − e^{−dt/τ})·(clip(u, ±v_max) − v)``; τ = 0 follows at once.
    """
    target = np.minimum(np.maximum(command, -max_wheel_speed), max_wheel_speed)
    if time_constant <= 0.0:
        return target
    return wheel_speeds + (1.0 - math.exp(-dt / time_constant)) * (target - wheel_speeds)


def integrate_body_twist(X_WR, twist_R, dt: float) -> np.ndarray:
    """The pose after moving with a constant body twist for ``dt`` (exact SE(2)).

    Args:
        X_WR: (x, y, θ) [m, m, rad].
        twist_R: (v_x, v_y, ω) in the robot frame [m/s, m/s, rad/s].
    """
    x, y, theta = X_WR
    v_x, v_y, omega = twist_R
    dtheta = omega * dt
    if abs(dtheta) < 1e-9:
        a, b = dt, 0.5 * omega * dt * dt  # series of sin(ωt)/ω and (1 − cos ωt)/ω
    else:
        a, b = np.sin(dtheta) / omega, (1.0 - np.cos(dtheta)) / omega
    # Displacement in the start frame, then rotated into the world.
    d_x, d_y = a * v_x - b * v_y, b * v_x + a * v_y
    c, s = np.cos(theta), np.sin(theta)
    return np.array([x + c * d_x - s * d_y, y + s * d_x + c * d_y, theta + dtheta])


def passive_wheel_speed(wheel_speeds, failed: int, gradient_angle: float,
                        half_diagonal: float) -> float:
    """The speed of an unpowered (free-rolling) wheel ``failed`` (0-based): the
    twist that the other three wheels impose (eq. 23's three rows, solved
    exactly), projected on the failed wheel's drive direction."""
    J = wheel_jacobian(float(gradient_angle), float(half_diagonal))
    active = [i for i in range(4) if i != failed]
    twist = np.linalg.solve(J[active], np.asarray(wheel_speeds, dtype=float)[active])
    return float(J[failed] @ twist)
