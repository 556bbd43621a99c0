"""Exact ray casting and detection in the planar scene."""

import math

import numpy as np
import pytest

from fpm_drake.fpm.directions import direction_grid
from fpm_drake.fpm.planar_scene import (
    WINDOWED_BOXES,
    WINDOWED_CIRCLES,
    PlanarScene,
    _ray_boxes,
    _ray_boxes_windowed,
    _ray_circles,
    detect_obstacles,
    range_scan,
    ranges_seen_from,
    ray_box_distances,
    ray_circle_distances,
    world_to_robot,
)

pytestmark = pytest.mark.fast

GRID = direction_grid(360)


def test_circle_range_is_analytic():
    scene = PlanarScene(circles=[[3.0, 0.0, 0.5]])
    scan = range_scan(scene, (0.0, 0.0, 0.0), GRID, 4.0)
    front = int(np.argmin(np.abs(GRID)))
    assert scan.ranges[front] == pytest.approx(2.5)
    # A beam at angle ψ hits at t = 3cosψ − sqrt(0.25 − 9 sin²ψ).
    psi = GRID[front + 5]
    assert scan.ranges[front + 5] == pytest.approx(
        3 * math.cos(psi) - math.sqrt(0.25 - 9 * math.sin(psi) ** 2))
    assert scan.ranges[front + 90] == 4.0  # the left: nothing, capped at a
    assert not scan.hit_box.any()


def test_rotated_robot_and_box_at_an_angle():
    # A square of side 1 turned 45° with its centre 3 m ahead: the nearest
    # corner is at 3 − √2/2.
    scene = PlanarScene(boxes=[[0.0, 3.0, math.pi / 4, 0.5, 0.5]])
    scan = range_scan(scene, (0.0, 0.0, math.pi / 2), GRID, 4.0)  # robot faces +y
    front = int(np.argmin(np.abs(GRID)))
    assert scan.ranges[front] == pytest.approx(3 - math.sqrt(2) / 2)
    assert scan.hit_box[front]


def test_wall_range_depends_on_the_angle():
    # A wall along x = 2 (thin box): range 2/cos ψ.
    scene = PlanarScene(boxes=[[2.05, 0.0, 0.0, 0.05, 10.0]])
    scan = range_scan(scene, (0.0, 0.0, 0.0), GRID, 4.0)
    mask = np.abs(GRID) < math.acos(2 / 4.0) - 0.01
    np.testing.assert_allclose(scan.ranges[mask], 2 / np.cos(GRID[mask]), atol=1e-9)


def test_origin_inside_gives_zero_range():
    assert ray_circle_distances((0, 0), GRID, np.array([[0.1, 0.0, 0.5]])).max() == 0
    assert ray_box_distances((0, 0), GRID, np.array([[0.1, 0.0, 0.3, 0.5, 0.5]])).max() == 0


def test_random_scene_against_sampling_oracle():
    """Compares exact ranges with marching along each beam (1 mm steps)."""
    rng = np.random.default_rng(7)
    circles = np.column_stack([rng.uniform(-4, 4, (6, 2)), rng.uniform(0.1, 0.5, 6)])
    boxes = np.column_stack([rng.uniform(-4, 4, (4, 2)), rng.uniform(-3, 3, 4),
                             rng.uniform(0.1, 0.6, (4, 2))])
    far = np.hypot(circles[:, 0], circles[:, 1]) > circles[:, 2] + 0.1
    scene = PlanarScene(circles[far], boxes)
    grid = direction_grid(72)
    scan = range_scan(scene, (0.0, 0.0, 0.3), grid, 5.0)
    t = np.arange(0, 5.0, 1e-3)
    for psi, expected in zip(grid + 0.3, scan.ranges):
        points = t[:, None] * [math.cos(psi), math.sin(psi)]
        inside = np.zeros(len(t), bool)
        for cx, cy, r in scene.circles:
            inside |= np.hypot(points[:, 0] - cx, points[:, 1] - cy) <= r
        for bx, by, yaw, hx, hy in scene.boxes:
            local = world_to_robot(points, (bx, by, yaw))
            inside |= (np.abs(local[:, 0]) <= hx) & (np.abs(local[:, 1]) <= hy)
        marched = t[np.argmax(inside)] if inside.any() else 5.0
        assert expected == pytest.approx(marched, abs=2e-3)


@pytest.mark.parametrize("num_beams", [90, 360, 720])
def test_windowed_circle_casting_equals_casting_every_beam(num_beams):
    # Many columns (the windowed path), headings all round and far beyond ±π
    # (to 1e300, where reducing θ by the float 2π would lose the beams),
    # the wrap at ±π, and a robot standing in a column: the same ranges bit
    # for bit as every circle against every beam.
    rng = np.random.default_rng(num_beams)
    directions = direction_grid(num_beams)
    for heading in [*rng.uniform(-4.0, 4.0, 40), math.pi, -math.pi, 7 * math.pi, 1e3, 1e14,
                    -3e15, 1e300]:
        count = int(rng.integers(WINDOWED_CIRCLES, 300))
        circles = np.column_stack([rng.uniform(-6, 6, (count, 2)), rng.uniform(0.02, 0.8, count)])
        pose = (*rng.uniform(-1, 1, 2), heading)
        windowed = range_scan(PlanarScene(circles=circles), pose, directions, 5.0).ranges
        u_x = math.cos(heading) * np.cos(directions) - math.sin(heading) * np.sin(directions)
        u_y = math.sin(heading) * np.cos(directions) + math.cos(heading) * np.sin(directions)
        every_beam = np.minimum(_ray_circles(np.array(pose[:2]), u_x, u_y, circles).min(axis=0),
                                5.0)
        assert np.array_equal(windowed, every_beam)
    inside = PlanarScene(circles=np.vstack([[0.1, 0.0, 0.3], circles]))
    assert np.all(range_scan(inside, (0.0, 0.0, 0.0), directions, 5.0).ranges == 0.0)


@pytest.mark.parametrize("num_beams", [90, 360])
def test_windowed_box_casting_equals_casting_every_beam(num_beams):
    # Many rectangles (the windowed path): long walls, furniture, thin and
    # zero-width ones, the robot inside one or on its edge, headings all round
    # and beyond ±π: the same ranges, box hits and movable labels bit for bit
    # as every rectangle against every beam.
    rng = np.random.default_rng(num_beams)
    directions = direction_grid(num_beams)
    for trial, heading in enumerate([*rng.uniform(-4.0, 4.0, 40), math.pi, -math.pi, 1e3,
                                     1e14, -3e15, 1e300]):
        count = int(rng.integers(WINDOWED_BOXES, 80))
        boxes = np.column_stack([rng.uniform(-5, 5, (count, 2)), rng.uniform(-4, 4, count),
                                 rng.uniform(0.0, 3.0, count), rng.uniform(0.0, 0.5, count)])
        pose = np.array([*rng.uniform(-1, 1, 2), heading])
        if trial % 5 == 0:
            boxes[0, :3] = [pose[0], pose[1], 0.0]  # the robot inside a rectangle
        if trial % 5 == 1:
            boxes[0, :5] = [pose[0] + 0.5, pose[1], 0.0, 0.5, 0.2]  # on its edge
        movable = rng.random(count) < 0.3
        scan = range_scan(PlanarScene(boxes=boxes, movable_boxes=movable), pose, directions, 5.0)
        u_x = math.cos(heading) * np.cos(directions) - math.sin(heading) * np.sin(directions)
        u_y = math.sin(heading) * np.cos(directions) + math.cos(heading) * np.sin(directions)
        in_range = (np.hypot(boxes[:, 0] - pose[0], boxes[:, 1] - pose[1])
                    < 5.0 + np.hypot(boxes[:, 3], boxes[:, 4]))
        every_beam = _ray_boxes(pose[:2], u_x, u_y, boxes[in_range])
        nearest = np.argmin(every_beam, axis=0)
        distance = every_beam[nearest, np.arange(num_beams)]
        assert np.array_equal(scan.ranges, np.minimum(distance, 5.0))
        assert np.array_equal(scan.hit_box, distance < 5.0)
        assert np.array_equal(scan.hit_movable, scan.hit_box & movable[in_range][nearest])


def test_windowed_box_casting_from_corners_and_edges_equals_casting_every_beam():
    # Grid-aligned rectangles and origins on their corners and edges (within
    # rounding, where a corner's bearing from the origin means nothing), and
    # duplicated rectangles (ties: the first one's index, as np.argmin).
    rng = np.random.default_rng(11)
    for _ in range(1500):
        n = int(rng.choice([36, 90, 360, 720]))
        m = int(rng.integers(1, 40))
        boxes = np.column_stack([np.round(rng.uniform(-5, 5, (m, 2)) * 2) / 2,
                                 rng.choice([0.0, math.pi / 2, math.pi, -math.pi / 4], m),
                                 np.round(rng.uniform(0, 2, m) * 4) / 4,
                                 np.round(rng.uniform(0, 0.3, m) * 4) / 4])
        boxes = np.concatenate([boxes, boxes[: m // 2]])
        origin = np.round(rng.uniform(-5, 5, 2) * 2) / 2
        theta = float(rng.choice([rng.uniform(-math.pi, math.pi), 0.0, math.pi]))
        directions = direction_grid(n)
        u_x = math.cos(theta) * np.cos(directions) - math.sin(theta) * np.sin(directions)
        u_y = math.sin(theta) * np.cos(directions) + math.cos(theta) * np.sin(directions)
        every_beam = _ray_boxes(origin, u_x, u_y, boxes)
        nearest = np.argmin(every_beam, axis=0)
        distance, index = _ray_boxes_windowed(origin, theta, u_x, u_y, boxes)
        assert np.array_equal(distance, every_beam[nearest, np.arange(n)])
        assert np.array_equal(index, nearest)


def test_detection_reports_circles_and_box_points_in_the_robot_frame():
    scene = PlanarScene(circles=[[1.0, 1.0, 0.3], [9.0, 0.0, 0.3]],
                        boxes=[[0.0, -2.0, 0.0, 3.0, 0.1]])
    X_WR = (0.0, 0.0, math.pi / 2)
    scan = range_scan(scene, X_WR, GRID, 4.0)
    detected = detect_obstacles(scene, X_WR, 4.0, scan, GRID)
    assert detected.num_circles == 1
    np.testing.assert_allclose(detected.p_RQ[0], [1.0, -1.0])  # ahead and to the right
    points = detected.p_RQ[1:]
    assert len(points) > 10 and np.all(detected.radii[1:] == 0)
    np.testing.assert_allclose(points[:, 0], -1.9, atol=1e-9)  # the wall is behind


def test_a_scan_carried_to_a_nearby_pose_reads_as_a_fresh_one_there():
    scene = PlanarScene(circles=[[2.0, 0.5, 0.3], [-1.0, 1.5, 0.4]],
                        boxes=[[0.0, -1.2, 0.0, 3.0, 0.05], [3.0, 0.0, 0.0, 0.05, 3.0]])
    X_WS = np.array([0.0, 0.0, 0.3])
    scan = range_scan(scene, X_WS, GRID, 5.0)
    # From where it was taken: the same scan.
    np.testing.assert_allclose(ranges_seen_from(scan.ranges, X_WS, X_WS), scan.ranges,
                               atol=1e-9)
    # Moved 0.3 m and turned: where an end falls in a beam it is a surface
    # there (or the range cap), within a beam's rounding of the fresh scan.
    X_WR = np.array([0.25, -0.15, -0.4])
    carried = ranges_seen_from(scan.ranges, X_WS, X_WR)
    fresh = range_scan(scene, X_WR, GRID, 5.0).ranges
    known = np.isfinite(carried)
    assert known.mean() > 0.85
    near = known & (fresh < 4.0)
    assert np.mean(np.abs(carried[near] - fresh[near]) < 0.05) > 0.9
    # Turned half a beam where it stands: every other beam gets no end of its
    # own and reads the nearer of its neighbours'.
    half = ranges_seen_from(scan.ranges, X_WS, X_WS + np.array([0.0, 0.0, math.pi / 360]))
    assert np.isfinite(half).all()
    assert np.all(half <= np.maximum(scan.ranges, np.roll(scan.ranges, -1)) + 1e-9)
    # Invalid beams have no end; a scan of nothing valid knows nothing.
    assert np.isnan(ranges_seen_from(np.full(360, np.nan), X_WS, X_WR)).all()


def test_a_scenes_extent_holds_every_outline():
    rng = np.random.default_rng(3)
    circles = np.column_stack([rng.uniform(-5, 5, (6, 2)), rng.uniform(0.1, 1.0, 6)])
    boxes = np.column_stack([rng.uniform(-5, 5, (6, 2)), rng.uniform(-np.pi, np.pi, 6),
                             rng.uniform(0.05, 2.0, (6, 2))])
    scene = PlanarScene(circles, boxes)
    low, high = scene.extent()
    angles = np.linspace(-np.pi, np.pi, 720)
    outline = [np.column_stack([x + r * np.cos(angles), y + r * np.sin(angles)])
               for x, y, r in circles]
    for x, y, yaw, h_x, h_y in boxes:
        corners = np.array([[h_x, h_y], [-h_x, h_y], [-h_x, -h_y], [h_x, -h_y]])
        c, s = np.cos(yaw), np.sin(yaw)
        outline.append(corners @ np.array([[c, s], [-s, c]]) + (x, y))
    points = np.vstack(outline)
    assert np.allclose(low, points.min(axis=0), atol=1e-4)  # the circles sampled
    assert np.allclose(high, points.max(axis=0), atol=1e-4)
    assert PlanarScene().extent().shape == (0, 2)
