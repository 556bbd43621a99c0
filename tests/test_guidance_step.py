"""The path guidance's replan policy as a pure function, without Drake: the
first plan and its carrot, a robot held in place is penalised and replanned,
no path leaves the goal as the carrot, the old memory is never changed."""

import dataclasses
import math

import numpy as np
import pytest

from fpm_drake.fpm.capsule import Capsule
from fpm_drake.fpm.commands import GuidanceStatus
from fpm_drake.fpm.directions import wrap_angle
from fpm_drake.fpm.guidance_step import (
    PENALTY_COST,
    GuidanceConfig,
    GuidanceMemory,
    GuidanceObservation,
    OccupancyGrid,
    _blocked,
    _progress,
    guidance_step,
)
from fpm_drake.fpm.heading_plan import HEADING_BINS
from fpm_drake.fpm.parameters import GuidanceParams
from fpm_drake.fpm.planner import CostModel, GridSpec, Polyline, clearance_map

pytestmark = pytest.mark.fast

PARAMS = GuidanceParams()
CONFIG = GuidanceConfig(PARAMS, CostModel(min_clearance=0.45, preferred_clearance=1.0,
                                          sight_clearance=0.5))
GRID = GridSpec((0.0, -5.0), 0.1, (101, 151))  # 15 m by 10 m


def occupancy(occupied) -> OccupancyGrid:
    return OccupancyGrid(GRID, occupied, clearance_map(occupied, GRID.resolution))


def wall_with_a_door():
    """A wall across x = 7 with a 2 m door at y = 3."""
    occupied = np.zeros(GRID.shape, bool)
    xs = GRID.origin[0] + GRID.resolution * np.arange(GRID.shape[1])
    ys = GRID.origin[1] + GRID.resolution * np.arange(GRID.shape[0])
    wall = np.abs(xs - 7.0) < 0.1
    occupied[:, wall] = (np.abs(ys - 3.0) > 1.0)[:, None]
    return occupied


def step(memory, t, position, goal=(12.0, 0.0, 0.0), occupied=None):
    observation = GuidanceObservation(
        time=t, robot_state=np.array([*position, 0.0, 0.0, 0.0, 0.0]),
        goal=np.asarray(goal, dtype=float),
        occupancy=occupancy(wall_with_a_door() if occupied is None else occupied))
    return guidance_step(CONFIG, memory, observation)


def test_the_first_step_plans_through_the_door_and_puts_the_carrot_on_the_way():
    start = GuidanceMemory()
    memory, output = step(start, 0.0, (1.0, 0.0))
    status = GuidanceStatus(*output.status)
    assert status.has_path == 1.0 and status.replans == 1.0
    assert memory.path is not None and start.path is None  # the old memory is unchanged
    assert 12.0 < status.remaining < 16.0  # by the door, longer than the 11 m straight line
    carrot = output.carrot
    assert math.hypot(carrot[0] - 1.0, carrot[1]) >= PARAMS.lookahead - 1e-9
    assert carrot[1] > 0.0  # toward the door, which is to the left
    assert math.isnan(output.planned_heading)  # no capsule: no heading plan


def test_a_robot_held_in_place_is_penalised_and_replanned():
    memory, _ = step(GuidanceMemory(), 0.0, (1.0, 0.0))
    t, period = 0.0, 0.05
    while t < PARAMS.stuck_time + 2 * period:
        t += period
        memory, output = step(memory, t, (1.0, 0.0))
        if memory.penalties:
            break
    assert memory.penalties and memory.penalties[0][2] == PENALTY_COST
    assert GuidanceStatus(*output.status).replans >= 2
    assert PARAMS.stuck_time < t <= PARAMS.stuck_time + 2 * period


def test_without_a_way_the_carrot_is_the_goal():
    closed = np.zeros(GRID.shape, bool)
    closed[:, 70:72] = True  # a wall across the whole map
    memory, output = step(GuidanceMemory(), 0.0, (1.0, 0.0), occupied=closed)
    assert memory.path is None and GuidanceStatus(*output.status).has_path == 0.0
    np.testing.assert_array_equal(output.carrot, [12.0, 0.0, 0.0])


def test_held_by_another_robot_the_penalty_closes_the_way_it_holds():
    """Held with another robot near, the penalty is put on that robot, as
    wide as the capsule needs to pass it: a corridor too narrow for both is
    closed, not a spot beside the other robot."""
    from fpm_drake.fpm.guidance_step import AGENT_PENALTY_FACTOR, PENALTY_RADIUS, _held_penalty
    from fpm_drake.fpm.planner import Polyline
    from fpm_drake.fpm.tracking import Tracks

    grid = occupancy(np.zeros(GRID.shape, dtype=bool))
    path = Polyline.of(np.array([[0.0, 0.0], [6.0, 0.0]]))
    config = dataclasses.replace(CONFIG, capsule=Capsule(0.2, 0.3, 0.3), safety_distance=0.3)
    alone = _held_penalty(config, path, grid.clearance, GRID, (1.0, 0.0), Tracks())
    assert alone[3] is False and alone[4] == PENALTY_RADIUS
    other = Tracks(ids=np.array([0]), position=np.array([[2.0, 0.1]]),
                   velocity=np.zeros((1, 2)), radius=np.array([0.5]), last_seen=np.zeros(1),
                   hits=np.array([3]), agent=np.array([True]))
    held = _held_penalty(config, path, grid.clearance, GRID, (1.0, 0.0), other)
    assert held[:2] == (2.0, 0.1) and held[3] is True
    assert held[2] == PENALTY_COST * AGENT_PENALTY_FACTOR
    assert held[4] == pytest.approx(0.5 + 0.2 + 0.3)


def test_a_way_out_of_a_penalty_the_robot_is_held_in_does_not_pass_it():
    """A robot held inside the disc of a penalty round another robot leaves
    it on any way but past the other robot: a way that comes nearer it than
    the robot stands, by more than a cell, or comes back into the disc
    passes it."""
    from fpm_drake.fpm.guidance_step import _passes

    place, radius = (0.7, 0.0), 1.0
    away = np.array([[0.0, 0.0], [-0.5, 0.0], [-1.0, 0.5], [-2.0, 1.5]])
    assert not _passes(away, place, radius, leaving=True)
    through = np.vstack([away[:2], [[-0.5, 1.2], [0.7, 0.5], [2.0, 0.0]]])
    assert _passes(through, place, radius, leaving=True)
    assert _passes(np.array([[3.0, 0.0], [0.8, 0.1]]), place, radius, leaving=True)
    assert not _passes(np.array([[0.5, 0.0], [0.6, 0.1]]), place, radius, True, 0.1)
    # Straight on through the other robot, or on past it, from inside its disc.
    assert _passes(np.array([[0.0, 0.0], [0.4, 0.0], [0.7, 0.0], [1.2, 0.0]]), place, radius,
                   True, 0.1)
    past = np.array([[-0.35, -0.2], [0.0, 0.5], [0.7, 0.6], [1.5, 0.6]])  # 1.05 m, then 0.6 m
    assert _passes(past, place, 1.2, True, 0.1)
    # A robot held alone stands at the narrow place it is penalised for:
    # any way from it passes that place.
    assert _passes(away, place, radius)


# SE(2) guidance (planner: se2): a pose path for the capsule, followed.

WIDE = Capsule(radius=0.2, left=0.3, right=0.3)  # the 1.0 m x 0.4 m body's capsule
SE2_CONFIG = GuidanceConfig(GuidanceParams(planner="se2"),
                            CostModel(min_clearance=0.45, preferred_clearance=1.0,
                                      sight_clearance=0.5),
                            capsule=WIDE, safety_distance=0.3)
SE2_GRID = GridSpec((-1.0, -3.0), 0.1, (91, 111))  # 11 m by 9 m


def se2_occupancy(free) -> OccupancyGrid:
    occupied = ~free
    return OccupancyGrid(SE2_GRID, occupied, clearance_map(occupied, SE2_GRID.resolution))


def cell_centres():
    xs = SE2_GRID.origin[0] + SE2_GRID.resolution * np.arange(SE2_GRID.shape[1])
    ys = SE2_GRID.origin[1] + SE2_GRID.resolution * np.arange(SE2_GRID.shape[0])
    return xs[None, :], ys[:, None]


def l_bend():
    """A closed corridor 1.1 m wide along x (y = 0) to x = 5, then along y
    to y = 5: the body fits each leg only sideways."""
    x, y = cell_centres()
    return ((np.abs(y) < 0.55) & (x > -0.55) & (x < 5.55)) | (
        (np.abs(x - 5.0) < 0.55) & (y > -0.55) & (y < 5.55))


def room_and_dead_end():
    """A 4 m by 4 m room, and off it a dead end 1.2 m wide, 4 m long."""
    x, y = cell_centres()
    return (((x > 0.0) & (x < 4.0) & (np.abs(y) < 2.0))
            | ((x >= 3.9) & (x < 8.0) & (np.abs(y) < 0.6)))


def se2_step(memory, pose, goal, free, t=0.0):
    observation = GuidanceObservation(
        time=t, robot_state=np.array([*pose, 0.0, 0.0, 0.0]), goal=np.asarray(goal, float),
        occupancy=se2_occupancy(free))
    return guidance_step(SE2_CONFIG, memory, observation)


def along_poses(goal, free, start):
    """(pose, output) at every fourth pose of the first plan, the robot put
    on it (no replan: the time stands still)."""
    memory, output = se2_step(GuidanceMemory(), start, goal, free)
    poses = memory.poses.X_WR
    seen = [(poses[0], output)]
    for pose in poses[1::4]:
        memory, output = se2_step(memory, pose, goal, free)
        seen.append((pose, output))
    return memory, seen


def test_the_se2_carrot_carries_the_path_heading():
    start, goal = (1.0, 0.0, math.pi / 2), (5.0, 4.5, 0.0)
    memory, output = se2_step(GuidanceMemory(), start, goal, l_bend())
    assert memory.poses is not None and memory.headings is None
    # In the x leg the body lies along it: heading ±90°, the path's (the
    # carrot's, a lookahead on, as far into the early turn as d_s allows).
    assert abs(abs(wrap_angle(output.carrot[2])) - math.pi / 2) < math.radians(30)
    assert math.isfinite(output.planned_heading)
    assert abs(wrap_angle(output.planned_heading - math.pi / 2)) < math.radians(10)
    assert output.admissible_headings.shape == (HEADING_BINS,)


def test_a_mover_in_sight_does_not_hold_the_carrot_for_a_turn():
    """Held before the turn into the dead end, the carrot waits where the
    turn is planned. With a mover in sight (not another robot) the
    controller leaves the heading to the reactive laws, so the carrot is a
    lookahead on: a robot held for a turn it does not make would stand
    between the movers."""
    from fpm_drake.fpm.parameters import TrackingParams
    from fpm_drake.fpm.tracking import Tracks

    tracking = TrackingParams()
    config = dataclasses.replace(SE2_CONFIG, tracking=tracking, sensing_range=4.0)
    free, goal = room_and_dead_end(), (7.0, 0.0, -math.pi / 2)
    here = np.array([2.5, 0.0, 0.0])

    def carrot(tracks):
        memory, _ = se2_step(GuidanceMemory(), (1.0, 0.0, 0.0), goal, free)
        observation = GuidanceObservation(
            time=0.0, robot_state=np.array([*here, 0.0, 0.0, 0.0]),
            goal=np.asarray(goal, float), occupancy=se2_occupancy(free), tracks=tracks)
        return guidance_step(config, memory, observation)[1].carrot

    def track(position, velocity, agent=False):
        return Tracks(np.array([0]), np.array([position], float), np.array([velocity], float),
                      np.array([0.3]), np.array([0.0]), np.array([tracking.confirm_hits]), 1,
                      np.array([agent]))

    held = carrot(None)
    assert math.dist(held[:2], here[:2]) < PARAMS.lookahead - 0.2  # held short
    mover = carrot(track((2.5, 1.5), (0.5, 0.0)))
    assert math.dist(mover[:2], here[:2]) == pytest.approx(PARAMS.lookahead, abs=1e-9)
    # Another robot, a track standing still, or a mover beyond the sensing
    # range: the carrot is held as without tracks.
    for other in (track((2.5, 1.5), (0.5, 0.0), agent=True), track((2.5, 1.5), (0.0, 0.0)),
                  track((2.5, 5.0), (0.5, 0.0))):
        np.testing.assert_array_equal(carrot(other), held)


def test_with_a_mover_in_sight_the_carrot_is_still_held_where_the_path_turns_back():
    """Released from a turn hold, the carrot is the lookahead on, unless the
    path turns back before that: the robot goes out to the cusp first (a
    carrot past it would lie on the way back, behind the robot)."""
    from fpm_drake.fpm.guidance_step import _lookahead_carrot

    def unheld(path, progress, lookahead, resolution):  # (path length, held)
        return _lookahead_carrot(path, progress, lookahead, resolution)[2:]

    out_and_back = Polyline.of(np.array([[0.0, 0.0], [0.3, 0.0], [0.6, 0.0], [0.3, 0.004],
                                         [-1.0, 0.004]]))
    assert unheld(out_and_back, 0.0, 1.5, 0.1) == (pytest.approx(0.6), True)
    straight = Polyline.of(np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]]))
    assert unheld(straight, 0.2, 1.5, 0.1) == (pytest.approx(1.7), False)
    assert unheld(straight, 2.5, 1.5, 0.1) == (pytest.approx(3.0), False)  # the end


def test_in_an_l_bend_the_planned_heading_turns_at_the_bend():
    goal = (5.0, 4.5, 0.0)
    _, seen = along_poses(goal, l_bend(), (1.0, 0.0, math.pi / 2))
    first_leg = [out.planned_heading for pose, out in seen if pose[0] < 3.5]
    second_leg = [out.planned_heading for pose, out in seen if pose[1] > 1.5]
    assert first_leg and second_leg
    # Along each leg sideways (the shortcut may start the turn early, as far
    # as d_s allows), turned by about 90 degrees after the bend.
    assert all(abs(math.sin(h)) > math.cos(math.radians(30)) for h in first_leg)
    assert all(abs(math.cos(h)) > math.cos(math.radians(10)) for h in second_leg)


def test_the_admissible_headings_hold_from_the_robot_to_the_carrot():
    """A heading the step calls admissible keeps d_s at every pose from the
    robot's to the carrot's, so that passage alignment, which keeps its own
    target only where the plan admits it, cannot hold the robot short of a
    turn the plan placed ahead (the corridor mouth of a half-turn goal)."""
    goal = (7.0, 0.0, -math.pi / 2)
    memory, seen = along_poses(goal, room_and_dead_end(), (2.0, 0.0, math.pi / 2))
    poses = memory.poses
    bins = poses.admissible.shape[1]
    nearest = np.rint(np.arange(HEADING_BINS) * bins / HEADING_BINS).astype(int) % bins
    narrowed = 0
    for k, (_, out) in enumerate(seen):
        here = 0 if k == 0 else 1 + 4 * (k - 1)
        gaps = np.hypot(*(poses.X_WR[here:, :2] - out.carrot[:2]).T)
        j = here + int(gaps.argmin())
        carrot_s = poses.arc_length[j] - gaps.min()  # the carrot's path length, or less
        upto = here + int(np.count_nonzero(poses.arc_length[here:] <= carrot_s + 1e-9))
        allowed = np.flatnonzero(out.admissible_headings)
        stretch = poses.admissible[here:max(upto, here + 1)][:, nearest[allowed]]
        assert stretch.all(), f"pose {here}: a heading admitted here is not up to the carrot"
        narrowed += int(len(allowed) < poses.admissible[here, nearest].sum())
    assert narrowed > 0  # the stretch ahead narrowed the pose's own set somewhere


def test_a_half_turn_goal_gets_its_turn_where_it_fits():
    goal = (7.0, 0.0, -math.pi / 2)
    memory, seen = along_poses(goal, room_and_dead_end(), (2.0, 0.0, math.pi / 2))
    inside = [(pose, out) for pose, out in seen if pose[0] > 4.6]
    assert inside
    for pose, out in inside:
        # In the dead end the path and the planned heading are the goal's.
        assert abs(wrap_angle(pose[2] - goal[2])) < math.radians(10)
        if math.isfinite(out.planned_heading):
            assert abs(wrap_angle(out.planned_heading - goal[2])) < math.radians(10)
    # The turn is made in the room.
    turned = [pose for pose in memory.poses.X_WR if abs(wrap_angle(pose[2] - goal[2])) < 0.1]
    assert turned[0][0] < 4.0


def test_the_grid_planner_keeps_the_2d_path_and_gives_no_planned_clearance():
    config = dataclasses.replace(SE2_CONFIG, guidance=GuidanceParams(planner="grid"))
    observation = GuidanceObservation(
        time=0.0, robot_state=np.array([1.0, 0.0, math.pi / 2, 0.0, 0.0, 0.0]),
        goal=np.array([5.0, 4.5, 0.0]), occupancy=se2_occupancy(l_bend()))
    memory, output = guidance_step(config, GuidanceMemory(), observation)
    assert memory.poses is None and memory.path is not None
    assert math.isnan(output.planned_clearance)  # the notches keep d_s


# Mirror symmetry: a world mirrored y → −y gives the mirrored following.

MIRROR_GRID = GridSpec((-1.0, -5.5), 0.1, (111, 111))  # rows mirror about y = 0
MIRROR = np.array([1.0, -1.0, -1.0])


def mirror_cells():
    xs, ys = MIRROR_GRID.centres()
    return xs[None, :], ys[:, None]


def mirror_worlds():
    """(free cells, start, goal): an L bend, a half-turn goal in a dead end,
    and a room with boxes in it."""
    x, y = mirror_cells()
    bend = (((np.abs(y) < 0.55) & (x > -0.55) & (x < 5.55))
            | ((np.abs(x - 5.0) < 0.55) & (y > -0.55) & (y < 5.05)))
    dead_end = (((x > 0.0) & (x < 4.0) & (np.abs(y) < 2.0))
                | ((x >= 3.9) & (x < 8.0) & (np.abs(y) < 0.6)))
    room = (x > -0.5) & (x < 9.0) & (np.abs(y + 0.5) < 3.5)
    for cx, cy, hx, hy in ((2.5, 0.6, 0.4, 0.9), (5.0, -1.5, 0.6, 0.5), (6.5, 0.8, 0.3, 1.0)):
        room &= ~((np.abs(x - cx) <= hx) & (np.abs(y - cy) <= hy))
    return [(bend, (1.0, 0.0, math.pi / 2), (5.0, 4.5, 0.0)),
            (dead_end, (2.0, 0.0, math.pi / 2), (7.0, 0.0, -math.pi / 2)),
            (room, (0.5, -1.0, 0.3), (8.3, 1.5, 2.0))]


def mirror_step(memory, pose, goal, free):
    observation = GuidanceObservation(
        time=0.0, robot_state=np.array([*pose, 0.0, 0.0, 0.0]), goal=np.asarray(goal, float),
        occupancy=OccupancyGrid(MIRROR_GRID, ~free, clearance_map(~free, 0.1)))
    return guidance_step(SE2_CONFIG, memory, observation)


def mirrored_bins(admissible):
    """Per heading bin (k·2π/HEADING_BINS), the mirrored bin's value."""
    return admissible[(-np.arange(HEADING_BINS)) % HEADING_BINS]


@pytest.mark.parametrize("world", range(3))
def test_a_mirrored_world_gives_the_mirrored_carrot_and_heading(world):
    free, start, goal = mirror_worlds()[world]
    twin_free, twin_start, twin_goal = free[::-1].copy(), np.multiply(start, MIRROR), \
        np.multiply(goal, MIRROR)
    memory, _ = mirror_step(GuidanceMemory(), start, goal, free)
    twin, _ = mirror_step(GuidanceMemory(), twin_start, twin_goal, twin_free)
    assert memory.poses is not None and twin.poses is not None
    np.testing.assert_array_equal(memory.poses.X_WR * MIRROR, twin.poses.X_WR)
    held = 0
    for pose in memory.poses.X_WR:
        # The robot on each pose of the plan, and a little off it (turned
        # by a bin, and aside), as it would be when following.
        for offset in ((0.0, 0.0, 0.0), (0.04, 0.05, 0.13), (-0.03, -0.06, -0.2)):
            here = pose + np.array(offset)
            memory, output = mirror_step(memory, here, goal, free)
            twin, twin_output = mirror_step(twin, here * MIRROR, twin_goal, twin_free)
            assert memory.pose_progress == twin.pose_progress
            np.testing.assert_allclose(output.carrot * MIRROR, twin_output.carrot, atol=1e-9)
            assert (math.isnan(output.planned_heading)
                    == math.isnan(twin_output.planned_heading))
            if math.isfinite(output.planned_heading):
                assert abs(output.planned_heading + twin_output.planned_heading) <= 1e-9
            np.testing.assert_array_equal(mirrored_bins(output.admissible_headings),
                                          twin_output.admissible_headings)
            np.testing.assert_array_equal(output.planned_clearance,
                                          twin_output.planned_clearance)
            held += int(math.hypot(*(output.carrot[:2] - here[:2])) < PARAMS.lookahead - 1e-6)
    assert held  # the carrot was held (a turn, or the goal) somewhere on the way


def test_the_planned_clearance_is_what_the_pose_path_keeps_up_to_the_carrot():
    """Round the bend of the 1.1 m corridor the capsule keeps less than d_s:
    the step reports the least clearance of the path's poses from the
    robot's up to the carrot, what the controller's notches then keep
    (fpm.step.notch_safety_distance)."""
    goal = (5.0, 4.5, 0.0)
    memory, seen = along_poses(goal, l_bend(), (1.0, 0.0, math.pi / 2))
    poses = memory.poses
    for k, (_, out) in enumerate(seen):
        here = 0 if k == 0 else 1 + 4 * (k - 1)
        assert math.isfinite(out.planned_clearance)
        assert poses.clearance[here:].min() - 1e-12 <= out.planned_clearance
        # Some pose from the robot's on keeps just that.
        assert np.isin(out.planned_clearance, poses.clearance[max(here - 4, 0):])
    reported = [out.planned_clearance for _, out in seen]
    # Round the bend less than d_s, never less than the path keeps.
    assert min(reported) < SE2_CONFIG.safety_distance - 0.05
    assert min(reported) >= poses.kept_clearance - 1e-12


def test_a_wall_seen_across_the_pose_path_replans_at_once():
    """A first plan on a map of unknown (free) cells turns the body where the
    walls seen next leave no room: the next map update that takes the
    planned footprint's clearance replans before the replan period."""
    x, y = cell_centres()
    everything = np.ones(SE2_GRID.shape, bool)
    start, goal = (1.0, 0.0, 0.0), (4.0, 0.0, math.pi / 2)
    memory, first = se2_step(GuidanceMemory(), start, goal, everything)
    assert GuidanceStatus(*first.status).replans == 1

    def seen(free, version, t):
        occupied = ~free
        observation = GuidanceObservation(
            time=t, robot_state=np.array([*start, 0.0, 0.0, 0.0]), goal=np.asarray(goal, float),
            occupancy=OccupancyGrid(SE2_GRID, occupied,
                                    clearance_map(occupied, SE2_GRID.resolution), version))
        return guidance_step(SE2_CONFIG, memory, observation)

    # Walls far from the path: no replan before the period.
    far = everything & (y < 2.5)
    _, output = seen(far, 1, 0.2)
    assert GuidanceStatus(*output.status).replans == 1
    # A corridor 1.1 m wide round the path: the planned turn does not fit,
    # though the path's centre line keeps its 2-D clearance.
    corridor = everything & (np.abs(y) < 0.55)
    occupied = ~corridor
    assert _blocked(SE2_CONFIG, memory.path, clearance_map(occupied, SE2_GRID.resolution),
                    SE2_GRID, np.array(start[:2])) is None
    _, output = seen(corridor, 2, 0.2)
    assert GuidanceStatus(*output.status).replans == 2
    # The same map seen again (no new version): nothing to check.
    _, output = seen(corridor, 0, 0.2)
    assert GuidanceStatus(*output.status).replans == 1


def test_a_path_out_and_back_is_followed_out_first():
    """A path that goes out to where a turn fits and comes back passes the
    robot's place again: the robot's place on it stays on the way out
    until it has come to where the path turns back."""
    path = Polyline.of(np.array([[0.0, 0.0], [0.6, 0.0], [0.0, 0.004], [-1.0, 0.004]]))
    here = (0.0, 0.003)  # nearer the way back (1 mm) than the way out (3 mm)
    assert _progress(path, here, 0.0, 1.5, 0.1) == pytest.approx(0.0, abs=1e-9)
    # At the turn back the search goes on: the way back is found.
    assert _progress(path, (0.3, 0.002), 0.6, 1.5, 0.1) > 0.6


def test_a_periodic_replan_keeps_the_pose_path_unless_it_finds_a_shorter_way():
    """From a pose in the middle of a turn the search may place the turn the
    other way round: a periodic replan keeps the pose path being followed
    unless the new one is shorter by what counts as progress. A way the map
    opens is taken."""
    x, y = cell_centres()
    start, goal = (1.0, 0.0, 0.0), (6.0, 0.0, 0.0)
    long_wall = ~((np.abs(x - 3.0) < 0.15) & (y < 2.0))
    memory, _ = se2_step(GuidanceMemory(), start, goal, long_wall)
    poses = memory.poses
    pose = poses.X_WR[len(poses.X_WR) // 4]
    memory, _ = se2_step(memory, pose, goal, long_wall, t=0.05)  # follows it there
    period = SE2_CONFIG.guidance.replan_period
    kept, output = se2_step(memory, pose, goal, long_wall, t=period)
    assert GuidanceStatus(*output.status).replans == 2
    assert kept.poses is poses
    # The wall seen shorter: the straight way is shorter by far.
    short_wall = ~((np.abs(x - 3.0) < 0.15) & (y < -1.5))
    opened, output = se2_step(memory, pose, goal, short_wall, t=period)
    assert opened.poses is not poses
    assert opened.poses.arc_length[-1] < poses.arc_length[-1] - 1.0
