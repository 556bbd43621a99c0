"""Capsule contour l(φ) (eqs. 1–3) and the capsule fit."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fpm_drake.fpm.capsule import (
    Capsule,
    capsule_contains,
    capsule_contour,
    capsule_contour_paper,
    capsule_signed_distance,
    fit_capsule,
)
from fpm_drake.fpm.directions import ccw_to_paper_contour_angle, direction_grid

pytestmark = pytest.mark.fast


def ray_exit_distance_oracle(capsule: Capsule, psi: np.ndarray) -> np.ndarray:
    """Independent ray–capsule intersection: the capsule is the union of the
    rectangle [−Ca, Ca] × [−CR, CL] and two discs; for a ray from a point of
    a convex union, the boundary is where it leaves the last component."""
    u = np.stack([np.cos(psi), np.sin(psi)], axis=-1)
    u[np.abs(u) < 1e-300] = 0.0
    exits = []
    for centre_y in (capsule.left, -capsule.right):
        b = u[:, 1] * centre_y
        c = centre_y**2 - capsule.radius**2
        disc = b**2 - c
        t = np.where(disc >= 0, b + np.sqrt(np.maximum(disc, 0)), -np.inf)
        exits.append(t)
    with np.errstate(divide="ignore", over="ignore"):
        tx = np.where(u[:, 0] != 0, capsule.radius / np.abs(u[:, 0]), np.inf)
        ty = np.where(u[:, 1] > 0, capsule.left / np.where(u[:, 1] > 0, u[:, 1], 1),
                      np.where(u[:, 1] < 0, capsule.right / np.where(u[:, 1] < 0, -u[:, 1], 1),
                               np.inf))
    exits.append(np.minimum(tx, ty))
    return np.max(exits, axis=0)


capsules = st.builds(
    Capsule,
    radius=st.floats(0.01, 2.0),
    left=st.floats(0.0, 2.0),
    right=st.floats(0.0, 2.0),
)


@settings(max_examples=300, deadline=None)
@given(capsule=capsules, psi=st.lists(st.floats(-math.pi, math.pi), min_size=1, max_size=50))
def test_contour_matches_independent_ray_intersection(capsule, psi):
    psi = np.asarray(psi)
    np.testing.assert_allclose(capsule_contour(capsule, psi),
                               ray_exit_distance_oracle(capsule, psi), rtol=0, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(capsule=capsules)
def test_contour_points_lie_on_the_boundary(capsule):
    psi = direction_grid(720)
    length = capsule_contour(capsule, psi)
    points = length[:, None] * np.stack([np.cos(psi), np.sin(psi)], axis=1)
    np.testing.assert_allclose(capsule_signed_distance(capsule, points), 0.0, atol=1e-9)


def test_paper_angle_convention():
    # φ is measured clockwise from the back: φ = 0 is the back, φ = π/2 the
    # left side, φ = π the front, φ = 3π/2 the right side.
    capsule = Capsule(radius=0.3, left=0.5, right=0.2)
    assert capsule_contour_paper(capsule, 0.0) == pytest.approx(0.3)
    assert capsule_contour_paper(capsule, math.pi / 2) == pytest.approx(0.8)
    assert capsule_contour_paper(capsule, math.pi) == pytest.approx(0.3)
    assert capsule_contour_paper(capsule, 3 * math.pi / 2) == pytest.approx(0.5)
    assert ccw_to_paper_contour_angle(math.pi / 2) == pytest.approx(math.pi / 2)  # left
    assert ccw_to_paper_contour_angle(0.0) == pytest.approx(math.pi)  # front
    assert capsule_contour(capsule, -math.pi / 2) == pytest.approx(0.5)  # right


def test_circle_is_a_capsule_with_zero_offsets():
    circle = Capsule.circle(0.6)
    np.testing.assert_allclose(capsule_contour(circle, direction_grid(360)), 0.6, atol=1e-12)


def test_paper_rectangle_fit():
    # The paper's 0.4 m x 1.0 m body (Fig. 10).
    rectangle = np.array([[0.2, 0.5], [-0.2, 0.5], [-0.2, -0.5], [0.2, -0.5]])
    fitted = fit_capsule(rectangle)
    assert capsule_contains(fitted, rectangle)
    # The fit has the smallest area among all containing capsules: compare
    # with the tightest capsule for each prescribed radius on a fine grid.
    for radius in np.linspace(0.2, 0.8, 601):
        assert fitted.area <= fit_capsule(rectangle, radius=radius).area + 1e-9
    assert 0.2 <= fitted.radius < 0.25
    assert fitted.area < Capsule(0.3, 0.3, 0.3).area
    # The paper's own choice, Ca = CL = CR = 0.3 m, contains the body too.
    assert capsule_contains(Capsule(0.3, 0.3, 0.3), rectangle)
    # With a prescribed radius, CL and CR are the smallest that contain it.
    prescribed = fit_capsule(rectangle, radius=0.3)
    assert prescribed.left == pytest.approx(0.5 - math.sqrt(0.3**2 - 0.2**2))
    assert capsule_contains(prescribed, rectangle)
    assert not capsule_contains(Capsule(0.3, prescribed.left - 0.01, prescribed.right),
                                rectangle)


@settings(max_examples=100, deadline=None)
@given(points=st.lists(st.tuples(st.floats(-1, 1), st.floats(-2, 2)), min_size=1, max_size=20),
       margin=st.floats(0.0, 0.3))
def test_fit_contains_random_footprints(points, margin):
    footprint = np.asarray(points)
    if np.allclose(footprint, 0.0) and margin == 0.0:
        return
    fitted = fit_capsule(footprint, margin=margin)
    assert np.all(capsule_signed_distance(fitted, footprint) <= -margin + 1e-9)


def test_asymmetric_footprint_gives_asymmetric_capsule():
    body = np.array([[0.2, 0.5], [-0.2, 0.5], [-0.2, -0.5], [0.2, -0.5],
                     [0.04, 0.8], [-0.04, 0.8]])  # an arm out to the left
    fitted = fit_capsule(body)
    assert fitted.left > fitted.right
    assert capsule_contains(fitted, body)


@pytest.mark.parametrize("kwargs, name", [
    ({"radius": -0.1}, "capsule.radius"),
    ({"radius": 0.0}, "capsule.radius"),
    ({"left": -0.1}, "capsule.left"),
    ({"right": float("nan")}, "capsule.right"),
])
def test_invalid_capsule_names_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name):
        Capsule(**kwargs)


def test_fit_rejects_a_radius_that_cannot_contain():
    rectangle = np.array([[0.2, 0.5], [-0.2, -0.5]])
    with pytest.raises(ValueError, match="radius must be >= 0.2"):
        fit_capsule(rectangle, radius=0.1)
    with pytest.raises(ValueError, match="footprint_xy"):
        fit_capsule(np.array([[np.nan, 0.0]]))
