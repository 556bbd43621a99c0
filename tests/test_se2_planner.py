"""The SE(2) pose planner (fpm_drake.fpm.se2): paths of poses for the robot's
own footprint that place turns where they fit, checked against exact
geometry. Pure numpy: small maps built cell by cell."""

import math
from pathlib import Path

import numpy as np
import pytest

from fpm_drake.fpm.capsule import Capsule, fit_capsule
from fpm_drake.fpm.planner import GridSpec, clearance_map
from fpm_drake.fpm.se2 import PosePlannerParams, footprint_for, plan_pose_path, pose_clearance

pytestmark = pytest.mark.fast

RESOLUTION = 0.1
BODY = np.array([[0.2, 0.5], [-0.2, 0.5], [-0.2, -0.5], [0.2, -0.5]])
"""The shipped body's outline in the robot frame: 0.4 m front to back, 1.0 m
side to side."""
CAPSULE = fit_capsule(BODY)
SAFETY = 0.3


def square_grid(half_extent: float, centred_cell: bool = True) -> GridSpec:
    """A grid centred on the origin (its mirror y → −y flips its rows), with a
    cell centred there or (``centred_cell`` False) four cells meeting there."""
    cells = int(round(2 * half_extent / RESOLUTION)) + (1 if centred_cell else 0)
    low = -0.5 * (cells - 1) * RESOLUTION
    return GridSpec((low, low), RESOLUTION, (cells, cells))


def free_boxes(grid: GridSpec, boxes) -> np.ndarray:
    """Occupied everywhere but the cells whose centres lie in one of the boxes
    (x_min, x_max, y_min, y_max)."""
    xs, ys = grid.centres()
    free = np.zeros(grid.shape, dtype=bool)
    for x0, x1, y0, y1 in boxes:
        rows = (ys >= y0 - 1e-9) & (ys <= y1 + 1e-9)
        free[np.ix_(rows, (xs >= x0 - 1e-9) & (xs <= x1 + 1e-9))] = True
    return ~free


def rotation(theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def outline_samples(shape) -> tuple[np.ndarray, float]:
    """Points of the footprint's core every centimetre (robot frame) and its
    radius: the capsule's segment, or the rectangle's boundary."""
    if hasattr(shape, "radius"):
        along = np.linspace(-shape.right, shape.left, 100)
        return np.column_stack([np.zeros_like(along), along]), shape.radius
    t = np.linspace(0.0, 1.0, 100, endpoint=False)[:, None]
    return np.vstack([a + t * (b - a) for a, b in zip(BODY, np.roll(BODY, -1, axis=0))]), 0.0


def distance_to_occupied_squares(pose, shape, occupied, grid) -> float:
    """[m] the distance from the footprint at ``pose`` to the nearest occupied
    cell (a square of the cell's size), to a centimetre; ≤ 0 if they overlap."""
    core, radius = outline_samples(shape)
    xs, ys = grid.centres()
    rows, columns = np.nonzero(occupied)
    centres = np.column_stack([xs[columns], ys[rows]])
    near = centres[np.hypot(*(centres - pose[:2]).T) < 0.9]
    if len(near) == 0:
        return math.inf
    points = pose[:2] + core @ rotation(pose[2]).T
    gap = np.abs(points[:, None, :] - near[None, :, :]) - 0.5 * grid.resolution
    outside = np.hypot(*np.maximum(gap, 0.0).transpose(2, 0, 1))
    distance = float(np.min(outside + np.minimum(np.max(gap, axis=-1), 0.0))) - radius
    if radius == 0.0:  # a square wholly inside the rectangle crosses no boundary point
        p_RQ = (near - pose[:2]) @ rotation(pose[2])
        if np.any(np.all(np.abs(p_RQ) < np.array([0.2, 0.5]), axis=1)):
            return -1.0
    return distance


def assert_clear(path, shape, occupied, grid):
    """Every pose of the path, and one between each two, keeps the footprint
    off every occupied cell; every pose from the first keeping the path's
    clearance on (the robot's approach to a snapped start aside) keeps it."""
    poses = path.X_WR
    for pose in list(poses) + list(0.5 * (poses[:-1] + poses[1:])):
        assert distance_to_occupied_squares(pose, shape, occupied, grid) > 0.0, pose
    keeping = np.flatnonzero(path.clearance >= path.kept_clearance - 1e-9)
    assert len(keeping) and (keeping[0] == 0 or path.start_snapped)
    assert np.all(path.clearance[keeping[0]:] >= path.kept_clearance - 1e-9)


def heading_error(theta, wanted):
    """|θ − wanted| wrapped to [0, π]."""
    return np.abs(np.remainder(np.asarray(theta) - wanted + math.pi, 2 * math.pi) - math.pi)


def l_bend(grid, width: float = 1.2):
    """A corridor ``width`` wide (its free cells, between its walls' cells)
    along x that bends left into one along y (a grid with cells meeting at
    the origin)."""
    half = 0.5 * width - 0.05
    return free_boxes(grid, [(-3.5, half, -half, half), (-half, half, -half, 3.5)])


L_START, L_GOAL = (-2.6, 0.05, math.pi / 2), (0.05, 2.6, math.pi)
"""Sideways along x, then sideways along y: a quarter turn to the left (the
body is symmetric front to back, so heading 0 at the goal would need a half
turn, which no part of the corridor has room for)."""


@pytest.mark.parametrize("shape", [BODY, CAPSULE], ids=["rectangle", "capsule"])
def test_l_bend_turns_the_body_at_the_bend(shape):
    grid = square_grid(4.0, centred_cell=False)
    occupied = l_bend(grid)
    clearance = clearance_map(occupied, RESOLUTION)
    path = plan_pose_path(clearance, grid, L_START, L_GOAL, shape, SAFETY)
    assert path is not None and not path.relaxed
    assert not path.start_snapped and not path.goal_snapped
    assert_clear(path, shape, occupied, grid)
    theta = path.X_WR[:, 2]
    assert theta[-1] - theta[0] == pytest.approx(math.pi / 2, abs=1e-9)
    assert np.allclose(path.X_WR[-1, :2], L_GOAL[:2])
    # In each leg, away from the bend, the body is sideways: the turn is at the bend.
    x, y = path.X_WR[:, 0], path.X_WR[:, 1]
    first_leg, second_leg = x < -1.5, y > 1.5
    assert first_leg.sum() > 5 and second_leg.sum() > 5
    assert np.all(np.abs(np.abs(np.sin(theta[first_leg])) - 1.0) < 0.02)
    assert np.all(np.abs(np.sin(theta[second_leg])) < 0.2)
    turning = (np.abs(np.sin(theta)) < math.sin(math.radians(70))) \
        & (np.abs(np.sin(theta)) > math.sin(math.radians(20)))
    assert turning.any()
    assert np.all(np.hypot(x[turning], y[turning]) < 1.2)
    assert np.all(path.constrained[first_leg])


def test_a_bend_too_tight_for_d_s_keeps_the_most_clearance_it_can():
    # A 1.0 m bend: no turn through it keeps d_s, so the path keeps the
    # largest clearance any path keeps, and says so.
    grid = square_grid(4.0, centred_cell=False)
    occupied = l_bend(grid, 1.0)
    clearance = clearance_map(occupied, RESOLUTION)
    for shape in (BODY, CAPSULE):
        path = plan_pose_path(clearance, grid, L_START, L_GOAL, shape, SAFETY)
        assert path is not None and path.relaxed
        assert math.sqrt(2) * RESOLUTION < path.kept_clearance
        assert path.kept_clearance < SAFETY - 0.5 * math.sqrt(2) * RESOLUTION
        assert_clear(path, shape, occupied, grid)
        # The largest: asked for more, there is none; and no relaxation, no path.
        stricter = PosePlannerParams(least_clearance=path.kept_clearance + 0.01)
        assert plan_pose_path(clearance, grid, L_START, L_GOAL, shape, SAFETY, stricter) is None
        assert plan_pose_path(clearance, grid, L_START, L_GOAL, shape, SAFETY,
                              PosePlannerParams(relax=False)) is None


def test_a_half_turn_for_the_goal_is_made_where_it_fits():
    # A dead-end corridor 1.2 m wide off a room: the robot in the corridor,
    # sideways, must reach its end facing the other way. It cannot turn in
    # the corridor, so it backs out into the room, turns there, and goes in.
    grid = square_grid(4.0)
    occupied = free_boxes(grid, [(-3.5, -1.0, -2.0, 2.0), (-1.0, 3.5, -0.5, 0.5)])
    clearance = clearance_map(occupied, RESOLUTION)
    start, goal = (1.0, 0.0, math.pi / 2), (2.8, 0.0, -math.pi / 2)
    path = plan_pose_path(clearance, grid, start, goal, BODY, SAFETY)
    assert path is not None and not path.relaxed and not path.goal_snapped
    assert_clear(path, BODY, occupied, grid)
    theta, x = path.X_WR[:, 2], path.X_WR[:, 0]
    assert heading_error(theta[-1], -math.pi / 2) < 1e-9
    assert np.allclose(path.X_WR[-1, :2], goal[:2])
    assert abs(theta[-1] - theta[0]) == pytest.approx(math.pi, abs=1e-9)
    off_sideways = np.abs(np.abs(np.sin(theta)) - 1.0) > 0.05
    assert off_sideways.any()
    assert np.all(x[off_sideways] < -0.3)  # in the room or at its door
    # Facing the way it started fits everywhere in the corridor, but from
    # there the goal's heading cannot be reached: it does not lead on along
    # the way back in, so the follower holds the heading there.
    back_in = np.flatnonzero((np.arange(len(x)) > np.argmin(x)) & (x > 0.5))
    wrong_way = np.abs(path.bin_headings - math.pi / 2) < 1e-9
    assert len(back_in) and path.constrained[back_in].all()
    assert path.admissible[back_in][:, wrong_way].all()
    assert not path.leads_on[back_in][:, wrong_way].any()


def test_a_heading_is_admissible_only_if_the_path_can_be_followed_from_it():
    """Backwards from the last pose: a run of admissible bins counts where it
    meets, within a bin, what counts at the next pose; the path's own bins
    always count; with a free goal heading every admissible bin at the end."""
    from fpm_drake.fpm.se2.path import reachable_bins
    from fpm_drake.fpm.se2.state_space import HeadingBins

    bins = HeadingBins(8)  # bin k heads (k - 4)·45°
    runs = np.array([0, 1, 1, 0, 0, 1, 1, 0], dtype=bool)  # two runs: −135…−90°, 45…90°
    admissible = np.vstack([np.ones(8, dtype=bool), runs, runs])
    headings = np.full(3, math.radians(90.0))  # bin 6
    result = reachable_bins(admissible, headings, bins, goal_free=False)
    np.testing.assert_array_equal(result[2], [0, 0, 0, 0, 0, 1, 1, 0])
    np.testing.assert_array_equal(result[1], [0, 0, 0, 0, 0, 1, 1, 0])
    assert result[0].all()  # a turn in place fits there
    free = reachable_bins(admissible, headings, bins, goal_free=True)
    np.testing.assert_array_equal(free[1], runs)
    # The mirrored path (headings negated, bins reflected) gives the mirror.
    mirror = (8 - np.arange(8)) % 8  # the bin of the negated heading
    mirrored = reachable_bins(admissible[:, mirror], -headings, bins, goal_free=False)
    np.testing.assert_array_equal(mirrored, result[:, mirror])


def test_a_gap_shorter_than_the_body_is_passed_sideways():
    # A wall across x with a gap 0.9 m wide between its cells (1.0 m between
    # their centres): shorter than the body (1.0 m), wider than its depth
    # with d_s on both sides (0.4 + 2 · 0.2 m).
    grid = square_grid(3.0)
    occupied = np.zeros(grid.shape, dtype=bool)
    xs, ys = grid.centres()
    wall = (np.abs(xs) <= 0.1 + 1e-9)[None, :] & (np.abs(ys) >= 0.5 - 1e-9)[:, None]
    occupied |= wall
    clearance = clearance_map(occupied, RESOLUTION)
    path = plan_pose_path(clearance, grid, (-2.0, 0.0, 0.0), (2.0, 0.0, 0.0), BODY, 0.2)
    assert path is not None and not path.relaxed
    assert_clear(path, BODY, occupied, grid)
    x, theta = path.X_WR[:, 0], path.X_WR[:, 2]
    in_gap = np.abs(x) <= 0.35
    assert in_gap.any()
    assert np.all(np.abs(np.sin(theta[in_gap])) > math.cos(math.radians(8)))  # sideways
    assert heading_error(theta[-1], 0.0) < 1e-9


def test_no_path_is_none():
    grid = square_grid(3.0)
    xs, ys = grid.centres()
    # A gap of 0.5 m between the wall's cell centres: narrower than the body's depth
    # with the least clearance on both sides.
    occupied = (np.abs(xs) <= 0.1 + 1e-9)[None, :] & (np.abs(ys) >= 0.25 - 1e-9)[:, None]
    clearance = clearance_map(occupied, RESOLUTION)
    for shape in (BODY, CAPSULE):
        assert plan_pose_path(clearance, grid, (-2.0, 0.0, 0.0), (2.0, 0.0, 0.0), shape,
                              SAFETY) is None
    # A goal walled in, a goal off the map.
    boxed = occupied | ((np.abs(xs - 2.0) <= 1.0)[None, :] & (np.abs(ys) <= 1.0)[:, None]
                        & ~((np.abs(xs - 2.0) <= 0.8)[None, :] & (np.abs(ys) <= 0.8)[:, None]))
    clearance = clearance_map(boxed, RESOLUTION)
    assert plan_pose_path(clearance, grid, (-2.0, 1.5, 0.0), (2.0, 0.0, 0.0), BODY,
                          SAFETY) is None
    assert plan_pose_path(clearance, grid, (-2.0, 1.5, 0.0), (9.0, 0.0, 0.0), BODY,
                          SAFETY) is None


def mirrored(pose):
    """The pose mirrored y → −y."""
    return (pose[0], -pose[1], -pose[2])


def random_world(seed: int, grid: GridSpec) -> np.ndarray:
    """Random boxes, the map's border, and clearings round start and goal."""
    rng = np.random.default_rng(seed)
    xs, ys = grid.centres()
    occupied = np.zeros(grid.shape, dtype=bool)
    for _ in range(14):
        cx, cy = rng.uniform(-3.5, 3.5, 2)
        hx, hy = rng.uniform(0.1, 0.6, 2)
        occupied |= (np.abs(xs - cx) <= hx)[None, :] & (np.abs(ys - cy) <= hy)[:, None]
    for px, py in ((-3.0, -2.5), (3.0, 2.0)):
        occupied &= ~((np.abs(xs - px) <= 0.9)[None, :] & (np.abs(ys - py) <= 0.9)[:, None])
    occupied[[0, -1], :] = True
    occupied[:, [0, -1]] = True
    return occupied


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_a_mirrored_world_gives_the_mirrored_path(seed):
    grid = square_grid(4.0)
    occupied = random_world(seed, grid)
    start, goal = (-3.0, -2.5, 0.3), (3.0, 2.0, 1.9)
    for shape in (CAPSULE, BODY):
        path = plan_pose_path(clearance_map(occupied, RESOLUTION), grid, start, goal, shape,
                              SAFETY)
        twin = plan_pose_path(clearance_map(occupied[::-1].copy(), RESOLUTION), grid,
                              mirrored(start), mirrored(goal), shape, SAFETY)
        assert (path is None) == (twin is None)
        if path is None:
            continue
        assert path.relaxed == twin.relaxed
        assert abs(path.length - twin.length) <= RESOLUTION
        assert len(path.X_WR) == len(twin.X_WR)
        reflected = path.X_WR * np.array([1.0, -1.0, -1.0])
        assert np.max(np.abs(reflected - twin.X_WR)[:, :2]) <= RESOLUTION
        assert np.array_equal(reflected, twin.X_WR)  # in fact to the bit


def test_the_same_input_gives_the_same_path():
    grid = square_grid(4.0)
    occupied = random_world(2, grid)
    clearance = clearance_map(occupied, RESOLUTION)
    paths = [plan_pose_path(clearance, grid, (-3.0, -2.5, 0.3), (3.0, 2.0, 1.9), BODY, SAFETY)
             for _ in range(2)]
    assert paths[0] is not None
    for name in ("X_WR", "clearance", "constrained", "admissible"):
        assert np.array_equal(getattr(paths[0], name), getattr(paths[1], name))
    assert paths[0].cost == paths[1].cost


def exact_clearance(pose, shape, occupied, grid) -> float:
    """[m] the exact distance from the footprint (the capsule, or the solid
    rectangle) at ``pose`` to the nearest occupied cell centre."""
    xs, ys = grid.centres()
    rows, columns = np.nonzero(occupied)
    p_WQ = np.column_stack([xs[columns], ys[rows]])
    p_RQ = (p_WQ - pose[:2]) @ rotation(pose[2])
    if hasattr(shape, "radius"):
        along = np.clip(p_RQ[:, 1], -shape.right, shape.left)
        return float(np.min(np.hypot(p_RQ[:, 0], p_RQ[:, 1] - along))) - shape.radius
    outside = np.maximum(np.abs(p_RQ) - np.array([0.2, 0.5]), 0.0)
    return float(np.min(np.hypot(outside[:, 0], outside[:, 1])))


def test_the_footprint_check_agrees_with_exact_geometry_within_a_cell():
    grid = square_grid(4.0)
    occupied = random_world(3, grid)
    clearance = clearance_map(occupied, RESOLUTION)
    rng = np.random.default_rng(7)
    poses = np.column_stack([rng.uniform(-3.0, 3.0, (150, 2)), rng.uniform(-math.pi, math.pi, 150)])
    for shape in (CAPSULE, BODY):
        footprint = footprint_for(shape, RESOLUTION, least=0.0)  # the rectangle solid
        measured = pose_clearance(clearance, grid, poses, footprint)
        exact = np.array([exact_clearance(pose, shape, occupied, grid) for pose in poses])
        assert np.all(np.abs(measured - exact) <= RESOLUTION)
        assert np.all(measured <= exact + 0.5 * math.sqrt(2) * RESOLUTION + 1e-9)
        assert np.ptp(exact) > 1.0  # the poses span near and far


def test_a_robot_cut_off_on_the_lattice_snaps_to_a_state_joined_to_the_goal():
    """The map of a 1.1 m Z bend (135°) after the first scan, the robot in
    its corridor lying along it, between two heading bins
    (tests/data/z_bend_first_scan.npz, recorded from the se2 suite's
    bend_Z_w1.10_a135 world): the robot's own lattice state keeps d_s less
    the slack (0.240 m, 0.229 needed), but the lattice's steps from it do
    not; the path leaves from a snapped state that the robot reaches
    straight, half a cell nearer at most."""
    data = np.load(Path(__file__).parent / "data" / "z_bend_first_scan.npz")
    occupied = np.unpackbits(data["occupied"])[:int(np.prod(data["shape"]))].reshape(
        data["shape"]).astype(bool)
    grid = GridSpec(tuple(data["origin"]), float(data["resolution"]), tuple(data["shape"]))
    capsule = Capsule(*data["capsule"])
    clearance = clearance_map(occupied, grid.resolution)
    path = plan_pose_path(clearance, grid, data["start"], data["goal"], capsule, SAFETY)
    assert path is not None and path.start_snapped and not path.relaxed
    robot = pose_clearance(clearance, grid, data["start"][None, :],
                           footprint_for(capsule, grid.resolution))[0]
    # The approach from the robot's pose comes at most half a cell nearer.
    assert path.clearance.min() >= robot - 0.5 * grid.resolution - 1e-9
