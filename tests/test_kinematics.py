"""Omni-wheel kinematics (eqs. 21–23)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fpm_drake.fpm.kinematics import (
    forward_kinematics,
    inverse_kinematics,
    saturate_twist,
    wheel_angles,
    wheel_positions,
)

pytestmark = pytest.mark.fast

twists = st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-5, 5))
layouts = st.tuples(st.floats(0.05, 1.5), st.floats(0.05, 1.0))


@settings(max_examples=200, deadline=None)
@given(twist=twists, layout=layouts)
def test_forward_inverts_inverse(twist, layout):
    delta, radius = layout
    speeds = inverse_kinematics(np.asarray(twist), delta, radius)
    np.testing.assert_allclose(forward_kinematics(speeds, delta, radius), twist, atol=1e-9)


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
    np.testing.assert_allclose(inverse_kinematics(np.asarray(twist), delta, radius), expected,
                               atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(twist=twists, layout=layouts, limit=st.floats(0.1, 2.0))
def test_saturation_scales_the_whole_twist(twist, layout, limit):
    delta, radius = layout
    twist = np.asarray(twist)
    scaled, speeds, scale = saturate_twist(twist, delta, radius, limit)
    assert np.max(np.abs(speeds)) <= limit * (1 + 1e-12)
    assert scale >= 1.0
    np.testing.assert_allclose(scaled * scale, twist, atol=1e-12)  # same direction
    np.testing.assert_allclose(inverse_kinematics(scaled, delta, radius), speeds, atol=1e-12)
    if np.max(np.abs(inverse_kinematics(twist, delta, radius))) <= limit:
        np.testing.assert_allclose(scaled, twist)


def test_paper_layout_rows():
    delta = math.pi / 8
    speeds = inverse_kinematics(np.array([1.0, 0.0, 0.0]), delta, 0.38)
    np.testing.assert_allclose(speeds, [math.cos(delta), -math.cos(delta), -math.cos(delta),
                                        math.cos(delta)])
    spin = inverse_kinematics(np.array([0.0, 0.0, 2.0]), delta, 0.38)
    np.testing.assert_allclose(spin, 0.76)
