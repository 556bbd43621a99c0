"""Omni-wheel kinematics (eqs. 21–23)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fpm_drake.fpm.kinematics import (
    forward_kinematics,
    inverse_kinematics,
    max_body_speed,
    saturate_twist,
    wheel_angles,
    wheel_jacobian,
    wheel_positions,
    wheel_rows,
)

pytestmark = pytest.mark.fast

twists = st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-5, 5))
layouts = st.tuples(st.floats(0.05, 1.5), st.floats(0.05, 1.0))


@settings(max_examples=200, deadline=None)
@given(twist=twists, layout=layouts)
def test_forward_inverts_inverse(twist, layout):
    J = wheel_jacobian(*layout)
    speeds = inverse_kinematics(np.asarray(twist), J)
    np.testing.assert_allclose(forward_kinematics(speeds, J), twist, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(twist=twists, layout=layouts)
def test_eq23_is_rigid_body_velocity_along_each_drive_direction(twist, layout):
    """Independent derivation: a wheel at p drives along the tangent
    t = (−sin β, cos β); its speed is (v + ω × p)·t."""
    delta, radius = layout
    v_x, v_y, omega = twist
    p = wheel_positions(delta, radius)
    beta = wheel_angles(delta)
    tangent = np.stack([-np.sin(beta), np.cos(beta)], axis=1)
    point_velocity = np.stack([v_x - omega * p[:, 1], v_y + omega * p[:, 0]], axis=1)
    expected = np.sum(point_velocity * tangent, axis=1)
    np.testing.assert_allclose(inverse_kinematics(np.asarray(twist), wheel_jacobian(delta, radius)),
                               expected, atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(twist=twists, layout=layouts, limit=st.floats(0.1, 2.0))
def test_saturation_scales_the_whole_twist(twist, layout, limit):
    J = wheel_jacobian(*layout)
    twist = np.asarray(twist)
    scaled, speeds, scale = saturate_twist(twist, J, limit)
    assert np.max(np.abs(speeds)) <= limit * (1 + 1e-12)
    assert scale >= 1.0
    np.testing.assert_allclose(scaled * scale, twist, atol=1e-12)  # same direction
    np.testing.assert_allclose(inverse_kinematics(scaled, J), speeds, atol=1e-12)
    if np.max(np.abs(inverse_kinematics(twist, J))) <= limit:
        np.testing.assert_allclose(scaled, twist)


def test_paper_layout_rows():
    delta = math.pi / 8
    speeds = inverse_kinematics(np.array([1.0, 0.0, 0.0]), wheel_jacobian(delta, 0.38))
    np.testing.assert_allclose(speeds, [math.cos(delta), -math.cos(delta), -math.cos(delta),
                                        math.cos(delta)])
    spin = inverse_kinematics(np.array([0.0, 0.0, 2.0]), wheel_jacobian(delta, 0.38))
    np.testing.assert_allclose(spin, 0.76)


# Any layout (wheel_rows): three omni wheels, mecanum wheels.

def kiwi(radius: float = 0.3):
    """Three omni wheels at 90°, 210°, 330°, axles radial (a "kiwi" drive)."""
    beta = np.radians([90.0, 210.0, 330.0])
    positions = radius * np.stack([np.cos(beta), np.sin(beta)], axis=1)
    return positions, positions / radius, np.full(3, math.pi / 2)


def mecanum(half_length: float = 0.2, half_width: float = 0.55):
    """Four mecanum wheels FL, FR, RL, RR at (±l_x, ±l_y), axles along −y
    (positive speed drives forward), rollers mounted the standard way."""
    lx, ly = half_length, half_width
    positions = np.array([[lx, ly], [lx, -ly], [-lx, ly], [-lx, -ly]])
    rollers = np.array([1, -1, -1, 1]) * math.pi / 4
    return positions, np.tile([0.0, -1.0], (4, 1)), rollers


def test_three_omni_wheels_by_hand():
    """Each row is (−sin β, cos β, L): the tangential drive of a kiwi base."""
    J = wheel_rows(*kiwi(0.3))
    beta = np.radians([90.0, 210.0, 330.0])
    np.testing.assert_allclose(J, np.column_stack([-np.sin(beta), np.cos(beta),
                                                   np.full(3, 0.3)]), atol=1e-12)
    # Straight ahead: the front wheel (at 90°, driving along −x) runs
    # backwards at full speed, the two others forwards at half.
    np.testing.assert_allclose(inverse_kinematics([1.0, 0.0, 0.0], J), [-1.0, 0.5, 0.5],
                               atol=1e-12)


def test_mecanum_wheels_by_hand():
    """The textbook mecanum rows: FL (1, −1, −(l_x + l_y)), FR (1, 1, l_x + l_y),
    RL (1, 1, −(l_x + l_y)), RR (1, −1, l_x + l_y)."""
    J = wheel_rows(*mecanum(0.2, 0.55))
    k = 0.75
    np.testing.assert_allclose(J, [[1, -1, -k], [1, 1, k], [1, 1, -k], [1, -1, k]], atol=1e-12)
    # Sideways to the left: the wheels of each diagonal turn together.
    np.testing.assert_allclose(inverse_kinematics([0.0, 1.0, 0.0], J), [-1, 1, 1, -1],
                               atol=1e-12)


def test_the_paper_layout_is_eq_23_through_wheel_rows():
    delta, radius = math.pi / 8, 0.38
    positions = wheel_positions(delta, radius)
    J = wheel_rows(positions, positions / radius, np.full(4, math.pi / 2))
    np.testing.assert_allclose(J, wheel_jacobian(delta, radius), atol=1e-12)


@st.composite
def layouts_any(draw):
    """Three to six wheels at random places (0.1–1 m out), axles and rollers
    (omni, or mecanum either way), redrawn until holonomic (rank 3)."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = int(rng.integers(3, 7))
    while True:
        place, axle = rng.uniform(0.0, 2 * math.pi, (2, n))
        distance = rng.uniform(0.1, 1.0, n)
        J = wheel_rows(distance[:, None] * np.stack([np.cos(place), np.sin(place)], axis=1),
                       np.stack([np.cos(axle), np.sin(axle)], axis=1),
                       rng.choice([math.pi / 2, math.pi / 4, -math.pi / 4], n))
        if np.linalg.svd(J, compute_uv=False)[-1] > 0.05:
            return J


@settings(max_examples=200, deadline=None)
@given(twist=twists, J=layouts_any())
def test_any_layout_forward_inverts_inverse(twist, J):
    speeds = inverse_kinematics(np.asarray(twist), J)
    np.testing.assert_allclose(forward_kinematics(speeds, J), twist, atol=1e-8)


@settings(max_examples=100, deadline=None)
@given(twist=twists, J=layouts_any(), limit=st.floats(0.1, 2.0))
def test_any_layout_saturation_keeps_the_direction(twist, J, limit):
    twist = np.asarray(twist)
    scaled, speeds, scale = saturate_twist(twist, J, limit)
    assert np.max(np.abs(speeds)) <= limit * (1 + 1e-12)
    np.testing.assert_allclose(scaled * scale, twist, atol=1e-12)


@pytest.mark.parametrize("layout", [kiwi(0.3), mecanum(0.2, 0.55)])
def test_the_fastest_translation_is_a_vertex_of_the_wheel_polygon(layout):
    """max_body_speed: no direction is faster, and some direction reaches it."""
    J = wheel_rows(*layout)
    fastest = max_body_speed(J, 1.0)
    directions = np.linspace(0.0, 2 * math.pi, 3601)
    units = np.column_stack([np.cos(directions), np.sin(directions), np.zeros_like(directions)])
    reach = 1.0 / np.max(np.abs(units @ J.T), axis=1)  # speed at the wheel limit
    assert reach.max() <= fastest * (1 + 1e-9)
    assert reach.max() >= fastest * (1 - 1e-4)
