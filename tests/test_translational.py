"""Translational PMFs (eqs. 4–15)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fpm_drake.fpm.capsule import Capsule, capsule_signed_distance
from fpm_drake.fpm.directions import direction_grid, wrap_angle
from fpm_drake.fpm.parameters import FpmParams, TranslationalParams
from fpm_drake.fpm.translational import (
    defuzzify,
    goal_pmf,
    notch_travel,
    obstacle_depth,
    obstacle_pmf,
    obstacle_pmfs,
    translational_decision,
)

pytestmark = pytest.mark.fast

GRID = direction_grid(360)
PAPER = Capsule(0.3, 0.3, 0.3)

capsules = st.builds(Capsule, radius=st.floats(0.05, 1.0), left=st.floats(0.0, 1.0),
                     right=st.floats(0.0, 1.0))
coordinate = st.floats(-6.0, 6.0)


@settings(max_examples=300, deadline=None)
@given(capsule=capsules,
       obstacles=st.lists(st.tuples(coordinate, coordinate, st.floats(0.0, 1.0)), max_size=15),
       goal=st.tuples(coordinate, coordinate),
       safety=st.floats(0.0, 1.0),
       num=st.integers(36, 400))
def test_grades_stay_in_unit_interval(capsule, obstacles, goal, safety, num):
    grid = direction_grid(num)
    array = np.asarray(obstacles, dtype=float).reshape(-1, 3)
    mu_o = obstacle_pmf(grid, capsule, array[:, :2], array[:, 2], safety, 4.0)
    mu_g = goal_pmf(grid, goal, 1.0, 0.2)
    for mu in (mu_o, mu_g, mu_o * mu_g):
        assert mu.shape == (num,)
        assert np.all(np.isfinite(mu))
        assert np.all((mu >= 0.0) & (mu <= 1.0))


def test_degenerate_inputs_never_give_nan():
    # Obstacle at the robot centre, on an end-circle centre, touching the
    # capsule, exactly at the range a; goal at the robot's position.
    obstacles = np.array([[0.0, 0.0], [0.0, 0.3], [0.6, 0.0], [4.0, 0.0], [0.0, -0.9]])
    radii = np.array([0.3, 0.0, 0.3, 0.3, 0.0])
    params = TranslationalParams()
    fpm = FpmParams(capsule=PAPER, translational=params)
    decision = translational_decision(fpm, obstacles, radii, (0.0, 0.0))
    for mu in (decision.mu_goal, decision.mu_obstacle, decision.mu_mix):
        assert np.all(np.isfinite(mu)) and np.all((mu >= 0) & (mu <= 1))
    assert decision.v_out == pytest.approx(params.v_min)  # at the goal: stop
    # An obstacle inside the capsule blocks every direction with full depth.
    inside = obstacle_pmf(GRID, PAPER, [[0.1, 0.0]], [0.3], 0.3, 4.0)
    np.testing.assert_allclose(inside, 0.0)


def test_no_pmf_at_or_beyond_the_range():
    at_range = obstacle_pmf(GRID, PAPER, [[4.0, 0.0]], [0.3], 0.3, 4.0)
    np.testing.assert_array_equal(at_range, 1.0)
    just_inside = obstacle_pmf(GRID, PAPER, [[3.99, 0.0]], [0.3], 0.3, 4.0)
    assert just_inside.min() < 1.0


def test_depth_follows_eq8():
    # depth = (a − ‖r‖)/(a − D), D = Ca + r_o + d_s = 0.9 m (eq. 9, paper §4).
    distance = np.array([0.5, 0.9, 2.0, 3.5, 4.0, 5.0])
    p = np.stack([distance, np.zeros_like(distance)], axis=1)
    depth = obstacle_depth(p, np.full(6, 0.3), PAPER, 0.3, 4.0)
    expected = np.clip((4.0 - distance) / (4.0 - 0.9), 0, 1)
    expected[distance >= 4.0] = 0.0
    np.testing.assert_allclose(depth, expected)
    notch = obstacle_pmf(GRID, PAPER, [[2.0, 0.0]], [0.3], 0.3, 4.0)
    assert notch[np.argmin(np.abs(GRID))] == pytest.approx(1.0 - (4.0 - 2.0) / 3.1)


def _blocked_by_geometry(capsule, q, radius, safety, psi):
    """Moving the capsule's end circle P along ψ brings it within D of Q:
    the ray from P in direction ψ passes within D of Q ahead of P."""
    D = capsule.radius + radius + safety
    blocked = np.zeros_like(psi, dtype=bool)
    u = np.stack([np.cos(psi), np.sin(psi)], axis=1)
    for centre in (capsule.p_RL, capsule.p_RR):
        d = np.asarray(q) - centre
        along = u @ d
        perpendicular = np.abs(u[:, 0] * d[1] - u[:, 1] * d[0])
        blocked |= (along > 0) & (perpendicular < D)
    return blocked


@settings(max_examples=200, deadline=None)
@given(capsule=capsules, bearing=st.floats(-math.pi, math.pi), distance=st.floats(1.0, 3.9),
       radius=st.floats(0.0, 0.4), safety=st.floats(0.0, 0.4))
def test_notch_width_is_the_set_of_colliding_directions(capsule, bearing, distance, radius,
                                                        safety):
    """Eqs. (4)–(7): for an obstacle farther than D from both end circles, the
    notch is exactly the directions in which an end circle would pass within
    D of it (up to the hull of the two intervals and one grid step)."""
    q = distance * np.array([math.cos(bearing), math.sin(bearing)])
    D = capsule.radius + radius + safety
    if min(np.linalg.norm(q - capsule.p_RL), np.linalg.norm(q - capsule.p_RR)) <= D + 1e-3:
        return
    mu = obstacle_pmf(GRID, capsule, [q], [radius], safety, 4.0)
    notch = mu < 1.0
    truth = _blocked_by_geometry(capsule, q, radius, safety, GRID)
    # Every colliding direction is inside the notch (safe) …
    assert np.all(notch[truth])
    # … and the notch adds nothing beyond the hull of the colliding set:
    # it is one contiguous arc whose two ends are colliding directions.
    step = 2 * math.pi / len(GRID)
    if truth.any():
        extra = notch & ~truth
        hull_gap = wrap_angle(GRID[extra] - bearing)
        blocked_offsets = wrap_angle(GRID[truth] - bearing)
        assert np.all(hull_gap >= blocked_offsets.min() - step)
        assert np.all(hull_gap <= blocked_offsets.max() + step)


def test_goal_triangle_eqs_12_13():
    mu = goal_pmf(GRID, (0.5 * math.cos(0.7), 0.5 * math.sin(0.7)), 1.0, 0.2)
    g_a = 0.5  # ‖r_rg‖/ε (eq. 12)
    peak = int(np.argmax(mu))
    assert GRID[peak] == pytest.approx(0.7, abs=2 * math.pi / 360)
    assert mu.max() == pytest.approx(g_a, abs=0.01)
    assert mu.min() == pytest.approx(0.2 * g_a, abs=0.01)  # g_b = η g_a (eq. 13)
    far = goal_pmf(GRID, (10.0, 0.0), 1.0, 0.2)
    assert far.max() == pytest.approx(1.0)
    assert far[0] == pytest.approx(0.2)  # the direction −π, opposite the goal


def test_speed_eq_15():
    params = TranslationalParams(v_max=0.5, v_min=0.1)
    fpm = FpmParams(capsule=PAPER, translational=params)
    decision = translational_decision(fpm, np.zeros((0, 2)), np.zeros(0), (10.0, 0.0))
    assert decision.phi_out == pytest.approx(0.0)
    assert decision.v_out == pytest.approx(1.0 * (0.5 - 0.1) + 0.1)


def test_ties_go_to_the_direction_nearest_the_goal_then_the_front():
    mu = np.zeros(360)
    mu[[10, 100, 260]] = 0.5
    assert defuzzify(GRID, mu, preferred_direction=GRID[95]) == 100
    # Equal distance to the preferred direction: the one nearer the front.
    mu = np.zeros(360)
    mu[[170, 190]] = 0.5  # ψ = −10°, +10°; preferred 0: tie, then |ψ| tie, then index
    assert defuzzify(GRID, mu, preferred_direction=0.0) == 170


@settings(max_examples=200, deadline=None)
@given(num=st.integers(36, 400),
       arcs=st.lists(st.tuples(st.integers(0, 10**6), st.integers(-3, 500), st.floats(0, 1)),
                     min_size=1, max_size=60))
def test_max_over_arcs_dense_and_table_agree_with_brute_force(num, arcs):
    import fpm_drake.fpm.translational as translational

    starts = np.array([a[0] % num for a in arcs])
    lengths = np.minimum(np.array([a[1] for a in arcs]), num)
    values = np.array([a[2] for a in arcs])
    expected = np.zeros(num)
    for start, length, value in zip(starts, lengths, values):
        for j in range(max(length, 0)):
            expected[(start + j) % num] = max(expected[(start + j) % num], value)
    saved = translational.DENSE_ARC_LIMIT
    try:
        for limit in (0, 10**9):  # the sparse table, then the dense mask
            translational.DENSE_ARC_LIMIT = limit
            np.testing.assert_array_equal(
                translational.max_over_arcs(num, starts, lengths, values), expected)
    finally:
        translational.DENSE_ARC_LIMIT = saved


def test_hysteresis_commits_to_the_previous_side():
    mu = np.zeros(360)
    mu[90] = 0.50  # ψ = −90°
    mu[270] = 0.49  # ψ = +90°, a little worse
    assert defuzzify(GRID, mu, 0.0) == 90
    assert defuzzify(GRID, mu, 0.0, previous_direction=GRID[268], hysteresis=0.05) == 270
    assert defuzzify(GRID, mu, 0.0, previous_direction=GRID[268], hysteresis=0.0) == 90
    mu[270] = 0.40  # now clearly worse: switch
    assert defuzzify(GRID, mu, 0.0, previous_direction=GRID[268], hysteresis=0.05) == 90


def test_blocked_arcs_of_an_obstacle_straight_ahead():
    from fpm_drake.fpm.translational import obstacle_blocked_arcs

    # A column 3 m ahead: D = 0.3 + 0.3 + 0.3; from P_L = (0, 0.3) the bearing is
    # −atan(0.3/3) and the half width asin(0.9/‖P_L Q‖); the arc is their hull.
    bearing, low, high = obstacle_blocked_arcs(PAPER, [[3.0, 0.0]], [0.3], 0.3)
    distance = math.hypot(3.0, 0.3)
    half = math.asin(0.9 / distance)
    assert bearing[0] == pytest.approx(0.0)
    assert high[0] == pytest.approx(math.atan2(0.3, 3.0) + half)
    assert low[0] == pytest.approx(-high[0])


def _point_segment_distance(q, a, b):
    """Distance from q (2,) to the segments a → b, (m, 2) each."""
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", q - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab),
                                                                1e-300), 0.0, 1.0)
    return np.hypot(*(q - a - t[:, None] * ab).T)


def _blocked_by_a_move(capsule, q, radius, safety, psi, travel):
    """Moving the capsule by ``travel`` along ψ brings its segment P_R P_L
    within D of Q: Q is within D of the parallelogram the segment sweeps."""
    D = capsule.radius + radius + safety
    q = np.asarray(q, dtype=float)
    u = travel * np.stack([np.cos(psi), np.sin(psi)], axis=1)
    p_l, p_r = np.broadcast_to(capsule.p_RL, u.shape), np.broadcast_to(capsule.p_RR, u.shape)
    distance = np.minimum.reduce([_point_segment_distance(q, a, b) for a, b in (
        (p_r, p_l), (p_r + u, p_l + u), (p_l, p_l + u), (p_r, p_r + u))])
    # Q inside the parallelogram: q = P_R + s (P_L − P_R) + t u, s, t in [0, 1].
    side = capsule.p_RL - capsule.p_RR
    determinant = side[0] * u[:, 1] - side[1] * u[:, 0]
    d = q - capsule.p_RR
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        s = (d[0] * u[:, 1] - d[1] * u[:, 0]) / determinant
        t = (side[0] * d[1] - side[1] * d[0]) / determinant
    inside = (np.abs(determinant) > 1e-12) & (s >= 0) & (s <= 1) & (t >= 0) & (t <= 1)
    return inside | (distance < D)


@settings(max_examples=400, deadline=None)
@given(capsule=capsules, bearing=st.floats(-math.pi, math.pi), distance=st.floats(0.5, 3.9),
       radius=st.floats(0.0, 0.4), safety=st.floats(0.0, 0.4), travel=st.floats(0.05, 3.0))
def test_a_finite_move_notches_the_directions_whose_move_comes_within_D(
        capsule, bearing, distance, radius, safety, travel):
    """``translational.travel`` (ours): with a finite move, the notch holds
    every direction in which the capsule's segment P_R P_L moved that far
    comes within D of the obstacle (its end circles and the flat front
    between them), adds nothing beyond the hull of those nor beyond eq. (6)'s
    notch, and an obstacle no such move comes near has no notch."""
    q = distance * np.array([math.cos(bearing), math.sin(bearing)])
    D = capsule.radius + radius + safety
    if capsule_signed_distance(capsule, q[None])[0] <= D - capsule.radius + 1e-3:
        return
    mu = obstacle_pmfs(GRID, (capsule,), [q], [radius], safety, 4.0, travel)[0]
    notch = mu < 1.0
    truth = _blocked_by_a_move(capsule, q, radius, safety, GRID, travel)
    assert np.all(notch[truth])
    step = 2 * math.pi / len(GRID)
    if not truth.any():
        # Nothing within reach of the move: no notch, except a sliver where
        # a grid direction lies within a step of one that would be blocked.
        fine = np.linspace(-math.pi, math.pi, 36000, endpoint=False)
        if not _blocked_by_a_move(capsule, q, radius, safety, fine, travel * 1.001).any():
            assert not notch.any()
        return
    # It adds nothing beyond the hull of those, nor beyond eq. (6)'s notch.
    extra = notch & ~truth
    hull_gap = wrap_angle(GRID[extra] - bearing)
    blocked_offsets = wrap_angle(GRID[truth] - bearing)
    assert np.all(hull_gap >= blocked_offsets.min() - step)
    assert np.all(hull_gap <= blocked_offsets.max() + step)
    forever = obstacle_pmf(GRID, capsule, [q], [radius], safety, 4.0) < 1.0
    assert np.all(forever[notch])


def test_a_finite_move_notches_a_point_ahead_of_the_flat_front():
    """The band the end circles leave (docs/design.md §8.12): with the
    paper's capsule, d_s 0.3 and a 0.5 m move, a scan point 1.08 m straight
    ahead comes within D = 0.6 m of the moved front only (its end circles
    start √(1.08² + 0.3²) = 1.12 m > L + D = 1.1 m from it), and is notched
    about straight ahead."""
    q = np.array([[1.08, 0.0]])
    mu = obstacle_pmfs(GRID, (PAPER,), q, [0.0], 0.3, 4.0, 0.5)[0]
    ahead = int(np.argmin(np.abs(GRID)))
    assert mu[ahead] < 1.0
    # Only where the front's move reaches: |ψ| < arccos((1.08 − 0.6)/0.5).
    limit = math.acos(0.48 / 0.5)
    notched = GRID[mu < 1.0]
    assert np.all(np.abs(notched) <= limit + 1e-9)
    assert np.abs(notched).max() >= limit - 2 * math.pi / len(GRID)


def test_a_finite_move_keeps_the_notch_of_a_point_within_D_of_the_front():
    """A point nearer than D to the flat front but far from both end circles
    (a long capsule) keeps eq. (6)'s notch toward it, however short the move
    (near the goal): the capsule is within D of it already."""
    long = Capsule(0.2, 1.0, 1.0)
    q = np.array([[0.4, 0.0]])  # D = 0.2 + 0.3 = 0.5 from the front
    ahead = int(np.argmin(np.abs(GRID)))
    for travel in (0.05, 0.5):
        mu = obstacle_pmfs(GRID, (long,), q, [0.0], 0.3, 4.0, travel)[0]
        np.testing.assert_array_equal(mu, obstacle_pmf(GRID, long, q, [0.0], 0.3, 4.0))
        assert mu[ahead] < 1.0


def test_the_move_is_at_most_the_way_to_the_goal_and_zero_means_for_ever():
    finite = TranslationalParams(travel=0.5)
    assert notch_travel(finite, (3.0, 4.0)) == 0.5
    assert notch_travel(finite, (0.3, 0.0)) == pytest.approx(0.3)
    assert math.isinf(notch_travel(TranslationalParams(travel=0.0), (3.0, 4.0)))
    # A wall 2 m ahead is no notch for a 0.5 m move, and a notch for ever.
    wall = np.column_stack([np.full(41, 2.0), np.linspace(-2.0, 2.0, 41)])
    ahead = int(np.argmin(np.abs(GRID)))
    for travel, notched in ((0.5, False), (0.0, True)):
        params = FpmParams(capsule=PAPER, translational=TranslationalParams(travel=travel))
        decision = translational_decision(params, wall, np.zeros(len(wall)), [6.0, 0.0])
        assert (decision.mu_obstacle[ahead] < 1.0) == notched


def test_movers_keep_their_notches_for_ever():
    """With a mover in sight (``for_ever``) the notches are eq. (6)'s whatever
    the finite move."""
    params = FpmParams(capsule=PAPER, translational=TranslationalParams(travel=0.5))
    ahead = int(np.argmin(np.abs(GRID)))
    mover = np.array([[2.5, 0.0]])
    free = translational_decision(params, mover, [0.3], [6.0, 0.0])
    kept = translational_decision(params, mover, [0.3], [6.0, 0.0], for_ever=True)
    forever = obstacle_pmf(GRID, PAPER, mover, [0.3], 0.3, 4.0)
    assert free.mu_obstacle[ahead] == 1.0
    np.testing.assert_array_equal(kept.mu_obstacle, forever)

