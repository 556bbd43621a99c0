"""The grid planner on its own (fpm.planner): the grid and its clearance, the
cheapest route (coarse to fine), the carrot, the sensed map's evidence and the
known map's extent."""

import math

import numpy as np
import pytest
from scenes import D_S, FITTED, doorway_scene

from fpm_drake.fpm.planar_scene import PlanarScene
from fpm_drake.fpm.planner import (
    EVIDENCE_HIT,
    CostModel,
    GridSpec,
    carrot,
    cheapest_route,
    clearance_map,
    coarse_factor,
    embedded,
    grid_around,
    grid_covering,
    plan_path,
    rasterize,
    shortest_path_length,
    traversal_cost,
    update_evidence,
)
from fpm_drake.generators import passed_through

pytestmark = pytest.mark.fast


# --- the planner --------------------------------------------------------------

MODEL = CostModel(min_clearance=FITTED.radius + D_S - 0.05,
                  preferred_clearance=FITTED.left + FITTED.radius + D_S)


def planned(scene, start, goal, model=MODEL, resolution=0.05):
    grid = grid_around([start, goal], 2.0, resolution, 10**6)
    clearance = clearance_map(rasterize(scene, grid), grid.resolution)
    return plan_path(traversal_cost(clearance, model), grid, start, goal), grid, clearance


def test_a_grid_samples_the_cell_nearest_each_point_and_outside_elsewhere():
    grid = GridSpec((-1.0, 2.0), 0.25, (7, 9))
    values = np.arange(63.0).reshape(7, 9)
    rng = np.random.default_rng(3)
    x, y = rng.uniform(-2.0, 2.0, (4, 50)), rng.uniform(1.0, 5.0, (4, 50))
    x[0, 0] = np.nan
    column, row = np.rint((x + 1.0) / 0.25), np.rint((y - 2.0) / 0.25)
    inside = (column >= 0) & (column < 9) & (row >= 0) & (row < 7)
    expected = np.full(x.shape, -1.0)
    expected[inside] = values[row[inside].astype(int), column[inside].astype(int)]
    with np.errstate(invalid="ignore"):  # the NaN point
        assert np.array_equal(grid.sample_xy(values, x, y, outside=-1.0), expected)
    assert inside.sum() > 50 and (~inside).sum() > 50
    within = inside.all(axis=0)  # all inside: read through the flat index
    assert np.array_equal(grid.sample_xy(values, x[:, within], y[:, within]),
                          expected[:, within])
    assert grid.sample(values, np.array([-1.0, 2.0])) == 0.0
    assert grid.sample(np.asfortranarray(values), np.array([1.0, 3.5])) == values[6, 8]


def test_the_clearance_map_is_scipys_euclidean_distance_transform_bit_for_bit():
    from scipy import ndimage

    rng = np.random.default_rng(7)
    for _ in range(100):
        occupied = rng.random(rng.integers(1, 60, 2)) < rng.uniform(0.002, 0.5)
        resolution = rng.uniform(0.01, 0.3)
        if occupied.any():
            expected = ndimage.distance_transform_edt(~occupied, sampling=resolution)
            assert np.array_equal(clearance_map(occupied, resolution), expected)
    assert np.all(clearance_map(np.zeros((3, 4), bool), 0.1) == np.inf)


def test_the_path_goes_through_a_door_the_turned_capsule_fits():
    path, _, _ = planned(doorway_scene(1.1), (-3.0, 1.5), (3.0, -1.0))
    assert path is not None
    assert passed_through(path.points[:, 0], path.points[:, 1], 0.0, 0.55)


def test_no_path_through_a_door_too_narrow_for_the_narrowest_outline():
    path, _, _ = planned(doorway_scene(0.8), (-3.0, 0.0), (3.0, 0.0))
    assert path is None


def wall_with_doors(doors, extent=5.0) -> PlanarScene:
    """A wall on x = 0 from y = −extent to extent with (low, high) openings."""
    edges = [-extent] + [y for door in sorted(doors) for y in door] + [extent]
    return PlanarScene(boxes=[[0.0, 0.5 * (a + b), math.pi / 2, 0.5 * (b - a), 0.05]
                              for a, b in zip(edges[::2], edges[1::2]) if b > a])


def test_the_path_prefers_a_wide_door_to_a_narrow_one_as_near():
    # A 1.1 m and a 2.2 m door, their centres 1.05 m either side of the line.
    scene = wall_with_doors([(-1.6, -0.5), (0.5, 2.7)])
    start, goal = (-3.0, 0.55), (3.0, 0.55)
    path, _, _ = planned(scene, start, goal)
    assert passed_through(path.points[:, 0], path.points[:, 1], 0.0, 1.1, centre=1.6)
    # ... but not at any price: with the wide one far off, the narrow one.
    far = wall_with_doors([(-1.6, -0.5), (3.5, 5.0)], extent=8.0)
    path, _, _ = planned(far, (-3.0, -1.05), (3.0, -1.05))
    assert passed_through(path.points[:, 0], path.points[:, 1], 0.0, 0.55, centre=-1.05)


def random_columns(seed: int, size: float = 12.0) -> PlanarScene:
    rng = np.random.default_rng(seed)
    return PlanarScene(circles=np.column_stack([rng.uniform(0.0, size, (30, 2)),
                                                rng.uniform(0.1, 0.4, 30)]))


def test_coarse_to_fine_search_costs_what_the_whole_grid_search_costs():
    # 240 x 240 cells at 5 cm: searched coarse to fine (factor 3).
    grid = GridSpec((0.0, 0.0), 0.05, (240, 240))
    assert coarse_factor(grid.shape) > 1
    found = 0
    for seed in range(4):
        cost = traversal_cost(clearance_map(rasterize(random_columns(seed), grid), 0.05), MODEL)
        rng = np.random.default_rng(seed)
        for a, b in rng.choice(np.flatnonzero(np.isfinite(cost)), (3, 2)):
            start, goal = (grid.point(*np.unravel_index(k, cost.shape)) for k in (a, b))
            path = plan_path(cost, grid, start, goal, snap_radius=0.0)
            whole = cheapest_route(cost, 0.05, grid.cell(start), grid.cell(goal))
            assert (path is None) == (whole is None)
            if path is not None:
                found += 1
                assert whole[0] <= path.cost <= 1.01 * whole[0]
                rows, columns, _ = grid.cells(path.points[1:-1])
                assert np.all(np.isfinite(cost[rows, columns]))
    assert found >= 6


def test_coarse_to_fine_search_falls_back_to_the_whole_grid():
    # A one-cell wall on the diagonal with its only opening in a far corner:
    # the coarse grid (a coarse cell costs its cheapest fine cell) sees
    # straight through it, the fine search in the corridor cannot cross it.
    cost = np.ones((200, 200))
    index = np.arange(160)
    cost[index, index + 10] = np.inf
    cost[index[:-1] + 1, index[:-1] + 10] = np.inf  # no diagonal step through
    grid = GridSpec((0.0, 0.0), 0.05, cost.shape)
    start, goal = grid.point(60, 120), grid.point(120, 60)
    path = plan_path(cost, grid, start, goal, snap_radius=0.0)
    assert path is not None
    assert path.cost == pytest.approx(cheapest_route(cost, 0.05, (60, 120), (120, 60))[0])
    rows, columns, _ = grid.cells(path.points[1:-1])
    assert np.all(np.isfinite(cost[rows, columns]))
    assert path.length > 2 * 0.05 * 100  # round the wall's end, not through it


def test_shortest_path_length_in_free_space_and_round_a_wall():
    assert shortest_path_length(PlanarScene(), (0, 0), (5, 0), 0.2) == (5.0, True)
    wall = PlanarScene(boxes=[[2.5, 0.0, math.pi / 2, 2.0, 0.05]])
    length, found = shortest_path_length(wall, (0, 0), (5, 0), 0.2)
    assert found and length > 2 * math.hypot(2.5, 2.0) - 0.1


def test_the_carrot_stops_before_a_narrow_passage_and_never_cuts_a_corner():
    path, grid, clearance = planned(doorway_scene(1.1), (-2.5, 1.2), (2.5, 0.0))
    point = carrot(path.points, (-2.5, 1.2), 3.0, clearance, grid,
                   FITTED.radius + D_S + 0.05)
    assert point.point[0] < -0.05  # before the wall face, not through the jamb
    rows, columns, _ = grid.cells(np.linspace((-2.5, 1.2), point.point, 50))
    assert np.min(clearance[rows, columns][10:]) >= FITTED.radius + D_S


def test_the_sensed_map_keeps_static_obstacles_and_clears_passing_ones():
    grid = GridSpec((-5.0, -5.0), 0.1, (101, 101))
    directions = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    evidence = np.zeros(grid.shape, np.int16)
    ranges = np.full(360, 4.0)
    ranges[180] = 2.0  # something 2 m ahead (direction 0)
    evidence = update_evidence(evidence, grid, (0, 0, 0), ranges, directions, 4.0)
    assert evidence[grid.cell((2.0, 0.0))] == EVIDENCE_HIT
    assert evidence[grid.cell((1.0, 0.0))] < 0 and evidence[grid.cell((3.0, 0.0))] == 0
    for _ in range(5):  # it moved away: the beam now reaches the maximum range
        evidence = update_evidence(evidence, grid, (0, 0, 0), np.full(360, 4.0), directions,
                                   4.0)
    assert evidence[grid.cell((2.0, 0.0))] <= 0
    # Evidence in any memory layout takes the scan in.
    fresh = update_evidence(np.zeros(grid.shape, np.int16), grid, (0, 0, 0), ranges,
                            directions, 4.0)
    fortran = update_evidence(np.asfortranarray(np.zeros(grid.shape, np.int16)), grid,
                              (0, 0, 0), ranges, directions, 4.0)
    assert np.array_equal(fortran, fresh) and fresh[grid.cell((2.0, 0.0))] == EVIDENCE_HIT


def test_a_hit_on_another_robot_marks_nothing_from_the_first_scan():
    """A beam the scan flags as hitting a movable body (another robot) marks
    no cell, before any track of it exists, and still clears its way."""
    grid = GridSpec((-5.0, -5.0), 0.1, (101, 101))
    directions = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    ranges = np.full(360, 4.0)
    ranges[178:183] = 2.0  # a robot 2 m ahead
    ranges[90] = 3.0  # a wall behind-left
    movable = np.zeros(360, dtype=bool)
    movable[178:183] = True
    evidence = update_evidence(np.zeros(grid.shape, np.int16), grid, (0, 0, 0), ranges,
                               directions, 4.0, movable=movable)
    assert evidence[grid.cell((2.0, 0.0))] == 0  # the robot: nothing
    assert evidence[grid.cell((1.0, 0.0))] < 0  # its way is cleared
    wall = update_evidence(np.zeros(grid.shape, np.int16), grid, (0, 0, 0), ranges,
                           directions, 4.0)
    changed = evidence != wall
    assert changed.any() and np.all(wall[changed] == EVIDENCE_HIT)  # only the robot's hits


def test_a_grid_grown_to_cover_a_box_keeps_its_cells_where_they_were():
    grid = GridSpec((-1.0, 2.0), 0.1, (21, 31))  # x in [-1, 2], y in [2, 4]
    assert grid_covering(grid, (-0.5, 2.5), (1.5, 3.5), 10**6) is None  # covered already
    grown, (bottom, left) = grid_covering(grid, (-2.03, 1.5), (2.0, 6.01), 10**6)
    xs, ys = grown.centres()
    assert grown.resolution == grid.resolution
    assert xs[0] <= -2.03 and ys[0] <= 1.5 and xs[-1] >= 2.0 and ys[-1] >= 6.01
    assert xs[0] > -2.03 - 0.1 and ys[-1] < 6.01 + 0.1  # by whole cells, no more
    old_xs, old_ys = grid.centres()
    assert np.allclose(xs[left:left + 31], old_xs, atol=1e-12)
    assert np.allclose(ys[bottom:bottom + 21], old_ys, atol=1e-12)
    values = np.arange(21 * 31).reshape(21, 31)
    moved = embedded(values, grown.shape, (bottom, left), -1)
    assert moved[grown.cell((0.3, 3.1))] == values[grid.cell((0.3, 3.1))]
    assert moved[grown.cell((-1.8, 5.5))] == -1
    assert grid_covering(grid, (-2.0, 1.5), (2.0, 6.0), grid.size) is None  # too many cells


def test_a_known_map_covers_the_static_obstacles_where_the_cells_allow():
    from fpm_drake.fpm.parameters import GuidanceParams
    from fpm_drake.guidance import KNOWN_EXTENT_PAD, known_grid

    grid = GridSpec((-6.0, -6.0), 0.1, (121, 121))
    wall_far_east = PlanarScene(boxes=[[15.0, 0.0, 0.0, 0.05, 3.0]])
    grown = known_grid(grid, wall_far_east, GuidanceParams(max_cells=10**6))
    xs, ys = grown.centres()
    assert grown.resolution == 0.1 and xs[0] == pytest.approx(-6.0)
    assert xs[-1] >= 15.05 + KNOWN_EXTENT_PAD and ys[0] == pytest.approx(-6.0)
    # Inside the grid already, empty, or too large for max_cells: as it was.
    inside = PlanarScene(circles=[[1.0, 1.0, 0.5]])
    assert known_grid(grid, inside, GuidanceParams()) == grid
    assert known_grid(grid, PlanarScene(), GuidanceParams()) == grid
    assert known_grid(grid, wall_far_east, GuidanceParams(max_cells=grid.size)) == grid


@pytest.mark.parametrize("points", [[(0.3, 1.7), (6.1, -2.25)],
                                    [(-4.0, 0.4), (2.0, 3.0), (1.0, -0.7)]])
def test_a_mirrored_set_of_points_gets_the_mirrored_cells(points):
    """The sensed map's grid is centred on the points' box, so a world
    mirrored y -> -y (or x -> -x) is rasterised with the mirrored cells."""
    grid = grid_around(points, 1.3, 0.1, 10**6)
    xs, ys = grid.centres()
    lower = np.min(points, axis=0) - 1.3
    upper = np.max(points, axis=0) + 1.3
    assert xs[0] <= lower[0] and ys[0] <= lower[1] and xs[-1] >= upper[0] and ys[-1] >= upper[1]
    for flip in (np.array([1.0, -1.0]), np.array([-1.0, 1.0])):
        mirror = grid_around(np.asarray(points) * flip, 1.3, 0.1, 10**6)
        assert mirror.shape == grid.shape
        mirror_xs, mirror_ys = mirror.centres()
        expected_xs = xs if flip[0] > 0 else -xs[::-1]
        expected_ys = ys if flip[1] > 0 else -ys[::-1]
        assert np.allclose(mirror_xs, expected_xs, atol=1e-12)
        assert np.allclose(mirror_ys, expected_ys, atol=1e-12)
