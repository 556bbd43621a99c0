"""Moving obstacles: the tracker against scripted motion, the scan's whole
movable objects, the keep-right rule, and closed-loop avoidance (issue 13)."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from fpm_drake.fpm.directions import direction_grid
from fpm_drake.fpm.parameters import TrackingParams
from fpm_drake.fpm.planar_scene import PlanarScene, range_scan
from fpm_drake.fpm.tracking import (
    Tracks,
    coast,
    passing_offset,
    predicted_obstacles,
    scan_blobs,
    update_tracks,
)

PERIOD = 0.05


def _track(positions, times, seed=0, noise=0.01):
    params = TrackingParams()
    rng = np.random.default_rng(seed)
    tracks = Tracks()
    for p, t in zip(positions, times):
        if p is None:  # occluded: no detection this step
            tracks = update_tracks(tracks, np.zeros((0, 2)), np.zeros(0), t, params)
        else:
            tracks = update_tracks(tracks, np.asarray([p]) + rng.normal(0.0, noise, 2),
                                   np.array([0.3]), t, params)
    return tracks


@pytest.mark.parametrize("seed", range(5))
def test_velocity_is_estimated_within_5_cm_per_s_after_one_second(seed):
    velocity = np.array([0.3 * math.cos(0.7), 0.3 * math.sin(0.7)])
    times = np.arange(0.0, 1.0 + 1e-9, PERIOD)
    tracks = _track([np.array([2.0, -1.0]) + velocity * t for t in times], times, seed=seed)
    assert len(tracks) == 1
    assert np.hypot(*(tracks.velocity[0] - velocity)) <= 0.05
    assert tracks.moving(TrackingParams())[0]


def test_a_track_is_kept_through_a_short_occlusion():
    velocity = np.array([0.3, 0.0])
    times = np.arange(0.0, 2.0 + 1e-9, PERIOD)
    occluded = (times > 1.0) & (times <= 1.2)  # 0.2 s unseen
    positions = [None if hidden else velocity * t for t, hidden in zip(times, occluded)]
    tracks = _track(positions, times)
    assert len(tracks) == 1 and tracks.ids[0] == 0  # the same track, not a new one
    assert np.hypot(*(tracks.velocity[0] - velocity)) <= 0.05
    # While unseen it is predicted on at its velocity from step to step (each
    # step used to add the whole time since it was last seen to the last
    # prediction: 0.045 m too far after these three steps, and growing with
    # the square of the steps).
    last_hidden = int(np.flatnonzero(occluded)[-1])
    hidden = _track(positions[:last_hidden + 1], times[:last_hidden + 1], noise=0.0)
    assert np.hypot(*(hidden.position[0] - velocity * times[last_hidden])) <= 0.02
    assert hidden.stamp == times[last_hidden] and hidden.last_seen[0] == pytest.approx(1.0)
    # Unseen for longer than forget_after, it is forgotten.
    params = TrackingParams()
    later = update_tracks(tracks, np.zeros((0, 2)), np.zeros(0),
                          times[-1] + params.forget_after + PERIOD, params)
    assert len(later) == 0


def test_detections_are_matched_nearest_pair_first_within_the_gate():
    """Greedy association: the nearest (track, detection) pair is matched
    first even where it takes a track's own nearest detection from another
    track; what is left unmatched within the gate starts a new track."""
    params = TrackingParams()
    tracks = update_tracks(Tracks(), [[0.0, 0.0], [0.3, 0.0]], [0.1, 0.1], 0.0, params)
    # Detection 0 lies 0.05 m from track 1 and 0.25 m from track 0, detection 1
    # 0.1 m beyond track 1: the nearest pair (track 1, detection 0) goes
    # first, then track 0 takes detection 1 if it is within its gate.
    detections = np.array([[0.25, 0.0], [0.4, 0.0], [5.0, 5.0]])
    updated = update_tracks(tracks, detections, [0.1, 0.1, 0.1], PERIOD, params)
    gate = params.gate + params.max_speed * PERIOD
    assert gate > 0.4  # track 0 reaches detection 1
    matched = updated.hits == 2
    assert list(updated.ids[matched]) == [0, 1]
    assert updated.position[1][0] == pytest.approx(0.3 + params.alpha * (0.25 - 0.3))
    assert updated.position[0][0] == pytest.approx(params.alpha * 0.4)
    # The far detection is a new track.
    assert len(updated) == 3 and updated.ids[2] == 2 and updated.hits[2] == 1
    # A tie goes to the lower track: two tracks as far from one detection.
    tied = update_tracks(tracks, [[0.15, 0.0]], [0.1], PERIOD, params)
    assert list(tied.hits) == [2, 1]


def test_coasting_tracks_move_on_at_their_velocity_and_grow_less_sure():
    tracks = Tracks(np.array([0, 1]), np.array([[1.0, 2.0], [0.0, 0.0]]),
                    np.array([[0.3, -0.1], [0.0, 0.0]]), np.array([0.25, 0.4]),
                    np.array([4.0, 3.5]), np.array([9, 9]), 2)
    assert tracks.stamp == 4.0  # positions for when it was last updated
    later = coast(tracks, 6.0, spread=0.05)
    np.testing.assert_allclose(later.position, [[1.6, 1.8], [0.0, 0.0]])
    # Grown for the time each has not been seen: 2 s and 2.5 s.
    np.testing.assert_allclose(later.radius, [0.35, 0.525])
    assert later.stamp == 6.0 and list(later.ids) == [0, 1]
    np.testing.assert_array_equal(later.last_seen, tracks.last_seen)  # not seen since


def test_after_a_blind_spell_old_tracks_are_not_matched_to_what_is_seen_now():
    """A mover tracked until 4 s, then no news for 3 s (the tracker takes
    nothing from a blind frame), then a standing column 3 m from it: the
    gate, grown with the time unseen, would match them (a mover's track at a
    place where nothing moves); tracking starts afresh instead."""
    params = TrackingParams()
    times = np.arange(0.0, 4.0 + 1e-9, PERIOD)
    tracks = _track([np.array([1.0, 0.0]) + np.array([0.5, 0.0]) * t for t in times], times,
                    noise=0.0)
    assert tracks.moving(params)[0]
    seen = update_tracks(tracks, np.array([[0.0, 3.0]]), np.array([0.3]), 7.0, params)
    assert len(seen) == 1 and seen.ids[0] != tracks.ids[0]
    assert np.allclose(seen.velocity, 0.0) and not seen.moving(params).any()


def test_a_standing_obstacle_is_not_moving():
    times = np.arange(0.0, 1.0 + 1e-9, PERIOD)
    tracks = _track([np.array([1.0, 1.0])] * len(times), times, noise=0.0)
    assert not tracks.moving(TrackingParams())[0]
    assert predicted_obstacles(tracks, (0.0, 0.0, 0.0), (0.0, 0.0), TrackingParams())[1].size == 0


def _blobs(scene, X_WR):
    directions = direction_grid(360)
    scan = range_scan(scene, np.asarray(X_WR, float), directions, 4.0)
    return scan_blobs(scan.ranges, scan.hit_movable, directions, scan.X_WR, 0.3, 1.3, 4.0)


def test_another_robot_is_a_whole_object_and_walls_are_not():
    walls = [[0.0, 1.0, 0.0, 6.0, 0.05], [0.0, -1.0, 0.0, 6.0, 0.05]]
    robot = [2.0, 0.2, 0.3, 0.2, 0.5]
    scene = PlanarScene(boxes=walls + [robot], movable_boxes=[False, False, True])
    centres, radii = _blobs(scene, (0.0, 0.0, 0.0))
    assert len(centres) == 1
    assert np.hypot(*(centres[0] - robot[:2])) < 0.3 and 0.2 < radii[0] < 0.6
    # The same walls, nothing movable: no object to track.
    assert len(_blobs(PlanarScene(boxes=walls), (0.0, 0.0, 0.0))[0]) == 0
    # A robot cut off by the range limit is not whole: not a detection.
    far = PlanarScene(boxes=[[3.9, 0.0, 0.0, 0.2, 0.5]], movable_boxes=[True])
    assert len(_blobs(far, (0.0, 0.0, 0.0))[0]) == 0


def _agent_ahead(x, v_x):
    params = TrackingParams()
    tracks = Tracks(np.array([0]), np.array([[x, 0.0]]), np.array([[v_x, 0.0]]),
                    np.array([0.5]), np.array([0.0]), np.array([params.confirm_hits]), 1,
                    np.array([True]))
    return tracks, params


@pytest.mark.parametrize("v_x", [-0.4, 0.0])
def test_a_robot_met_ahead_is_passed_on_the_right(v_x):
    tracks, params = _agent_ahead(3.0, v_x)
    offset = passing_offset(tracks, (0.0, 0.0, 0.0), (1.5, 0.0), params)
    np.testing.assert_allclose(offset, [0.0, -params.pass_offset])  # to the right (−y)
    # The same rule seen from the other robot: it too keeps to its right.
    mirrored = passing_offset(Tracks(np.array([0]), np.array([[0.0, 0.0]]),
                                     np.array([[-v_x, 0.0]]), np.array([0.5]), np.array([0.0]),
                                     np.array([params.confirm_hits]), 1, np.array([True])),
                              (3.0, 0.0, math.pi), (1.5, 0.0), params)
    np.testing.assert_allclose(mirrored, [0.0, -params.pass_offset], atol=1e-12)


def test_no_offset_for_a_robot_behind_moving_away_or_out_of_range():
    params = TrackingParams()
    for x, v_x in ((-2.0, 0.0), (3.0, 0.4), (params.meet_distance + 0.5, 0.0)):
        tracks, _ = _agent_ahead(x, v_x)
        assert not passing_offset(tracks, (0.0, 0.0, 0.0), (1.5, 0.0), params).any()
    # Near the target the offset shrinks (at most half the way): the goal is still reached.
    tracks, _ = _agent_ahead(1.0, 0.0)
    assert np.hypot(*passing_offset(tracks, (0.0, 0.0, 0.0), (0.2, 0.0), params)) <= 0.1


def test_room_to_pass_counts_the_heading_and_the_lateral_distance():
    from fpm_drake.fpm.capsule import Capsule
    from fpm_drake.fpm.tracking import met_agent, room_to_pass

    capsule, d_s = Capsule(radius=0.2, left=0.4, right=0.4), 0.3
    tracks, params = _agent_ahead(2.0, -0.3)
    met = met_agent(tracks, (0.0, 0.0, 0.0), (1.5, 0.0), params)
    np.testing.assert_allclose(met[0], [2.0, 0.0])
    # Facing along the way the capsule is 2·(0.2 + 0.4) wide across it: the
    # other (radius 0.5) needs 0.6 + 0.5 + 0.3 = 1.4 m of lateral distance.
    assert room_to_pass(capsule, met, (1.5, 0.0), d_s) == pytest.approx(1.4)
    # Turned side-on to the way it needs only Ca + r + d_s = 1.0 m.
    side_on = met_agent(tracks, (0.0, 0.0, math.pi / 2), (0.0, -1.5), params)
    assert room_to_pass(capsule, side_on, (0.0, -1.5), d_s) == pytest.approx(1.0)
    # 0.4 m apart across the way already: 0.6 m more to make.
    tracks.position[0] = [2.0, 0.4]
    shifted = met_agent(tracks, (0.0, 0.0, math.pi / 2), (0.0, -1.5), params)
    assert room_to_pass(capsule, shifted, (0.0, -1.5), d_s) == pytest.approx(0.6)


def test_with_few_directions_a_robot_evades_with_the_room_it_has():
    """Clutter 0.4 m all round (less than evade_room) and a mover coming head
    on: no full-speed evasion. With few directions to choose from (a seized
    wheel leaves two) a slower move that uses the room (evade_margin kept over
    the horizon) is taken; with all sixteen it is not (in the campaign such
    slow moves were struck more often than the FPM's own move)."""
    from fpm_drake.fpm.capsule import Capsule
    from fpm_drake.fpm.tracking import evasive_direction

    params = TrackingParams()
    tracks = Tracks(np.array([0]), np.array([[1.2, 0.0]]), np.array([[-0.4, 0.0]]),
                    np.array([0.3]), np.array([0.0]), np.array([params.confirm_hits]), 1,
                    np.array([False]))
    directions = np.linspace(-math.pi, math.pi, 16, endpoint=False)
    capsule = Capsule(radius=0.2, left=0.4, right=0.4)
    assert evasive_direction(capsule, tracks, (0.0, 0.0, 0.0), [0.4] * 16, params, 0.5,
                             directions) is None
    best = evasive_direction(capsule, tracks, (0.0, 0.0, 0.0), [0.4] * 16, params, 0.5,
                             directions, less_room=True)
    assert best is not None
    direction, speed, _ = best
    assert speed == pytest.approx((0.4 - params.evade_margin) / params.evade_horizon)
    assert math.cos(direction) < 0.0  # away from the mover, not toward it
    # With no room at all there is nothing to do.
    assert evasive_direction(capsule, tracks, (0.0, 0.0, 0.0), [0.1] * 16, params, 0.5,
                             directions, less_room=True) is None


def test_an_evading_robot_steps_out_of_a_movers_path_rather_than_run_ahead_of_it():
    """A mover 1.4 m away on the wide robot's left, coming at it at 0.4 m/s,
    room all round: judged over the move alone, backing along the mover's path
    (at -112.5°) kept it farthest; judged with the robot standing after the
    move, it steps out of the path along its narrow axis."""
    from fpm_drake.fpm.capsule import Capsule
    from fpm_drake.fpm.step import EVASION_DIRECTIONS
    from fpm_drake.fpm.tracking import evasive_direction

    params = TrackingParams()
    tracks = Tracks(np.array([0]), np.array([[0.0, 1.4]]), np.array([[0.0, -0.4]]),
                    np.array([0.3]), np.array([0.0]), np.array([params.confirm_hits]), 1)
    capsule = Capsule(radius=0.208, left=0.444, right=0.444)
    direction, speed, _ = evasive_direction(capsule, tracks, (0.0, 0.0, 0.0),
                                            [5.0] * len(EVASION_DIRECTIONS), params, 0.5,
                                            EVASION_DIRECTIONS)
    assert abs(math.cos(direction)) > 0.9 and speed == 0.5


def test_a_crossing_mover_that_struck_the_robot_is_avoided():
    """moving_crossing at v_max, seed 0: without tracking a mover strikes the
    robot (measured 2026-12-15: seeds 0, 5, 9, 10, 11 of 0–11); with it the
    robot reaches the goal untouched (all 12)."""
    from fpm_drake.generators import moving_crossing
    from fpm_drake.simulation import simulate

    scenario = moving_crossing(count=4, speed=0.5, seed=0)
    blind = dataclasses.replace(scenario, controller=dataclasses.replace(
        scenario.controller, tracking=dataclasses.replace(scenario.controller.tracking,
                                                          enabled=False)))
    assert simulate(blind, log_pmfs=False).summary["contacts"] > 0
    summary = simulate(scenario, log_pmfs=False).summary
    assert summary["success"] and summary["contacts"] == 0
    assert summary["fastest_mover_mps"] == pytest.approx(0.5)
    assert not summary["movers_outpace_robot"]


def test_two_wide_robots_meeting_in_a_corridor_both_pass():
    """The paper's Fig. 1 (diagrams/corridor_meeting.yaml): head on in a 2.5 m
    corridor, each robot deciding alone. Both reach their goals without
    contact and pass each other inside the corridor — neither backs out and
    goes round outside."""
    import numpy as np

    from fpm_drake.scenario import load_scenario
    from fpm_drake.simulation import simulate

    scenario = load_scenario(Path(__file__).parents[1] / "diagrams" / "corridor_meeting.yaml")
    result = simulate(scenario, log_pmfs=False)
    summary, trajectory = result.summary, result.trajectory
    assert summary["success"] and summary["contacts"] == 0
    assert summary["other_robots_time_to_goal_s"]["oncoming"] is not None
    half_width = scenario.world.walls[0].start[1]
    for name in ("y", "oncoming_y"):
        assert np.abs(trajectory[name]).max() < half_width
    # Neither retreated behind its own start.
    assert trajectory["x"].min() > -0.5 and trajectory["oncoming_x"].max() < 10.5


@pytest.mark.parametrize("seed", [0, 1])
def test_two_robots_make_room_for_each_other_in_a_2_m_corridor(seed):
    """A 2.0 m corridor (generators.corridor): two side-on robots need
    2·Ca + 3·d_s = 1.72 m to pass. Before the make-room step both turned
    side-on and stood 0.36 m apart across the corridor for 34 s (seed 0),
    then one backed out and went round outside (a timeout at 80 s). Now each
    steps to its right and they pass inside the corridor. Seed 1: with the
    tracker's coasting fixed, one robot, pressed within 4 cm of the wall by
    its step aside and a turn, was held there for 40 s by the keep-right
    target shifted into that wall (a timeout); the target now keeps right
    only where there is room on the right."""
    from fpm_drake.fpm.safety import MAKING_ROOM
    from fpm_drake.generators import corridor
    from fpm_drake.simulation import simulate

    result = simulate(corridor(width=2.0, seed=seed), log_pmfs=False)
    summary, trajectory = result.summary, result.trajectory
    assert summary["success"] and summary["contacts"] == 0
    assert summary["other_robots_time_to_goal_s"]["oncoming"] is not None
    assert (trajectory["translational_safety_status"] == MAKING_ROOM).any()
    assert np.abs(trajectory["y"]).max() < 1.0 and np.abs(trajectory["oncoming_y"]).max() < 1.0
    assert trajectory["x"].min() > -0.5 and trajectory["oncoming_x"].max() < 10.5


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 3])
def test_two_robots_pass_side_on_in_a_1_6_m_corridor(seed):
    """A 1.6 m corridor (generators.corridor): broadside neither robot can
    pass the other keeping d_s, side-on both can keeping d_s/2 (2 × 0.4 m
    of bodies and three gaps of 0.27 m). Each turns side-on, steps right
    and passes inside the corridor with the shared d_s; before, they stood
    apart until one backed out (0 of 4 seeds in the moving suite)."""
    from fpm_drake.generators import corridor
    from fpm_drake.simulation import simulate

    result = simulate(corridor(width=1.6, seed=seed), log_pmfs=False)
    summary, trajectory = result.summary, result.trajectory
    assert summary["success"] and summary["contacts"] == 0
    assert summary["other_robots_time_to_goal_s"]["oncoming"] < 40.0
    assert summary["min_clearance_m"] > 0.1
    assert np.abs(trajectory["y"]).max() < 0.8 and np.abs(trajectory["oncoming_y"]).max() < 0.8
    assert trajectory["x"].min() > -0.5 and trajectory["oncoming_x"].max() < 10.5


@pytest.mark.parametrize("width", [2.0, pytest.param(1.6, marks=pytest.mark.slow)])
def test_two_robots_meeting_at_a_junction_both_arrive_untouched(width):
    """Corridors meeting at 90° (generators.junction, seed 0): the other robot
    comes out of the side corridor and turns toward the robot's start while
    the robot goes by; both reach their goals, no contact. At 1.6 m the
    joining robot's turn round the corner needs the heading plan. With eq.
    6's notches: with finite-move ones (``translational.travel``) the robots
    meet later and elsewhere, and at 1.6 m the through robot backs out and
    goes round outside the corridor, arriving at 78.75 s of the 80 — too near
    the limit to pin (docs/design.md §8.12)."""
    from fpm_drake.generators import junction
    from fpm_drake.simulation import simulate

    scenario = junction(width=width, angle=math.pi / 2, seed=0)
    scenario = dataclasses.replace(scenario, controller=dataclasses.replace(
        scenario.controller, translational=dataclasses.replace(
            scenario.controller.translational, travel=0.0)))
    result = simulate(scenario, log_pmfs=False)
    summary, trajectory = result.summary, result.trajectory
    assert summary["success"] and summary["contacts"] == 0
    assert summary["other_robots_time_to_goal_s"]["joining"] is not None
    # The other robot came down the side corridor (from y > 3 m) into the main one.
    assert trajectory["joining_y"][0] > 3.0 and abs(trajectory["joining_y"][-1]) < 0.5


def test_a_robot_the_governor_holds_in_a_jam_slides_out_of_it():
    """Junction 2.5 m at 45°, seed 2: at the side corridor's mouth passage
    alignment turns the joining robot until, 5 cm from the corner, the
    governor holds its turn and stops its move (the corner lies in the move's
    sector) — it stood so for the rest of the run. Held for JAM_TIME, it takes
    the move nearest the FPM's that the governor lets through."""
    from fpm_drake.generators import junction
    from fpm_drake.simulation import simulate

    summary = simulate(junction(width=2.5, angle=math.pi / 4, seed=2), log_pmfs=False).summary
    assert summary["success"] and summary["contacts"] == 0
    assert summary["other_robots_time_to_goal_s"]["joining"] is not None


def test_other_robots_arrivals_are_timed_and_an_unnamed_one_is_followed():
    """Each other robot's arrival is its own (not when the main robot got to
    its goal); an unnamed other robot is followed under the name the world
    gives it (robot_1); a robot that never arrives is named in the summary."""
    from fpm_drake.generators import _scenario
    from fpm_drake.scenario import GoalSpec, OtherRobotSpec, Pose2d, WorldSpec
    from fpm_drake.simulation import simulate

    near = OtherRobotSpec(start=Pose2d(0.0, 8.0, 0.0), goal=GoalSpec(x=1.5, y=8.0, theta=0.0))
    scenario = _scenario("early_other", "", (0.0, 0.0, 0.0), (5.0, 0.0, 0.0), WorldSpec(),
                         "capsule", "kinematic", 30.0, other_robots=[near])
    summary = simulate(scenario, log_pmfs=False).summary
    assert summary["success"]
    assert summary["other_robots_time_to_goal_s"]["robot_1"] < summary["time_to_goal_s"] - 2.0
    far = dataclasses.replace(near, name="far", goal=GoalSpec(x=60.0, y=8.0, theta=0.0))
    scenario = dataclasses.replace(scenario, other_robots=[far],
                                   simulation=dataclasses.replace(scenario.simulation,
                                                                  duration=15.0))
    summary = simulate(scenario, log_pmfs=False).summary
    assert summary["time_to_goal_s"] is not None  # the main robot got there and waited
    assert not summary["success"] and summary["outcome"] == "timeout"
    assert summary["other_robots_not_at_goal"] == ["far"]


def test_a_track_is_an_agent_only_while_it_is_seen_as_one():
    params = TrackingParams()
    tracks = Tracks()
    for k, seen_as_robot in enumerate([True, True, False]):
        tracks = update_tracks(tracks, [[1.0, 0.0]], [0.3], k * PERIOD, params,
                               agent=[seen_as_robot])
        assert len(tracks) == 1 and bool(tracks.agent[0]) is seen_as_robot
