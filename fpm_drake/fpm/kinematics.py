"""Wheel kinematics: eq. (23) of the paper (§3.6, eqs. 21–23) for its four
omni wheels, and the same rows for any layout of omni and mecanum wheels
(:func:`wheel_rows`).

A body twist ``V_R = (v_x, v_y, ω)`` is expressed in the robot frame R
(x front, y left; v in m/s, ω in rad/s). Wheel speeds are surface speeds
[m/s], positive in each wheel's drive direction.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from fpm_drake.fpm.backend import kernel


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


def wheel_rows(positions_R, axles_R, roller_angles) -> np.ndarray:
    """The (n, 3) wheel Jacobian of any holonomic layout of omni and mecanum
    wheels (read-only): row i maps a body twist to wheel i's surface speed.

    Wheel i touches the floor at p_i (``positions_R``, (n, 2) [m], frame R)
    and its axle points along a_i (``axles_R``, (n, 2), unit). A positive
    wheel speed drives its contact point along d_i = ẑ × a_i. Its rollers'
    axles make the angle γ_i (``roller_angles`` [rad]) with the wheel's axle:
    π/2 for an omni wheel (rollers along d_i), ±π/4 for a mecanum wheel. A
    roller rolls freely across its own axle l_i = cos γ_i·a_i + sin γ_i·d_i but
    cannot slip along it, so the contact point's velocity v + ω × p_i and the
    wheel's own d_i·u_i agree along l_i:
    ``u_i = (l_i·v + ω (p_i × l_i)) / (l_i·d_i)``. For omni wheels at
    β_i = δ ∓ π/2, π/2 ± δ this is eq. (23)'s matrix."""
    p = np.asarray(positions_R, dtype=float).reshape(-1, 2)
    a = np.asarray(axles_R, dtype=float).reshape(-1, 2)
    a = a / np.hypot(a[:, 0], a[:, 1])[:, None]
    d = np.stack([-a[:, 1], a[:, 0]], axis=1)  # ẑ × a
    gamma = np.asarray(roller_angles, dtype=float).reshape(-1)
    l_dir = np.cos(gamma)[:, None] * a + np.sin(gamma)[:, None] * d
    along = np.sin(gamma)  # l·d
    rows = np.column_stack([l_dir[:, 0], l_dir[:, 1],
                            p[:, 0] * l_dir[:, 1] - p[:, 1] * l_dir[:, 0]]) / along[:, None]
    rows.setflags(write=False)
    return rows


_PSEUDO_INVERSES: dict = {}


def _pseudo_inverse(jacobian: np.ndarray) -> np.ndarray:
    """The cached least-squares inverse (3, n) of a wheel Jacobian (read-only)."""
    key = (jacobian.shape, jacobian.tobytes())
    pinv = _PSEUDO_INVERSES.get(key)
    if pinv is None:
        pinv = np.linalg.pinv(jacobian)
        pinv.setflags(write=False)
        if len(_PSEUDO_INVERSES) < 64:
            _PSEUDO_INVERSES[key] = pinv
    return pinv


def inverse_kinematics(twist_R, jacobian) -> np.ndarray:
    """Wheel speeds (…, n) [m/s] for body twists (…, 3): eq. (23) with its
    matrix, or any layout's (:func:`wheel_rows`)."""
    return np.asarray(twist_R, dtype=float) @ np.asarray(jacobian).T


def forward_kinematics(wheel_speeds, jacobian) -> np.ndarray:
    """Least-squares inverse of :func:`inverse_kinematics`: body twists (…, 3)
    from wheel speeds (…, n).

    For more than three wheels the system is over-determined; the
    pseudo-inverse gives the twist that best explains the measured speeds
    (exact when they are consistent, e.g. produced by
    :func:`inverse_kinematics`).
    """
    J_pinv = _pseudo_inverse(np.asarray(jacobian, dtype=float))
    return np.asarray(wheel_speeds, dtype=float) @ J_pinv.T


def max_body_speed(jacobian, max_wheel_speed: float) -> float:
    """[m/s] the fastest translation the wheels allow in any direction: the
    farthest vertex of the polygon ``|J_i[:2]·v| ≤ max_wheel_speed``."""
    rows = np.asarray(jacobian, dtype=float)[:, :2]
    best = 0.0
    for i in range(len(rows)):
        for j in range(i + 1, len(rows)):
            matrix = np.array([rows[i], rows[j]])
            if abs(np.linalg.det(matrix)) < 1e-12:
                continue
            for signs in ((1, 1), (1, -1)):
                v = np.linalg.solve(matrix, max_wheel_speed * np.array(signs, float))
                if np.all(np.abs(rows @ v) <= max_wheel_speed * (1 + 1e-9)):
                    best = max(best, float(np.hypot(*v)))
    return best


def max_turn_rate(jacobian, max_wheel_speed: float) -> float:
    """[rad/s] the fastest turn in place the wheels allow."""
    return max_wheel_speed / float(np.max(np.abs(np.asarray(jacobian, dtype=float)[:, 2])))


def saturation_scale(wheel_speeds, max_wheel_speed: float):
    """The factor s ≥ 1 such that wheel_speeds / s respects the limit."""
    peak = np.max(np.abs(np.asarray(wheel_speeds, dtype=float)), axis=-1)
    return np.maximum(peak / max_wheel_speed, 1.0)


def saturate_twist(twist_R, jacobian, max_wheel_speed: float, active=None):
    """Scales the whole twist so that no wheel exceeds ``max_wheel_speed``.

    Clipping wheels one by one would change the direction of motion; scaling
    the twist keeps it (docs/design.md §5.3). ``active`` (wheel indices) limits the
    check to the wheels that still drive (a failed, free-rolling wheel just
    follows).

    Returns:
        (twist_R, wheel_speeds, scale): the scaled twist (…, 3), its wheel
        speeds (…, n) and the factor (≥ 1) it was divided by.
    """
    twist_R = np.asarray(twist_R, dtype=float)
    speeds = inverse_kinematics(twist_R, jacobian)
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


@dataclass(frozen=True)
class TrackingLaw:
    """What the base's velocity-tracking force law (:func:`tracking_force`)
    reads from the plant and the drive's config, once.

    Attributes:
        forward: the 3 rows of eq. (23)'s least-squares inverse (one entry
            per wheel): motor speeds → body twist.
        theta_index: θ's index in the plant state.
        velocity_index: v_x's index in the plant state (v_y and ω follow).
        force_index: the base's first generalized velocity (y and yaw follow).
        wheel_indices: per wheel, (its joint's generalized velocity, that
            velocity's index in the plant state).
        num_velocities: the plant's nv.
        mass, inertia: [kg], [kg m²] the robot's, yaw about the chassis origin.
        time_constant: [s] τ of the tracking.
        max_force, max_torque: [N], [N m] the limits on the xy force and the yaw torque.
        wheel_gain: [N m s] the wheel joints' spin gain (their inertia over τ).
        wheel_radius: [m].
    """

    forward: tuple
    theta_index: int
    velocity_index: int
    force_index: int
    wheel_indices: tuple
    num_velocities: int
    mass: float
    inertia: float
    time_constant: float
    max_force: float
    max_torque: float
    wheel_gain: float
    wheel_radius: float


@kernel
def tracking_force(law: TrackingLaw, state, motor_speeds) -> np.ndarray:
    """The generalized force (nv) that makes the base follow its motors.

    The motors' speeds give the body twist by forward kinematics (eq. 23's
    least-squares inverse), rotated into the world; the force on the
    PlanarJoint's coordinates is ``M·((v_des − v)/τ + ω × v_des)`` (the
    second term feeds forward the turning of the desired world velocity; its
    norm limited to ``max_force``), the yaw torque ``I/τ·(ω_des − ω)``
    (limited to ``max_torque``); each wheel joint is driven toward its
    motor's spin ``u/r``. Every other entry is 0. Plain floats, summed left
    to right: the law runs after every plant step."""
    x = np.asarray(state, dtype=float).tolist()
    motors = np.asarray(motor_speeds, dtype=float).tolist()
    twist = []
    for row in law.forward:
        total = 0.0
        for a, m in zip(row, motors):
            total += a * m
        twist.append(total)
    v_x, v_y, omega = twist
    c, s = math.cos(x[law.theta_index]), math.sin(x[law.theta_index])
    desired_x, desired_y = c * v_x - s * v_y, s * v_x + c * v_y
    k, tau, limit = law.velocity_index, law.time_constant, law.max_force
    f_x = law.mass * ((desired_x - x[k]) / tau - omega * desired_y)
    f_y = law.mass * ((desired_y - x[k + 1]) / tau + omega * desired_x)
    norm = math.hypot(f_x, f_y)
    if norm > limit:
        f_x, f_y = f_x * limit / norm, f_y * limit / norm
    torque = min(max(law.inertia / tau * (omega - x[k + 2]), -law.max_torque), law.max_torque)
    generalized = [0.0] * law.num_velocities
    generalized[law.force_index:law.force_index + 3] = (f_x, f_y, torque)
    for (index, in_state), motor in zip(law.wheel_indices, motors):
        generalized[index] = law.wheel_gain * (motor / law.wheel_radius - x[in_state])
    return np.array(generalized)


def integrate_body_twist(X_WR, twist_R, dt: float) -> np.ndarray:
    """The pose after moving with a constant body twist for ``dt`` (exact SE(2)).

    Args:
        X_WR: (x, y, θ) [m, m, rad].
        twist_R: (v_x, v_y, ω) in the robot frame [m/s, m/s, rad/s].
    """
    # Scalars as Python floats: math's sin and cos are the C library's, as
    # numpy's float64 ones are here, at a tenth of a numpy scalar call.
    x, y, theta = map(float, X_WR)
    v_x, v_y, omega = map(float, twist_R)
    dtheta = omega * dt
    if abs(dtheta) < 1e-9:
        a, b = dt, 0.5 * omega * dt * dt  # series of sin(ωt)/ω and (1 − cos ωt)/ω
    else:
        a, b = math.sin(dtheta) / omega, (1.0 - math.cos(dtheta)) / omega
    # Displacement in the start frame, then rotated into the world.
    d_x, d_y = a * v_x - b * v_y, b * v_x + a * v_y
    c, s = math.cos(theta), math.sin(theta)
    return np.array([x + c * d_x - s * d_y, y + s * d_x + c * d_y, theta + dtheta])


def passive_wheel_speed(wheel_speeds, failed: int, jacobian) -> float:
    """The speed of an unpowered (free-rolling) wheel ``failed`` (0-based): the
    twist that the other wheels impose (their rows, solved in the least-squares
    sense, exactly for three), projected on the failed wheel's row."""
    J = np.asarray(jacobian, dtype=float)
    active = [i for i in range(len(J)) if i != failed]
    speeds = np.asarray(wheel_speeds, dtype=float)[active]
    if len(active) == 3:
        twist = np.linalg.solve(J[active], speeds)
    else:
        twist = np.linalg.lstsq(J[active], speeds, rcond=None)[0]
    return float(J[failed] @ twist)
