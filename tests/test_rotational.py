"""Rotational PMFs, window integral and ω law (eqs. 16–20)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fpm_drake.fpm.capsule import Capsule, capsule_contour
from fpm_drake.fpm.directions import direction_grid
from fpm_drake.fpm.parameters import FpmParams, RotationalParams
from fpm_drake.fpm.planar_scene import PlanarScene, range_scan
from fpm_drake.fpm.rotational import (
    choose_orientation_index,
    omega_command,
    rotational_decision,
    rotational_obstacle_pmf,
    sanitize_ranges,
    window_integral,
)

pytestmark = pytest.mark.fast

GRID = direction_grid(360)
PAPER = Capsule(0.3, 0.3, 0.3)


def decide_rotation(ranges, goal=(10.0, 0.0), heading=0.0, previous=None, capsule=PAPER,
                    params=None):
    fpm = FpmParams(capsule=capsule, rotational=params or RotationalParams())
    return rotational_decision(fpm, ranges, np.asarray(goal), heading, previous)


@settings(max_examples=200, deadline=None)
@given(ranges=st.lists(st.one_of(st.floats(-1.0, 10.0), st.just(math.nan),
                                 st.just(math.inf), st.just(-math.inf)),
                       min_size=360, max_size=360),
       radius=st.floats(0.05, 1.0), left=st.floats(0, 1), right=st.floats(0, 1),
       goal=st.tuples(st.floats(-5, 5), st.floats(-5, 5)))
def test_grades_stay_in_unit_interval(ranges, radius, left, right, goal):
    decision = decide_rotation(np.asarray(ranges), goal=goal,
                               capsule=Capsule(radius, left, right))
    for mu in (decision.mu_goal, decision.mu_obstacle, decision.mu_mix):
        assert np.all(np.isfinite(mu)) and np.all((mu >= 0) & (mu <= 1))
    assert np.isfinite(decision.phi_ori) and np.isfinite(decision.omega)


def test_unknown_ranges_are_never_free_space():
    cleaned = sanitize_ranges([math.nan, -math.inf, -1.0, math.inf, 2.0, 9.0], 4.0)
    np.testing.assert_array_equal(cleaned, [0.0, 0.0, 0.0, 4.0, 2.0, 4.0])


def test_obstacle_pmf_is_normalised_clearance_eqs_16_17():
    ranges = np.full(360, 4.0)
    ranges[270] = 1.0  # ψ = +π/2 (left)
    mu = rotational_obstacle_pmf(GRID, PAPER, ranges, 4.0, 4.0, front_back_symmetric=False)
    assert mu[270] == pytest.approx((1.0 - 0.6) / 4.0)
    assert mu[180] == pytest.approx((4.0 - 0.3) / 4.0)
    np.testing.assert_allclose(mu, np.clip((ranges - capsule_contour(PAPER, GRID)) / 4, 0, 1))
    symmetric = rotational_obstacle_pmf(GRID, PAPER, ranges, 4.0, 4.0)
    assert symmetric[90] == symmetric[270] == pytest.approx(0.1)  # ψ = −π/2 too


def test_window_integral_matches_brute_force():
    rng = np.random.default_rng(3)
    values = rng.random(360)
    zeta = math.radians(10)
    h = window_integral(values, zeta)
    step = 2 * math.pi / 360
    for k in (0, 5, 180, 359):
        idx = [(k + j) % 360 for j in range(-10, 11)]
        assert h[k] == pytest.approx(values[idx].sum() * step)


def test_free_space_turns_toward_the_desired_heading():
    ranges = np.full(360, 4.0)
    decision = decide_rotation(ranges, goal=(3.0, 3.0))  # bearing +45°
    assert decision.phi_ori == pytest.approx(math.pi / 4, abs=0.02)
    assert decision.omega > 0
    near = decide_rotation(ranges, goal=(0.2, 0.0), heading=-1.0)  # near: goal heading
    assert near.phi_ori == pytest.approx(-1.0, abs=0.02)
    assert near.omega < 0


def test_turns_the_narrow_side_toward_close_obstacles_in_a_gap():
    # Between the paper's inner columns (r = 0.3 m, 1.2 m left and right):
    # the front or back should point at them, i.e. the target is ±90°.
    scene = PlanarScene(circles=[[0.0, 1.2, 0.3], [0.0, -1.2, 0.3]])
    ranges = range_scan(scene, (0.0, 0.0, 0.0), GRID, 4.0).ranges
    decision = decide_rotation(ranges)
    assert abs(abs(decision.phi_ori) - math.pi / 2) < 0.05


def two_basins(depth_a, depth_b, at_a=-math.pi / 2, at_b=math.pi / 2, width=0.3):
    """A smooth h with minima at ``at_a`` and ``at_b``."""
    def bump(centre):
        return np.exp(-(np.remainder(GRID - centre + math.pi, 2 * math.pi) - math.pi) ** 2
                      / width**2)
    return 1.0 - depth_a * bump(at_a) - depth_b * bump(at_b)


def test_hysteresis_keeps_the_previous_choice_between_equal_candidates():
    h = two_basins(0.9, 0.9 - 1e-6)  # −90° a hair better than +90°
    assert choose_orientation_index(GRID, h, None, 0.05) == 90
    assert choose_orientation_index(GRID, h, GRID[262], 0.05) == 270  # in +90°'s basin
    # No hysteresis: the global minimum.
    assert choose_orientation_index(GRID, h, GRID[262], 0.0) == 90
    # A clearly better candidate wins despite the previous choice.
    h = two_basins(0.9, 0.5)
    assert choose_orientation_index(GRID, h, GRID[262], 0.05) == 90


def test_hysteresis_separates_close_shallow_minima():
    # Two minima 11° apart (as seen 2 m before the paper's goal): the kept one
    # is the one whose basin holds the previous target, not the best nearby.
    h = two_basins(0.5, 0.5 - 1e-4, at_a=0.0, at_b=math.radians(11), width=0.08)
    k_a, k_b = 180, 191
    assert choose_orientation_index(GRID, h, None, 0.2) == k_a
    assert choose_orientation_index(GRID, h, GRID[k_b + 1], 0.2) == k_b


def test_exact_ties_prefer_the_smallest_rotation():
    h = np.ones(360)
    h[[100, 200, 300]] = 0.2
    assert choose_orientation_index(GRID, h, None, 0.05) == 200


@pytest.mark.parametrize("phi", [-2.0, -0.3, -0.01, 0.0, 0.004, 0.2, 1.5])
def test_omega_law_bounds_sign_and_no_overshoot(phi):
    params = RotationalParams(omega_max=1.0, omega_min=0.05, omega_gain=2.0,
                              heading_deadband=0.0)
    omega = omega_command(phi, params, 0.05)
    if phi == 0.0:
        assert omega == 0.0
        return
    assert math.copysign(1.0, omega) == math.copysign(1.0, phi)
    assert abs(omega) <= params.omega_max
    assert abs(omega) * 0.05 <= abs(phi) + 1e-15  # never past the target in one period
    if abs(phi) > params.omega_min * 0.05:
        assert abs(omega) >= params.omega_min


def test_dead_band():
    params = RotationalParams(heading_deadband=0.005)
    assert omega_command(0.004, params, 0.05) == 0.0
    assert omega_command(-0.005, params, 0.05) == 0.0
    assert omega_command(0.006, params, 0.05) > 0.0


def test_omega_tapers_to_zero_without_chatter():
    params = RotationalParams(heading_deadband=0.0)
    heading_error = 1.2
    signs = []
    for _ in range(400):
        omega = omega_command(heading_error, params, 0.05)
        heading_error -= omega * 0.05
        signs.append(np.sign(omega))
    assert abs(heading_error) < 1e-3
    changes = np.count_nonzero(np.diff([s for s in signs if s != 0]))
    assert changes == 0


def test_disabled_rotation_gives_zero_omega():
    decision = decide_rotation(np.full(360, 4.0), goal=(0.0, 3.0),
                               params=RotationalParams(enabled=False))
    assert decision.omega == 0.0
