"""Slipping through gaps the body fits: passage alignment, path guidance, the
final approach (docs/design.md §8.7–8.9)."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scenes import D_S, FITTED, doorway_scene

from fpm_drake.fpm import backend
from fpm_drake.fpm.capsule import Capsule, capsule_signed_distance, swept_clearance
from fpm_drake.fpm.directions import wrap_angle
from fpm_drake.fpm.parameters import FpmParams, PassageParams, TranslationalParams
from fpm_drake.fpm.planar_scene import PlanarScene
from fpm_drake.fpm.planner import (
    GridSpec,
    clearance_map,
)
from fpm_drake.fpm.step import decide_in_scene
from fpm_drake.fpm.translational import (
    approach_speed,
    final_approach,
    recede_direction,
    translational_decision,
)
from fpm_drake.generators import doorway, gap, generate, passed_through
from fpm_drake.scenario import load_scenario
from fpm_drake.simulation import simulate

# Static decisions with the paper's notches, for a move for ever (eq. 6): the
# rules here are those of a passage seen whole (finite moves: test_translational).
PARAMS = FpmParams(capsule=FITTED, translational=TranslationalParams(travel=0.0))


def limit_angle(width: float) -> float:
    """The least heading (relative to the travel direction) at which the fitted
    capsule clears both jambs by d_s: CL·|cos θ| + Ca + d_s ≤ w/2."""
    return math.acos((0.5 * width - FITTED.radius - D_S) / FITTED.left)


# --- the swept-capsule test ---------------------------------------------------

@settings(max_examples=60, deadline=None)
@given(heading=st.floats(-math.pi, math.pi), direction=st.floats(-math.pi, math.pi),
       travel=st.floats(0.0, 3.0),
       points=st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3)), min_size=1, max_size=6))
def test_swept_clearance_matches_sampling_the_motion(heading, direction, travel, points):
    # The capsule at `heading`, translated along `direction` by 0…travel: the
    # least signed distance to the points over finely sampled positions.
    p = np.array(points)
    capsule = Capsule(0.2, 0.4, 0.3)
    steps = np.linspace(0.0, travel, 301)
    u = np.array([math.cos(direction), math.sin(direction)])
    c, s = math.cos(heading), math.sin(heading)
    worst = math.inf
    for step in steps:
        rel = p - step * u  # points relative to the moved centre (robot frame)
        in_capsule = np.column_stack([c * rel[:, 0] + s * rel[:, 1],
                                      -s * rel[:, 0] + c * rel[:, 1]])
        worst = min(worst, float(np.min(capsule_signed_distance(capsule, in_capsule))))
    exact = float(swept_clearance(capsule, p, np.zeros(len(p)), [heading], direction,
                                  travel=travel)[0])
    assert exact == pytest.approx(max(worst, -capsule.radius), abs=travel / 300 + 1e-9) or (
        exact <= 0.0 and worst <= 0.0)


def test_a_nan_heading_sweeps_to_a_nan_clearance():
    # Nothing is known of a NaN heading: NaN (never +inf, which would pass
    # every clearance test), with or without exact_below.
    capsule = Capsule(0.3, 0.5, 0.5)
    for exact_below in (math.inf, 0.5):
        swept = swept_clearance(capsule, [[1.0, 0.0]], [0.0], [math.nan, 0.0], 0.0,
                                travel=1.0, exact_below=exact_below)
        assert math.isnan(swept[0]) and swept[1] == pytest.approx(-0.3)


def test_exact_below_only_drops_what_cannot_matter():
    rng = np.random.default_rng(3)
    p = rng.uniform(-4, 4, (300, 2))
    headings = np.linspace(-math.pi, math.pi, 36, endpoint=False)
    full = swept_clearance(FITTED, p, np.zeros(300), headings, 0.4)
    fast = swept_clearance(FITTED, p, np.zeros(300), headings, 0.4, exact_below=0.35)
    small = full < 0.35
    np.testing.assert_allclose(fast[small], full[small])
    assert np.all(fast[~small] >= 0.35)


# --- passage alignment on static decisions ------------------------------------

@pytest.mark.parametrize("x", [-3.0, -2.0, -1.5, -1.0])
def test_alignment_turns_the_capsule_to_fit_a_doorway(x):
    # Head on before a 1.2 m doorway: the paper's rotational FPM points the
    # front at a jamb; alignment targets a heading at which the capsule fits.
    scene = doorway_scene(1.2)
    aligned = decide_in_scene(PARAMS, scene, (x, 0.0, 0.0), (3.5, 0.0, 0.0))
    target = aligned.alignment.target_R
    assert target is not None
    assert abs(aligned.alignment.narrow_direction) < math.radians(5)  # through the door
    assert limit_angle(1.2) - 1e-6 <= abs(target) <= math.pi - limit_angle(1.2) + 1e-6
    assert aligned.rotational.phi_ori == pytest.approx(target, abs=math.radians(1))
    paper = dataclasses.replace(PARAMS, passage=PassageParams(enabled=False))
    unaligned = decide_in_scene(paper, scene, (x, 0.0, 0.0), (3.5, 0.0, 0.0))
    assert unaligned.alignment.target_R is None
    assert abs(unaligned.rotational.phi_ori) < limit_angle(1.2) - math.radians(10)


def test_a_robot_already_turned_is_not_turned_back():
    scene = doorway_scene(1.2)
    for heading in (math.pi / 2, -math.pi / 2):
        decision = decide_in_scene(PARAMS, scene, (-1.5, 0.0, heading), (3.5, 0.0, 0.0))
        new_heading = heading + decision.rotational.phi_ori
        relative = abs(math.remainder(new_heading, math.pi))  # to the travel direction 0
        assert relative >= limit_angle(1.2) - 1e-6
        assert decision.translational.v_out > 0.4  # and it moves through


def test_no_alignment_where_nothing_needs_it():
    wide = decide_in_scene(PARAMS, doorway_scene(2.4), (-2.0, 0.0, 0.0), (3.5, 0.0, 0.0))
    assert wide.alignment.target_R is None  # the capsule fits without turning
    impossible = decide_in_scene(PARAMS, doorway_scene(0.9), (-2.0, 0.0, 0.0),
                                 (3.5, 0.0, 0.0))
    assert impossible.alignment.target_R is None  # no heading fits with d_s
    circle = dataclasses.replace(PARAMS, capsule=Capsule.circle(0.6))
    assert decide_in_scene(circle, doorway_scene(1.2), (-2.0, 0.0, 0.0),
                           (3.5, 0.0, 0.0)).alignment.target_R is None


def test_no_alignment_for_a_retreat(monkeypatch):
    """A dead-end corridor 1.5 m wide with the goal beyond its end: the narrow
    outline's best way is straight back, away from the goal. That is no passage
    to turn for: alignment leaves the heading to the rest (it used to turn the
    capsule for the retreat at several headings)."""
    import fpm_drake.fpm.passage as passage

    scene = PlanarScene(boxes=[[-1.5, 0.75, 0.0, 5.0, 0.05], [-1.5, -0.75, 0.0, 5.0, 0.05],
                               [1.0, 0.0, math.pi / 2, 1.6, 0.05]])
    headings = np.arange(0.6, 2.6, 0.2)

    def targets():
        decisions = [decide_in_scene(PARAMS, scene, (0.0, 0.0, heading), (3.0, 0.3, 0.0))
                     for heading in headings]
        for heading, decision in zip(headings, decisions):
            # The narrow outline's best direction: straight back (world −x).
            assert abs(wrap_angle(decision.alignment.narrow_direction + heading - math.pi)) \
                < math.radians(5)
        return [decision.alignment.target_R for decision in decisions]

    assert all(target is None for target in targets())
    monkeypatch.setattr(passage, "leads_toward", lambda direction, goal_bearing: True)
    # The reference's helper is patched: the reference must run.
    monkeypatch.setattr(backend, "BACKEND", "numpy")
    assert any(target is not None for target in targets())


def test_the_sensed_map_grows_as_the_robot_sees_past_its_edge():
    """A map that covers only where the robot started grows, by whole cells
    and keeping what it holds, once a beam ends near its edge; not while the
    robot sees only walls well inside it, nor beyond max_cells."""
    from pydrake.systems.analysis import Simulator

    from fpm_drake.fpm.parameters import GuidanceParams
    from fpm_drake.fpm.planar_scene import RangeScan
    from fpm_drake.guidance import OccupancyMapper

    grid = GridSpec((-6.0, -6.0), 0.1, (121, 121))  # 12 m square round the origin
    ranges = np.full(360, 4.0)
    ranges[180] = 2.0  # a hit 2 m ahead (direction 0)

    def mapped(max_cells, poses, ranges=ranges):
        mapper = OccupancyMapper(grid, None, sensed=True, period=0.2, num_beams=360,
                                 max_range=4.0,
                                 guidance=GuidanceParams(map_margin=6.0, max_cells=max_cells))
        simulator = Simulator(mapper)
        context = simulator.get_mutable_context()
        for k, pose in enumerate(poses):
            mapper.scan_input.FixValue(context, RangeScan(ranges, np.zeros(360, bool),
                                                          np.array(pose), 0.2 * k))
            simulator.AdvanceTo(0.2 * k + 0.1)  # past the update at 0.2 k
        return mapper.occupancy_output.Eval(context)

    # At the start nothing is within 5 m (range + 1 m) of the edge: no growth.
    start = mapped(10**6, [(0.0, 0.0, 0.0)])
    assert start.grid == grid and start.occupied[grid.cell((2.0, 0.0))]
    # 3 m east the robot sees within a metre of the east edge: the map grows to
    # cover what it sees with the margin, and keeps the first hit.
    on = mapped(10**6, [(0.0, 0.0, 0.0), (3.0, 0.0, 0.0)])
    xs, ys = on.grid.centres()
    assert xs[0] <= 3.0 - 10.0 and xs[-1] >= 3.0 + 10.0  # range + margin all round
    assert ys[0] <= -10.0 and ys[-1] >= 10.0
    assert on.occupied[on.grid.cell((2.0, 0.0))] and on.occupied[on.grid.cell((5.0, 0.0))]
    assert np.sum(on.occupied) == 2
    assert on.clearance[on.grid.cell((8.0, 0.0))] == pytest.approx(3.0)
    # Where it sees no farther than walls 1.5 m round it, there: no growth.
    walled = mapped(10**6, [(0.0, 0.0, 0.0), (3.0, 0.0, 0.0)], np.full(360, 1.5))
    assert walled.grid == grid
    # Not past max_cells: the map stays as it is and maps what falls inside it.
    capped = mapped(grid.size, [(0.0, 0.0, 0.0), (3.0, 0.0, 0.0)])
    assert capped.grid == grid and capped.occupied[grid.cell((5.0, 0.0))]


@pytest.mark.parametrize("mode", ["sensed", "known"])
def test_a_goal_whose_way_leaves_the_starting_map_is_reached(mode):
    """An office floor (seed 102) whose goal is in the room above the start,
    with no door between them: the way goes round through four doors, as far
    as 10.6 m east, where a map of start and goal with the margin ends at
    x = 8.2 m. A sensed map that did not grow had no way once the robot saw
    the walls, nor a known map of that extent; the FPM alone then headed for
    the goal through the wall and stopped there. (A known map now covers the
    static obstacles too.)"""
    scenario = generate("office_floor", seed=102)
    scenario.controller.guidance.mode = mode
    result = simulate(scenario, mode="kinematic", log_pmfs=False)
    assert result.summary["outcome"] == "reached_goal"
    assert np.max(result.trajectory["x"]) > 9.0  # through the door at x 9.1-10.6 m


def guidance_on(grid, goal, tracks=False):
    """A PathGuidance alone in a Simulator, its inputs fixed by hand: (system,
    simulator, context, show(occupied), status())."""
    from pydrake.systems.analysis import Simulator

    from fpm_drake.fpm.guidance_step import OccupancyGrid
    from fpm_drake.fpm.parameters import GuidanceParams, TrackingParams
    from fpm_drake.fpm.planner import cost_model_for
    from fpm_drake.guidance import PathGuidance
    from fpm_drake.signals import GuidanceStatus

    params = GuidanceParams(resolution=grid.resolution)
    guidance = PathGuidance(params, cost_model_for(FITTED, D_S, params), 0.05, goal,
                            tracking=TrackingParams() if tracks else None)
    simulator = Simulator(guidance)
    context = simulator.get_mutable_context()
    guidance.goal_input.FixValue(context, goal)
    version = [0]

    def show(occupied):
        version[0] += 1
        guidance.occupancy_input.FixValue(context, OccupancyGrid(
            grid, occupied, clearance_map(occupied, grid.resolution), version[0]))

    def status():
        return GuidanceStatus(guidance.status_output.Eval(context))

    return guidance, simulator, context, show, status


def test_what_the_map_shows_is_neither_progress_nor_a_lack_of_it():
    """The guidance's stuck timer (stuck_time 6 s, stuck_progress 0.25 m)."""
    grid = GridSpec((0.0, 0.0), 0.1, (121, 201))
    empty = np.zeros(grid.shape, dtype=bool)
    walled = empty.copy()
    walled[10:, 100] = True  # x = 10 m from y = 1 m up: the way round is 3 m longer
    # A robot that follows the carrot at 0.4 m/s: the map shows the wall at
    # t = 1 s; the longer way is news, not a lack of progress (counted as one,
    # the robot would need 8 s to get 0.25 m below the shorter route's length).
    guidance, simulator, context, show, status = guidance_on(grid, (19.0, 6.0, 0.0))
    position = np.array([1.0, 6.0])
    guidance.robot_state_input.FixValue(context, [*position, 0.0, 0.0, 0.0, 0.0])
    show(empty)
    simulator.Initialize()
    for k in range(1, 241):
        if k == 20:
            show(walled)
        simulator.AdvanceTo(0.05 * k)
        carrot = guidance.carrot_output.Eval(context)[:2]
        position = position + 0.02 * (carrot - position) / np.linalg.norm(carrot - position)
        guidance.robot_state_input.FixValue(context, [*position, 0.0, 0.0, 0.0, 0.0])
    assert status().news > 2.5 and status().penalties == 0
    assert position[1] < 5.0  # on its way round the wall's lower end
    # A robot held in place whose map flickers between the two: penalised
    # stuck_time after its last progress, as with a map that stays.
    guidance, simulator, context, show, status = guidance_on(grid, (19.0, 6.0, 0.0))
    guidance.robot_state_input.FixValue(context, [1.0, 6.0, 0.0, 0.0, 0.0, 0.0])
    show(empty)
    simulator.Initialize()
    for k in range(1, 8):
        show(walled if k % 2 else empty)
        simulator.AdvanceTo(float(k))
        assert status().penalties == (1 if k >= 7 else 0)


def test_a_passage_the_map_shows_closed_twice_is_penalised():
    """A map flickering at a passage on the limit of what it lets through
    (open, closed, open, closed) would send the robot back and forth between
    that way and the long one round; found blocked the second time, the place
    is penalised."""
    grid = GridSpec((0.0, 0.0), 0.1, (121, 201))
    open_ = np.zeros(grid.shape, dtype=bool)
    open_[10:111, 100] = True  # a wall at x = 10 m from y = 1 to 11 m
    open_[55:66, 100] = False  # with a 1 m gap round y = 6 m
    closed = open_.copy()
    closed[55:66, 100] = True
    guidance, simulator, context, show, status = guidance_on(grid, (15.0, 6.0, 0.0))
    guidance.robot_state_input.FixValue(context, [8.0, 6.0, 0.0, 0.0, 0.0, 0.0])
    show(open_)
    simulator.Initialize()
    through = status().remaining
    # Closed: replanned at once round the wall's end. Open: back through the
    # gap at the next periodic replan. Closed again: round, and penalised.
    for t, gap_open, penalties in ((0.5, False, 0), (1.0, True, 0), (2.0, False, 1)):
        show(open_ if gap_open else closed)
        simulator.AdvanceTo(t + (0.7 if gap_open else 0.1))
        if gap_open:
            assert status().remaining == pytest.approx(through)
        else:
            assert status().remaining > through + 5.0
        assert status().penalties == penalties


def test_a_place_held_by_another_robot_is_penalised_more():
    """Held in place for stuck_time, the guidance penalises the place ahead;
    AGENT_PENALTY_FACTOR times as much when another robot (an agent track) is
    within AGENT_REACH, so that it gives way sooner, and such a penalty goes
    once the place is seen without the other robot."""
    from fpm_drake.fpm.guidance_step import AGENT_PENALTY_FACTOR, AGENT_REACH, PENALTY_COST
    from fpm_drake.fpm.tracking import Tracks

    grid = GridSpec((0.0, 0.0), 0.1, (121, 201))
    empty = np.zeros(grid.shape, dtype=bool)

    def tracks_at(place, agent=True):
        return Tracks(np.array([0]), np.array([place]), np.zeros((1, 2)), np.array([0.5]),
                      np.array([0.0]), np.array([5]), 1, np.array([agent]), 0.0)

    def held(other_at, agent=True):
        guidance, simulator, context, show, status = guidance_on(grid, (19.0, 6.0, 0.0),
                                                                 tracks=True)
        guidance.robot_state_input.FixValue(context, [1.0, 6.0, 0.0, 0.0, 0.0, 0.0])
        guidance.tracks_input.FixValue(context, tracks_at(other_at, agent))
        show(empty)
        simulator.Initialize()
        simulator.AdvanceTo(7.0)
        assert status().penalties == 1
        memory = context.get_abstract_state(guidance._memory).get_value()
        return memory.penalties[0][2], (guidance, simulator, context, status)

    cost, (guidance, simulator, context, status) = held((2.5, 6.0))
    assert cost == PENALTY_COST * AGENT_PENALTY_FACTOR
    assert held((1.0 + AGENT_REACH + 0.5, 6.0))[0] == PENALTY_COST  # too far
    assert held((2.5, 6.0), agent=False)[0] == PENALTY_COST  # a column, say
    # The other robot goes: the place it held is seen free, and the penalty goes.
    replans = status().replans
    guidance.tracks_input.FixValue(context, tracks_at((12.0, 1.0)))
    simulator.AdvanceTo(7.1)
    assert status().penalties == 0 and status().replans == replans + 1


# --- closed loop (kinematic) --------------------------------------------------

@pytest.mark.parametrize("width, angle, kind", [(1.1, 0.0, "walls"), (1.2, 0.0, "columns"),
                                                (1.2, math.pi / 6, "walls")])
def test_the_capsule_slips_through_narrow_gaps(width, angle, kind):
    scenario = gap(width, kind=kind, approach_angle=angle)
    result = simulate(scenario, log_pmfs=False)
    tr = result.trajectory
    assert result.summary["outcome"] == "reached_goal"
    assert passed_through(tr["x"], tr["y"], 0.0, 0.5 * width)
    assert result.summary["min_clearance_m"] > 0.0
    assert np.max(np.abs(np.sin(tr["theta"] - angle))) > math.sin(limit_angle(width) - 0.1)


def test_the_circle_does_not_pass_what_only_the_turned_capsule_fits():
    result = simulate(doorway(1.2, method="circle", duration=30.0), log_pmfs=False)
    tr = result.trajectory
    assert not passed_through(tr["x"], tr["y"], 0.0, 0.6)
    assert not result.summary["collided"]


SENSED_TRAP = """
name: sensed_trap
robot: {start: {x: 0.0, y: 0.0, theta: 0.0}}
goal: {x: 7.0, y: 0.0, theta: 0.0}
world:
  walls:        # a U open away from the goal, the robot inside it
    - {start: [2.5, -2.5], end: [2.5, 2.5]}
    - {start: [-1.5, 2.5], end: [2.5, 2.5]}
    - {start: [-1.5, -2.5], end: [2.5, -2.5]}
simulation: {mode: kinematic, duration: 90.0}
controller: {guidance: {mode: %s}}
"""


def test_sensed_guidance_finds_its_way_round_a_wall_it_did_not_know():
    sensed = simulate(load_scenario(data=SENSED_TRAP % "sensed"), log_pmfs=False)
    assert sensed.summary["outcome"] == "reached_goal"
    assert sensed.trajectory["guidance_replans"][-1] > 1
    assert np.min(sensed.trajectory["x"]) < -1.5  # out of the U's open end
    alone = simulate(load_scenario(data=SENSED_TRAP % "none"), log_pmfs=False)
    assert alone.summary["outcome"] == "stuck"  # the FPM alone stays in the U


def wall_across(x: float) -> np.ndarray:
    """Scan points of a wall across the way at ``x``, 2 cm apart."""
    return np.column_stack([np.full(201, x), np.linspace(-2.0, 2.0, 201)])


def test_the_final_approach_brakes_to_a_stop_at_the_goal_without_creeping():
    """With a deceleration the approach moves at √(2·a·d) (at most v_max and
    the distance in one step), no slower than eq. (15)'s speed for the
    goal's grade; without one, at eq. (15)'s. Stepped at the control period,
    it arrives within the goal's 5 cm from 1 m in about the time of the
    braking profile, where eq. (15)'s linear slow-down takes ε/v_max·ln(20),
    and its last step ends at the goal, not about it."""
    t, period = PARAMS.translational, PARAMS.control_period
    paper = dataclasses.replace(t, approach_deceleration=0.0)
    for d in (0.001, 0.01, 0.1, 0.3, 1.0):
        grade = min(1.0, d / t.epsilon) * (t.v_max - t.v_min) + t.v_min
        assert approach_speed(paper, d, period) == pytest.approx(grade)
        braking = min(t.v_max, math.sqrt(2.0 * t.approach_deceleration * d), d / period)
        assert approach_speed(t, d, period) == pytest.approx(max(grade, braking))
        assert grade <= approach_speed(t, d, period) <= t.v_max
        assert approach_speed(t, d, period) * period <= d + 1e-15

    def time_to_arrive(params, until=0.05):
        d, time = 1.0, 0.0
        while d > until:
            d -= approach_speed(params, d, period) * period
            time += period
        return time, d

    braking, _ = time_to_arrive(t)
    assert braking < 1.0 / t.v_max + t.v_max / t.approach_deceleration
    creeping, _ = time_to_arrive(paper)
    assert creeping > t.epsilon / t.v_max * math.log(20.0) - period
    assert creeping > 2.0 * braking
    steps, left = time_to_arrive(t, until=1e-9)  # it comes to the goal itself
    assert abs(left) < 1e-9 and steps < braking + 1.0


def test_the_final_approach_comes_as_near_as_a_goal_set_near_a_wall():
    """A goal 0.9 m ahead whose capsule stands 0.19 m (< d_s) from a wall
    beyond it: the approach is made (the goal chose that clearance); not
    with a column on the way, nor to a goal at which the capsule would
    overlap the wall."""
    wall = wall_across(1.3)
    none = np.zeros(len(wall))
    assert final_approach(PARAMS, wall, none, (0.9, 0.0)) > 0.0
    on_the_way = np.vstack([wall, [[0.45, 0.1]]])
    assert final_approach(PARAMS, on_the_way, np.append(none, 0.1), (0.9, 0.0)) is None
    # A column beside the way, 0.25 m from the swept capsule: more than the
    # goal's 0.19 m but less than d_s, and not near the goal: d_s holds for it.
    beside = np.vstack([wall, [[0.45, FITTED.left + FITTED.radius + 0.25 + 0.1]]])
    assert final_approach(PARAMS, beside, np.append(none, 0.1), (0.9, 0.0)) is None
    assert final_approach(PARAMS, wall_across(1.1), none, (0.95, 0.0)) is None


ROOM_CORNER = """
name: room_corner
robot: {start: {x: 11.0, y: 0.0, theta: 3.141592653589793}}
goal: {x: 4.9, y: 1.2, theta: 1.5707963267948966}
world:
  walls:        # a 4 m room with a 1.2 m door in its east wall
    - {start: [4.0, -2.0], end: [4.0, 2.0]}
    - {start: [4.0, -2.0], end: [8.0, -2.0]}
    - {start: [4.0, 2.0], end: [8.0, 2.0]}
    - {start: [8.0, -2.0], end: [8.0, -0.6]}
    - {start: [8.0, 0.6], end: [8.0, 2.0]}
simulation: {mode: kinematic, duration: 40.0}
"""


def test_a_goal_in_a_room_corner_nearer_than_d_s_to_its_walls_is_reached():
    """The goal pose leaves the capsule 0.2 m from the west wall: the FPM's
    notches (for the straight line on for ever) held the robot 0.9 m off it
    until the time ran out."""
    result = simulate(load_scenario(data=ROOM_CORNER), log_pmfs=False)
    assert result.summary["outcome"] == "reached_goal"
    assert not result.summary["collided"]


def test_recede_from_a_wall_the_notches_leave_no_way_from():
    """The capsule 0.14 m in front of a wall: eq. (7) leaves each return only
    the directions straight away from it, and together the returns leave
    none (μ_o^t = 0 all round). Recede backs away at its speed, the goal's way
    among the directions that gain the most; off (the paper) it stands."""
    wall = wall_across(0.35)
    none = np.zeros(len(wall))
    decision = translational_decision(PARAMS, wall, none, (3.0, 0.0))
    assert decision.mu_obstacle.max() == 0.0
    assert decision.v_out == PARAMS.translational.recede_speed > 0.0
    assert abs(wrap_angle(decision.phi_out - math.pi)) <= math.radians(15.0)
    paper = dataclasses.replace(PARAMS, translational=dataclasses.replace(
        PARAMS.translational, recede_speed=0.0))
    assert translational_decision(paper, wall, none, (3.0, 0.0)).v_out == 0.0
    # Not at the goal (the final approach and the goal's slow-down decide).
    assert translational_decision(PARAMS, wall, none, (0.2, 0.2)).v_out == 0.0
    # A non-finite return is left out.
    blurred = recede_direction(PARAMS, np.vstack([wall, [[np.nan, 0.0]]]), np.append(none, 0.0),
                               (3.0, 0.0), decision.mu_obstacle)
    assert blurred == pytest.approx(decision.phi_out, abs=1e-9)


def test_no_recede_where_no_move_gains_clearance():
    """Crosswise in a corridor 5 cm wider than the capsule is long: along the
    corridor gains only rounding, across it loses; no recede."""
    half = FITTED.left + FITTED.radius + 0.05
    x = np.linspace(-4.0, 4.0, 401)
    walls = np.vstack([np.column_stack([x, np.full_like(x, half)]),
                       np.column_stack([x, np.full_like(x, -half)])])
    mu_obstacle = np.zeros(PARAMS.num_directions)  # as if the notches left nothing
    assert recede_direction(PARAMS, walls, np.zeros(len(walls)), (3.0, 0.0),
                            mu_obstacle) is None


FACING_WALL = """
name: facing_wall
robot: {start: {x: 0.0, y: 0.0, theta: 0.0}}
goal: {x: 3.0, y: 0.0, theta: 0.0}
world:
  walls:        # 0.15 m in front of the body, the way round past its end
    - {start: [0.4, -3.0], end: [0.4, 1.0]}
simulation: {mode: kinematic, duration: 30.0}
controller:
  translational: {recede_speed: %s}
  guidance: {plan_clearance_margin: %s}
"""


def test_a_robot_started_against_a_wall_backs_off_and_goes_round_it():
    """Nearer than d_s to a wall every notch of eq. (7) blocks: recede backs
    the robot off, and so do notches that keep the pose path's clearance
    (the path leaves from the nearest pose that keeps it); with neither it
    stands."""
    for recede, margin in ((0.1, -1.0), (0.0, 0.05)):
        result = simulate(load_scenario(data=FACING_WALL % (recede, margin)), log_pmfs=False)
        assert result.summary["outcome"] == "reached_goal"
        assert not result.summary["collided"]
    stood = simulate(load_scenario(data=FACING_WALL % (0.0, -1.0)), log_pmfs=False)
    assert stood.summary["outcome"] != "reached_goal"
    assert np.ptp(stood.trajectory["x"]) < 0.05


LEDGE = """
name: ledge
robot: {start: {x: -1.0, y: 0.0, theta: 0.0}}
goal: {x: 6.0, y: 0.0, theta: 0.0}
simulation: {duration: 75.0}
controller: {guidance: {planner: grid}}
world:
  boxes:
  - {name: block, x: 2.5, y: -0.6, length: 3.0, width: 4.8}
  walls:
  - {name: top, start: [-2.0, 3.0], end: [8.0, 3.0]}
  - {name: bottom, start: [-2.0, -3.0], end: [8.0, -3.0]}
  - {name: left, start: [-2.0, -3.0], end: [-2.0, 3.0]}
  - {name: right, start: [8.0, -3.0], end: [8.0, 3.0]}
"""


def test_a_passage_entered_round_a_corner_is_taken_with_notches_for_a_finite_move():
    """A room whose only way from start to goal is a passage 1.15 m clear and
    3 m long between a block and the wall (plant mode). The path leads into
    it round the block's corner, and the straight line to the carrot, for
    ever, meets the far wall: with eq. (6)'s notches every way in was notched
    and the robot hovered at the mouth until the timeout. With notches for a
    0.5 m move (``translational.travel``) it goes through. The test is of
    the 2-D plan's carrot (with the SE(2) plan's it goes through either way)."""
    scenario = load_scenario(data=LEDGE)
    summary = simulate(scenario, log_pmfs=False).summary
    assert summary["outcome"] == "reached_goal" and summary["contacts"] == 0
    translational = dataclasses.replace(scenario.controller.translational, travel=0.0)
    for_ever = dataclasses.replace(scenario, controller=dataclasses.replace(
        scenario.controller, translational=translational))
    assert simulate(for_ever, log_pmfs=False).summary["outcome"] != "reached_goal"
