"""The robot's control step as a pure function, without Drake: what it
commands from a fresh memory, how it holds the robot on bad input, the
seized-wheel check over steps, and that the memory it returns is the next
step's."""

import copy
import dataclasses
import math

import numpy as np
import pytest

from fpm_drake.fpm.capsule import Capsule
from fpm_drake.fpm.commands import ActuatorStatus, SafetyStatus, TranslationalCommand
from fpm_drake.fpm.parameters import FpmParams, OmniWheelParams
from fpm_drake.fpm.planar_scene import PlanarScene
from fpm_drake.fpm.safety import OK, STOPPED_INVALID_INPUT
from fpm_drake.fpm.step import (
    STOPPED,
    ControllerMemory,
    control_step,
    notch_safety_distance,
    observe_scene,
)

pytestmark = pytest.mark.fast

PARAMS = FpmParams()
WHEELS = OmniWheelParams()


def observe(scene, X_WR, goal, t=0.0, measured=None, robot_state=None):
    """What the sensors would give (the planar-scene twins of the Drake sensors)."""
    return observe_scene(PARAMS, scene, X_WR, goal, t, robot_state, measured)


def test_an_open_world_drives_toward_the_goal_through_eq_23():
    memory = control_step(PARAMS, WHEELS, ControllerMemory.initial(PARAMS.num_directions),
                          observe(PlanarScene(), np.zeros(3), (3.0, 1.0, 0.0)))
    command = TranslationalCommand(*memory.translational_command)
    assert math.atan2(command.v_y, command.v_x) == pytest.approx(math.atan2(1.0, 3.0), abs=0.02)
    assert math.hypot(command.v_x, command.v_y) > 0.4
    assert SafetyStatus(*memory.translational_safety).status == OK
    J = WHEELS.jacobian
    np.testing.assert_allclose(memory.wheel_speeds, J @ memory.twist, atol=1e-12)
    assert np.abs(memory.wheel_speeds).max() <= WHEELS.max_wheel_speed + 1e-12


def test_a_non_finite_pose_holds_the_robot_and_keeps_its_direction():
    first = control_step(PARAMS, WHEELS, ControllerMemory.initial(PARAMS.num_directions),
                         observe(PlanarScene(), np.zeros(3), (3.0, 0.0, 0.0)))
    bad = observe(PlanarScene(), np.zeros(3), (3.0, 0.0, 0.0), t=0.05,
                  robot_state=np.array([math.nan, 0.0, 0.0, 0.0, 0.0, 0.0]))
    held = control_step(PARAMS, WHEELS, first, bad)
    assert SafetyStatus(*held.translational_safety).status == STOPPED_INVALID_INPUT
    np.testing.assert_array_equal(held.twist, 0.0)
    np.testing.assert_array_equal(held.wheel_speeds, 0.0)
    assert TranslationalCommand(*held.translational_command).direction == \
        TranslationalCommand(*first.translational_command).direction


def test_a_wheel_that_stands_at_two_steps_while_driven_stops_the_robot():
    memory = ControllerMemory.initial(PARAMS.num_directions)
    goal, period = (5.0, 0.0, 0.0), PARAMS.control_period
    statuses = []
    for k in range(4):
        measured = memory.wheel_speeds.copy()
        measured[2] = 0.0  # wheel 3 is seized
        memory = control_step(PARAMS, WHEELS, memory,
                              observe(PlanarScene(), np.zeros(3), goal, t=k * period,
                                      measured=measured))
        statuses.append(ActuatorStatus(*memory.actuator_status))
    assert statuses[0].response == 0 and statuses[-1].failed_wheel == 3
    assert statuses[-1].response == STOPPED
    np.testing.assert_array_equal(memory.wheel_speeds, 0.0)  # nothing to evade: it stands


def test_the_step_is_a_function_of_its_inputs():
    scene = PlanarScene([[2.0, 0.3, 0.3], [2.0, -1.2, 0.3]])
    observation = observe(scene, np.array([0.0, 0.0, 0.2]), (4.0, 0.0, 0.0))
    start = ControllerMemory.initial(PARAMS.num_directions, keep_pmfs=True)
    a = control_step(PARAMS, WHEELS, start, observation)
    b = control_step(PARAMS, WHEELS, start, observation)
    for name, vector in a.vectors().items():
        np.testing.assert_array_equal(vector, b.vectors()[name])
    assert a.translational_mu_mix is not None and a.translational_mu_mix.min() < 1.0
    np.testing.assert_array_equal(start.translational_mu_mix, 1.0)  # the input is not changed


@pytest.mark.fast
@pytest.mark.parametrize("keep_pmfs", [False, True])
def test_a_memory_made_from_one_vector_is_views_of_it_and_gives_it_back(keep_pmfs):
    scene = PlanarScene([[2.0, 0.3, 0.3]])
    observation = observe(scene, np.array([0.0, 0.0, 0.2]), (4.0, 0.0, 0.0))
    stepped = control_step(PARAMS, WHEELS, ControllerMemory.initial(
        PARAMS.num_directions, keep_pmfs=keep_pmfs), observation)
    joined = np.concatenate(list(stepped.vectors().values()))
    memory = ControllerMemory.from_vector(joined.copy(), PARAMS.num_directions, keep_pmfs)
    assert memory.vectors().keys() == stepped.vectors().keys()
    for name, vector in stepped.vectors().items():
        np.testing.assert_array_equal(getattr(memory, name), vector)
    assert (memory.translational_mu_mix is None) == (not keep_pmfs)
    vector = memory.as_vector()
    assert np.shares_memory(vector, memory.twist)
    vector[ControllerMemory.layout(PARAMS.num_directions, keep_pmfs)["twist"]] = 7.0
    np.testing.assert_array_equal(memory.twist, 7.0)
    # A copy with a field replaced is joined from its own fields.
    replaced = dataclasses.replace(memory, stopped_steps=np.array([3.0]))
    assert replaced.as_vector()[ControllerMemory.layout(
        PARAMS.num_directions, keep_pmfs)["stopped_steps"]] == 3.0
    assert memory.stopped_steps[0] != 3.0
    # A copy holds its fields alone: written into, it still joins them.
    copied = copy.deepcopy(memory)
    copied.twist[:] = 9.0
    np.testing.assert_array_equal(copied.as_vector()[ControllerMemory.layout(
        PARAMS.num_directions, keep_pmfs)["twist"]], 9.0)


def test_the_notches_keep_what_the_pose_path_keeps_where_that_is_less_than_d_s():
    d_s = PARAMS.translational.safety_distance
    margin = PARAMS.guidance.plan_clearance_margin
    assert notch_safety_distance(PARAMS, None) == d_s  # no pose path followed
    assert notch_safety_distance(PARAMS, math.nan) == d_s
    assert notch_safety_distance(PARAMS, 1.0) == d_s  # roomy: d_s
    assert notch_safety_distance(PARAMS, 0.25) == pytest.approx(0.25 - margin)
    assert notch_safety_distance(PARAMS, 0.0) == pytest.approx(0.5 * d_s)  # the floor
    off = dataclasses.replace(PARAMS, guidance=dataclasses.replace(
        PARAMS.guidance, plan_clearance_margin=-1.0))
    assert notch_safety_distance(off, 0.25) == d_s


def corridor(width: float) -> PlanarScene:
    """Two walls along y, ``width`` apart, round the robot at the origin."""
    half = 0.5 * width + 0.05
    return PlanarScene(boxes=[[half, 2.0, 0.0, 0.05, 6.0], [-half, 2.0, 0.0, 0.05, 6.0]])


def one_step(params, seen, **changes) -> ControllerMemory:
    """The memory after one control step from rest on the observation
    ``seen`` with ``changes`` made to it."""
    return control_step(params, WHEELS, ControllerMemory.initial(params.num_directions),
                        dataclasses.replace(seen, **changes))


def test_a_corridor_the_plan_passes_with_less_than_d_s_is_not_notched_shut():
    """The 1.0 m x 0.4 m body's capsule in a 1.1 m corridor, off its middle
    by 6 cm, keeps less than d_s to the nearer wall: every notch of eq. (7)
    blocks the way along the corridor and the robot moves away from the wall
    only. With the pose path's clearance the way along it is open."""
    params = dataclasses.replace(PARAMS, capsule=Capsule(0.22, 0.3, 0.3))
    X_WR, goal = np.array([0.06, 0.0, 0.0]), (0.06, 3.0, 0.0)
    seen = observe_scene(params, corridor(1.1), X_WR, goal)

    def along(planned_clearance):
        memory = one_step(params, seen, planned_clearance=planned_clearance)
        return TranslationalCommand(*memory.translational_command).v_y

    assert along(None) < 0.2
    assert along(0.25) > 0.4


def _robot_met(position, velocity=(0.0, 0.0), radius=0.3, agent=True):
    """A track, confirmed, at ``position`` (world): another robot (an agent
    track), or with ``agent`` False a mover."""
    from fpm_drake.fpm.tracking import Tracks

    hits = PARAMS.tracking.confirm_hits
    return Tracks(np.array([0]), np.array([position], dtype=float),
                  np.array([velocity], dtype=float), np.array([radius]), np.array([0.0]),
                  np.array([hits]), 1, np.array([agent]))


def _both(*tracks):
    """The tracks of :func:`_robot_met` as one set."""
    from fpm_drake.fpm.tracking import Tracks

    return Tracks(np.arange(len(tracks)), np.vstack([t.position for t in tracks]),
                  np.vstack([t.velocity for t in tracks]),
                  np.concatenate([t.radius for t in tracks]), np.zeros(len(tracks)),
                  np.concatenate([t.hits for t in tracks]), len(tracks),
                  np.concatenate([t.agent for t in tracks]))


def test_the_d_s_shared_passing_is_what_both_robots_can_keep():
    """Side-on on the right of a corridor, another robot (radius 0.3 m) met
    ahead or beside: the largest d for which the room across the way holds
    three gaps of d, never less than passing_share·d_s; none where d_s
    itself fits, for a robot following behind, or while a mover is in sight."""
    from fpm_drake.fpm.step import _passing_safety_distance, goal_in_robot_frame

    X_WR, goal = np.array([0.3, 0.0, 0.0]), (0.3, 6.0, 0.0)
    ahead = _robot_met((-0.35, 2.0), velocity=(0.0, -0.4))
    beside = _robot_met((-0.35, 0.3), velocity=(0.0, -0.4))
    follower = _robot_met((0.3, -1.0), velocity=(0.0, 0.3))
    mover = _robot_met((0.0, 3.0), velocity=(0.5, 0.0), agent=False)
    d_s = PARAMS.translational.safety_distance

    def shared(width, tracks):
        seen = observe_scene(PARAMS, corridor(width), X_WR, goal)
        p_RG, _ = goal_in_robot_frame(seen.robot_state, seen.goal)
        return _passing_safety_distance(PARAMS, tracks, seen.robot_state, seen.scan, p_RG)

    floor = PARAMS.tracking.passing_share * d_s
    assert shared(1.6, ahead) == pytest.approx(floor)
    assert shared(1.6, beside) == pytest.approx(floor)
    assert floor < shared(2.0, ahead) < d_s
    assert shared(2.6, ahead) is None  # d_s fits
    assert shared(1.6, follower) is None
    assert shared(1.6, _both(ahead, mover)) is None
    assert shared(1.6, None) is None


def test_a_robot_met_in_a_corridor_turns_side_on_to_pass_it():
    """Broadside (its long axis across the way) in a 1.6 m corridor with
    another robot coming down it: the robot turns its long axis along the
    corridor, the smaller way round. Alone it keeps its heading."""
    from fpm_drake.fpm.commands import RotationalCommand

    X_WR, goal = np.array([0.0, 0.0, 0.4]), (0.0, 6.0, 0.4)
    seen = observe_scene(PARAMS, corridor(1.6), X_WR, goal)

    def turn(tracks):
        return RotationalCommand(*one_step(PARAMS, seen, tracks=tracks).rotational_command)

    alone, met = turn(None), turn(_robot_met((0.1, 3.0), velocity=(0.0, -0.4)))
    # The way is along +y; side-on is θ = 0 (or π): from 0.4 the turn is −0.4.
    assert met.target_heading == pytest.approx(0.0, abs=0.05)
    assert met.omega < 0.0
    assert abs(alone.target_heading - 0.0) > 0.2


def test_passing_another_robot_the_notches_keep_the_shared_d_s():
    """Side-on on the right of a 1.6 m corridor, d_s from its wall, another
    robot in sight: every notch is for ever (eq. 6), and keeping d_s they
    hold the robot (it only edges off the wall). Beside a robot it is
    passing, the notches keep the shared d_s and the way along is open."""
    X_WR, goal = np.array([0.3, 0.0, 0.0]), (0.3, 6.0, 0.0)
    seen = observe_scene(PARAMS, corridor(1.6), X_WR, goal)

    def along(tracks):
        memory = one_step(PARAMS, seen, tracks=tracks)
        return TranslationalCommand(*memory.translational_command).v_y

    far_across = _robot_met((-2.3, 0.3), velocity=(0.0, -0.4))
    assert along(far_across) < 0.1
    assert along(_robot_met((-0.35, 0.3), velocity=(0.0, -0.4))) > 0.4


def test_a_mover_in_sight_leaves_the_heading_to_the_reactive_laws():
    """The pose path's heading is planned on the map, which does not show a
    mover: while one is in sight (not another robot) the rotational target
    is the reactive one; with no track, or with another robot in sight, it
    is the plan's."""
    from fpm_drake.fpm.commands import RotationalCommand
    from fpm_drake.fpm.guidance_step import ALL_ADMISSIBLE

    params = dataclasses.replace(PARAMS)
    params.tracking = dataclasses.replace(params.tracking, enabled=True)
    seen = observe_scene(params, PlanarScene(), np.array([0.0, 0.0, 0.0]), (6.0, 0.0, 0.0))
    planned = dict(planned_heading=1.0, admissible_headings=ALL_ADMISSIBLE)

    def desired(tracks):
        memory = one_step(params, seen, tracks=tracks, **planned)
        return RotationalCommand(*memory.rotational_command).desired_heading

    mover = _robot_met((3.0, 2.0), velocity=(0.0, -0.4), agent=False)
    robot = _robot_met((3.0, 2.0), velocity=(0.0, -0.4), agent=True)
    assert desired(None) == pytest.approx(1.0, abs=1e-9)
    assert desired(robot) == pytest.approx(1.0, abs=1e-9)
    assert abs(desired(mover) - 1.0) > 0.5
    # Far beyond the sensing range the mover does not count.
    far = _robot_met((30.0, 2.0), velocity=(0.0, -0.4), agent=False)
    assert desired(far) == pytest.approx(1.0, abs=1e-9)


def test_tracks_that_neither_move_nor_are_robots_change_no_decision(monkeypatch):
    """A step skips the tracking rules (prediction, evasion, passing, making
    room, the notches for ever) where no track is another robot or moves
    (:meth:`Tracks.dynamic`). Run anyway on such tracks — standing ones
    near the robot and the way, a fast one not yet confirmed — each rule
    finds nothing to act on: the memory is the same bit for bit. Another
    robot or a confirmed mover makes the tracks dynamic."""
    from fpm_drake.fpm.tracking import Tracks

    params = dataclasses.replace(PARAMS)
    params.tracking = dataclasses.replace(params.tracking, enabled=True)
    scene = PlanarScene(circles=[[1.5, 0.4, 0.3], [2.5, -0.6, 0.3], [0.0, 1.2, 0.2]])
    seen = observe_scene(params, scene, np.array([0.0, 0.0, 0.2]), (4.0, 0.5, 0.0))
    standing = _both(_robot_met((1.5, 0.4), agent=False), _robot_met((2.5, -0.6), agent=False),
                     _robot_met((0.0, 1.2), velocity=(0.01, 0.0), agent=False))
    unconfirmed = dataclasses.replace(_robot_met((1.0, -1.0), velocity=(0.0, 0.8), agent=False),
                                      hits=np.array([1]))
    for tracks in (standing, unconfirmed, Tracks()):
        assert not tracks.dynamic(params.tracking)
        skipped = one_step(params, seen, tracks=tracks)
        with monkeypatch.context() as patched:
            patched.setattr(Tracks, "dynamic", lambda self, params: True)
            judged = one_step(params, seen, tracks=tracks)
        for name, value in skipped.vectors().items():
            assert np.array_equal(value, getattr(judged, name), equal_nan=True), name
    assert _robot_met((1.0, 1.0), agent=True).dynamic(params.tracking)
    assert _robot_met((1.0, 1.0), velocity=(0.3, 0.0), agent=False).dynamic(params.tracking)
