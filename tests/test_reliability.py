"""Reliability: the bad-input catalogue, sensor and actuator faults, chatter,
stuck handling, determinism, and the safety campaign at CI size."""

import dataclasses
import filecmp
import math
import subprocess
import sys

import numpy as np
import pytest

from fpm_drake import campaign
from fpm_drake.fpm.capsule import Capsule
from fpm_drake.fpm.parameters import FpmParams, SafetyParams
from fpm_drake.fpm.safety import (
    OK,
    SLOWED,
    STOPPED_BLACKOUT,
    STOPPED_OBSTACLE,
    STOPPED_STALE,
    motion_allowed,
    rotation_allowed,
    sensor_fault,
    translation_scale,
)
from fpm_drake.fpm.step import decide_in_scene
from fpm_drake.scenario import load_named_scenario, load_scenario
from fpm_drake.simulation import simulate
from fpm_drake.world import check_free_space

BASE = "name: t\ngoal: {x: 4.0, y: 0.0}\n"

# (what, YAML, the message the user gets)
CATALOGUE = [
    ("unknown key", BASE + "colour: red\n", r"unknown key 'colour'"),
    ("unknown nested key", BASE + "robot: {strat: {x: 1}}\n", r"unknown key 'robot.strat'"),
    ("wrong type", BASE + "world: {cylinders: [{x: one, y: 0, radius: 0.2}]}\n",
     r"world.cylinders\[0\].x must be a number \(got 'one'\)"),
    ("wrong container", BASE + "world: {cylinders: {x: 1}}\n",
     r"world.cylinders must be a list"),
    ("word for a flag", BASE + "controller: {rotational: {enabled: maybe}}\n",
     r"controller.rotational.enabled must be true or false"),
    ("missing field", BASE + "world: {cylinders: [{x: 2.0, radius: 0.2}]}\n",
     r"missing key 'world.cylinders\[0\].y'"),
    ("missing goal coordinate", "name: t\ngoal: {x: 4.0}\n", r"missing key 'goal.y'"),
    ("missing name", "goal: {x: 4.0, y: 0.0}\n", r"missing key 'name'"),
    ("negative size", BASE + "world: {cylinders: [{x: 2, y: 0, radius: -0.2}]}\n",
     r"world.cylinders\[0\].radius must be > 0"),
    ("zero size", BASE + "world: {boxes: [{x: 2, y: 0, length: 0, width: 1}]}\n",
     r"world.boxes\[0\].length must be > 0"),
    ("zero-length wall", BASE + "world: {walls: [{start: [1, 1], end: [1, 1]}]}\n",
     r"world.walls\[0\]: start and end must differ"),
    ("NaN", BASE + "world: {cylinders: [{x: .nan, y: 0, radius: 0.2}]}\n",
     r"world.cylinders\[0\].x must be a finite number"),
    ("inf", "name: t\ngoal: {x: .inf, y: 0.0}\n", r"goal.x must be a finite number"),
    ("NaN parameter", BASE + "controller: {translational: {v_max: .nan}}\n",
     r"controller.translational.v_max"),
    ("start inside an obstacle", BASE + "world: {cylinders: [{name: col, x: 0.1, y: 0.3, "
     "radius: 0.3}]}\n", r"robot.start .* inside world.cylinders\[0\] \(col\)"),
    ("goal inside an obstacle", BASE + "world: {boxes: [{x: 4.0, y: 0.5, length: 1, "
     "width: 1}]}\n", r"goal .* inside world.boxes\[0\]"),
    ("start inside a moving obstacle", BASE + "world: {moving_cylinders: [{start: [0.0, 0.6], "
     "radius: 0.3}]}\n", r"inside world.moving_cylinders\[0\]"),
    ("bad enum", BASE + "simulation: {mode: fast}\n", r"simulation.mode must be one of"),
    ("bad wheel", BASE + "robot: {drive: {failed_wheel: 13}}\n",
     r"robot.drive.failed_wheel must be an integer >= 0 and <= 12"),
    ("impossible capsule", BASE + "robot: {capsule: {radius: 0.0, left: 0.3, right: 0.3}}\n",
     r"robot.capsule.radius must be > 0"),
    ("duration", BASE + "simulation: {duration: 0}\n", r"simulation.duration must be >= 0.05"),
    ("not YAML", "name: [unclosed", r"not valid YAML"),
]


@pytest.mark.parametrize("what, text, message", CATALOGUE, ids=[c[0] for c in CATALOGUE])
def test_bad_input_catalogue(what, text, message):
    with pytest.raises(ValueError, match=message):
        check_free_space(load_scenario(data=text))  # what make_world checks first


@pytest.mark.parametrize("what, text, message", CATALOGUE[::5], ids=[c[0] for c in CATALOGUE[::5]])
def test_cli_reports_bad_input_with_status_2(tmp_path, what, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    result = subprocess.run([sys.executable, "-m", "fpm_drake.cli", "simulate", str(path),
                             "--out", str(tmp_path / "run")], capture_output=True, text=True,
                            timeout=300)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr and result.stderr.startswith("fpm-drake: error:")


def test_a_capsule_that_does_not_contain_the_body_is_refused():
    with pytest.raises(ValueError, match="does not contain the robot's collision geometry"):
        simulate(load_scenario(data=BASE + "robot: {capsule: {radius: 0.2, left: 0.1, "
                                           "right: 0.1}}\n"), duration=1.0)


def test_an_empty_world_just_works():
    result = simulate(load_scenario(data=BASE + "simulation: {mode: kinematic}\n"),
                      log_pmfs=False)
    assert result.summary["reached_goal"]


def test_thousands_of_obstacles_load_decide_and_run():
    rng = np.random.default_rng(0)
    centres = rng.uniform(-40, 40, (1500, 2))
    centres = centres[np.hypot(*centres.T) > 3.0]
    centres = centres[np.hypot(centres[:, 0] - 4.0, centres[:, 1]) > 3.0]
    cylinders = ", ".join(f"{{x: {x:.2f}, y: {y:.2f}, radius: 0.2}}" for x, y in centres)
    scenario = load_scenario(data=BASE + f"world: {{cylinders: [{cylinders}]}}\n"
                                         "simulation: {mode: kinematic, duration: 3}\n")
    assert len(scenario.world.cylinders) > 1000
    decision = decide_in_scene(FpmParams(), scenario.world.planar_scene(0.0),
                               scenario.robot.start.as_array(), scenario.goal.as_array())
    assert math.isfinite(decision.translational.phi_out)
    assert simulate(scenario, log_pmfs=False).summary["sim_time_s"] == pytest.approx(3.0)


# --- sensor faults --------------------------------------------------------------

SAFETY = SafetyParams()
GRID_N = 360


def test_governor_unit_behaviour():
    capsule = Capsule(0.3, 0.3, 0.3)
    free = np.full(GRID_N, 4.0)
    assert sensor_fault(0.0, 1.0, 0.1, SAFETY) == OK
    assert sensor_fault(0.0, 1.0, 1.0, SAFETY) == STOPPED_STALE
    assert sensor_fault(1.0, 0.2, 1.0, SAFETY) == STOPPED_BLACKOUT
    assert translation_scale(capsule, free, 0.0, SAFETY) == (1.0, OK)
    near = free.copy()
    near[170:191] = 0.3 + 0.15  # something 0.15 m in front of the capsule
    scale, status = translation_scale(capsule, near, 0.0, SAFETY)
    assert status == SLOWED and 0.0 < scale < 1.0
    assert translation_scale(capsule, near, math.pi, SAFETY) == (1.0, OK)  # moving away
    touching = free.copy()
    touching[175:186] = 0.3 + 0.01
    assert translation_scale(capsule, touching, 0.0, SAFETY) == (0.0, STOPPED_OBSTACLE)
    blind = np.full(GRID_N, np.nan)
    assert translation_scale(capsule, blind, 0.0, SAFETY)[1] == STOPPED_BLACKOUT
    # Something 6 cm off the capsule at ψ = 70°: turning clockwise swings the
    # left end circle into it (l(87°) = 0.599 m > 0.624 − 0.05 m); the other way
    # turns the end away.
    side = free.copy()
    side[249:252] = 0.564 + 0.06
    assert not rotation_allowed(capsule, side, -0.3, SAFETY)
    assert rotation_allowed(capsule, side, 0.3, SAFETY)
    assert rotation_allowed(capsule, free, 0.3, SAFETY)



def test_governor_judges_exact_distances_for_a_wall_met_at_a_grazing_angle():
    # The fitted capsule facing a wall 3 cm ahead of its front face (x = Ca + 0.03),
    # which runs across its whole length: turning either way swings an end
    # circle into it; sliding along it keeps the clearance, drifting toward it
    # does not.
    capsule = Capsule(0.2077, 0.444, 0.444)
    grid = np.linspace(-math.pi, math.pi, GRID_N, endpoint=False)
    ahead = np.abs(grid) < math.radians(85)
    wall = np.where(ahead, (capsule.radius + 0.03) / np.cos(np.where(ahead, grid, 0.0)), 4.0)
    for turn in (0.05, -0.05):
        assert not rotation_allowed(capsule, wall, turn, SAFETY)
    assert motion_allowed(capsule, wall, SAFETY, translation_R=(0.0, -0.05))
    assert motion_allowed(capsule, wall, SAFETY, translation_R=(-0.02, -0.05))
    assert not motion_allowed(capsule, wall, SAFETY, translation_R=(0.02, -0.05))
    # Far from everything any motion of a step is allowed, and none without one.
    free = np.full(GRID_N, 4.0)
    assert motion_allowed(capsule, free, SAFETY, 0.05, (0.03, 0.0))
    assert motion_allowed(capsule, wall, SAFETY)

def with_sensors(scenario, **changes):
    return dataclasses.replace(scenario, sensors=dataclasses.replace(scenario.sensors,
                                                                     **changes)).validate()


@pytest.mark.parametrize("fault", ["freeze_at", "blackout_at"])
def test_frozen_or_blind_sensors_stop_the_robot(fault):
    scenario = with_sensors(load_named_scenario("paper_gap_method_2"), **{fault: 4.0})
    result = simulate(scenario, mode="kinematic", duration=12.0, log_pmfs=False)
    tr = result.trajectory
    speed = np.hypot(tr["v_x"], tr["v_y"])
    after = tr["t"] >= 4.0 + SAFETY.stale_timeout + 0.3  # detection + motor lag
    assert np.all(speed[after] < 0.01) and np.all(np.abs(tr["omega"][after]) < 0.01)
    assert not result.summary["collided"]
    assert result.summary["sensor_fault_stop_s"] > 5.0


def test_noise_and_dropouts_are_survived():
    scenario = with_sensors(load_named_scenario("paper_gap_method_2"), range_noise_std=0.03,
                            dropout_probability=0.2, seed=5)
    result = simulate(scenario, mode="kinematic", log_pmfs=False)
    assert result.summary["reached_goal"] and not result.summary["collided"]


# --- actuator faults ------------------------------------------------------------

def with_drive(scenario, **changes):
    robot = dataclasses.replace(scenario.robot,
                                drive=dataclasses.replace(scenario.robot.drive, **changes))
    return dataclasses.replace(scenario, robot=robot).validate()


@pytest.mark.parametrize("mode", ["plant", "kinematic"])
def test_a_free_rolling_wheel_keeps_holonomic_control(mode):
    scenario = with_drive(load_named_scenario("paper_gap_method_2"), failed_wheel=2,
                          failure_time=3.0, failure_mode="free")
    result = simulate(scenario, mode=mode, log_pmfs=False)
    assert result.summary["reached_goal"] and result.summary["seized_wheel"] is None


@pytest.mark.parametrize("mode", ["plant", "kinematic"])
def test_a_seized_wheel_stops_the_robot(mode):
    scenario = with_drive(load_named_scenario("paper_gap_method_2"), failed_wheel=3,
                          failure_time=3.0, failure_mode="locked")
    result = simulate(scenario, mode=mode, duration=10.0, log_pmfs=False)
    assert result.summary["seized_wheel"] == 3
    assert 3.0 < result.summary["seized_wheel_detected_s"] <= 3.0 + 0.2
    tr = result.trajectory
    after = tr["t"] > result.summary["seized_wheel_detected_s"] + 0.5
    assert np.all(np.abs(tr["wheel_1"][after]) < 0.01)
    assert not result.summary["collided"] and not result.summary["reached_goal"]


def test_a_robot_stopped_by_a_seized_wheel_still_evades_along_its_rollers():
    """Campaign seed 41: wheel 2 seizes at 11 s and a mover comes. The robot
    stopped where it was and was struck at rest (2026-12-15; 6 of the 40
    seized-wheel runs among seeds 0–239); now it moves out of the way along
    the seized wheel's rollers — no rotation, that wheel still — and is not
    touched (0 of 40)."""
    from fpm_drake.fpm.safety import EVADING

    scenario, fault = campaign.campaign_scenario(41)
    assert fault == "wheel_seized"
    # With eq. 6's notches, as in the campaign of 2026-12-15 (finite-move
    # notches change the run before the fault: the mover then misses it).
    scenario = dataclasses.replace(scenario, controller=dataclasses.replace(
        scenario.controller, translational=dataclasses.replace(
            scenario.controller.translational, travel=0.0)))
    result = simulate(scenario, log_pmfs=False)
    summary, tr = result.summary, result.trajectory
    assert summary["seized_wheel"] == 2 and summary["contacts"] == 0
    after = tr["t"] > summary["seized_wheel_detected_s"] + 0.5
    evading = after & (tr["translational_safety_status"] == EVADING)
    assert evading.any()
    assert np.abs(tr["wheel_2"][after]).max() < 0.01
    assert np.hypot(np.diff(tr["x"][after]), np.diff(tr["y"][after])).sum() > 0.3


@pytest.mark.parametrize("seed", [843, 806])
def test_a_robot_that_cannot_see_still_evades_what_it_tracked(seed):
    """Campaign seeds 843 (blackout at 4.7 s) and 806 (sensor frozen at 4.4 s):
    the robot stopped blind and a mover it had tracked struck it where it
    stood (at 10.9 and 8.85 s; 61 of the 64 blind or frozen robots struck in
    the 12-17 campaign are not now). It now evades on its last tracks and
    its last good scan carried to where it is, and makes no other move: no
    rotation, and it stays stopped while nothing comes."""
    from fpm_drake.fpm.safety import EVADING_BLIND, STOPPED_BLACKOUT, STOPPED_STALE

    scenario, fault = campaign.campaign_scenario(seed)
    assert fault == {843: "blackout", 806: "freeze"}[seed]
    result = simulate(scenario, log_pmfs=False)
    summary, tr = result.summary, result.trajectory
    assert summary["contacts"] == 0
    after = tr["t"] > campaign.fault_time(seed) + 0.3
    status = tr["translational_safety_status"][after]
    assert np.isin(status, (EVADING_BLIND, STOPPED_BLACKOUT, STOPPED_STALE)).all()
    assert (status == EVADING_BLIND).any() and (status != EVADING_BLIND).any()
    assert np.all(tr["cmd_omega"][after] == 0.0)
    moving = np.hypot(tr["cmd_v_x"][after], tr["cmd_v_y"][after]) > 0.0
    np.testing.assert_array_equal(moving, status == EVADING_BLIND)


def test_slow_motors_still_reach_the_goal():
    scenario = with_drive(load_named_scenario("paper_gap_method_2"), motor_time_constant=0.2)
    result = simulate(scenario, mode="kinematic", log_pmfs=False)
    assert result.summary["reached_goal"] and not result.summary["collided"]


# --- chatter, stuck, determinism ------------------------------------------------

def omega_sign_changes_per_second(trajectory, floor: float) -> float:
    omega = trajectory["cmd_omega"]
    signs = np.sign(omega[np.abs(omega) >= floor])
    return np.count_nonzero(np.diff(signs)) / trajectory["t"][-1]


def test_omega_does_not_chatter_on_the_paper_run():
    result = simulate(load_named_scenario("paper_gap_method_2"), log_pmfs=False)
    rate = omega_sign_changes_per_second(result.trajectory, floor=1e-9)
    assert rate <= 0.25  # measured 0.10 per second (two changes in 20 s)


def test_stuck_is_detected_within_the_configured_time():
    scenario = load_named_scenario("paper_gap_method_1")
    scenario = dataclasses.replace(scenario, simulation=dataclasses.replace(
        scenario.simulation, stuck_time=5.0, mode="kinematic")).validate()
    result = simulate(scenario, log_pmfs=False)
    assert result.summary["stuck"]
    assert result.summary["sim_time_s"] < 60.0


def test_no_run_can_last_longer_than_its_duration():
    scenario = load_named_scenario("paper_gap_method_1")
    scenario = dataclasses.replace(scenario, simulation=dataclasses.replace(
        scenario.simulation, stuck_time=0.0, duration=7.0, mode="kinematic")).validate()
    result = simulate(scenario, log_pmfs=False)
    assert result.summary["timeout"] and result.summary["sim_time_s"] == pytest.approx(7.0)


def test_same_seed_gives_a_bitwise_identical_trajectory(tmp_path):
    scenario = with_sensors(load_named_scenario("paper_gap_method_2"), range_noise_std=0.02,
                            dropout_probability=0.05, seed=9)
    for run in ("a", "b"):
        simulate(scenario, out_dir=tmp_path / run, mode="kinematic", log_pmfs=False)
    assert filecmp.cmp(tmp_path / "a" / "trajectory.csv", tmp_path / "b" / "trajectory.csv",
                       shallow=False)
    other = with_sensors(scenario, seed=10)
    simulate(other, out_dir=tmp_path / "c", mode="kinematic", log_pmfs=False)
    assert not filecmp.cmp(tmp_path / "a" / "trajectory.csv", tmp_path / "c" / "trajectory.csv",
                           shallow=False)


# --- the safety campaign ----------------------------------------------------------

REGRESSION_SEEDS = [2, 3, 8, 15]
"""Seeds that collided by the robot's own motion before the safety governor
existed (a frozen or blind sensor kept the last command going); see
fpm_drake.campaign."""


@pytest.mark.parametrize("seed", REGRESSION_SEEDS)
def test_regression_seeds(seed):
    row = campaign.run_seed(seed)
    assert row["contact_cause"] != "robot"


@pytest.mark.parametrize("seed", [367, 744])
def test_campaign_seeds_the_robot_touched_are_not_its_contacts(seed):
    """The robot-caused contacts of the 1000-run campaigns of 2026-12-15: 367
    turned while evading (the heading is now held), 744 turned toward a mover
    that came at it boxed in by clutter with no room to evade (a turn that
    brings the capsule nearer a mover is now held)."""
    assert campaign.run_seed(seed)["contact_cause"] != "robot"


def test_a_run_that_ended_before_its_fault_is_not_a_robot_that_did_not_stop():
    """Campaign seed 483 (blackout at 10.7 s) was struck at 8.2 s in the 12-17
    campaign, before its fault: the tally counted it as a robot that did not
    stop. A run still going when its fault came, and not stopped, is one."""
    def row(seed, sim_time, stopped):
        return {"seed": seed, "fault": "blackout", "outcome": "collided",
                "contact_cause": "struck_moving_away", "contacts": 1,
                "movers_outpace_robot": False, "sensor_fault_stop_s": 1.0 if stopped else 0.0,
                "seized_wheel_detected_s": None, "fault_at_s": 10.7, "sim_time_s": sim_time}

    result = campaign.tally([row(483, 8.2, False), row(1, 20.7, True)])
    assert result["reached_stopping_fault"] == 1 and result["stopped_after_fault"] == 1
    assert not result["not_stopped_seeds"]
    assert campaign.tally([row(2, 20.7, False)])["not_stopped_seeds"] == [2]
    # A robot at rest when its wheel seized (held by the governor, campaign
    # seed 941): nothing asked the wheel to turn, so nothing noticed it, and
    # the robot did stop.
    at_rest = dict(row(941, 20.9, False), moved_after_fault_m=1e-5)
    assert campaign.tally([at_rest])["stopped_after_fault"] == 1
    moving = dict(row(3, 20.9, False), moved_after_fault_m=0.8)
    assert campaign.tally([moving])["not_stopped_seeds"] == [3]


@pytest.mark.slow
def test_safety_campaign_at_ci_size():
    # 10 of the benchmark's seeds (benchmarks/safety_campaign.py), in this
    # test worker: 6 of them have a fault, 4 a stopping one.
    rows = campaign.run_campaign(range(100, 110), workers=1)
    result = campaign.tally(rows)
    assert result["runs"] == 10
    assert result["collisions_by_cause"].get("robot", 0) == 0, result["robot_caused_seeds"]
    assert result["faults_survived"] == result["faulted_runs"]
    # A frozen or blind sensor, a seized wheel: every robot still running when
    # its fault came noticed it and stopped.
    assert result["stopped_after_fault"] == result["reached_stopping_fault"] > 0
    assert result["stopping_fault_runs"] >= result["reached_stopping_fault"]


@pytest.mark.parametrize("bad", ["pose", "goal"])
def test_the_controller_holds_the_robot_on_a_non_finite_pose_or_goal(bad):
    from pydrake.common.value import AbstractValue
    from pydrake.systems.analysis import Simulator

    from fpm_drake.controllers import FpmController
    from fpm_drake.fpm.parameters import OmniWheelParams
    from fpm_drake.fpm.planar_scene import DetectedObstacles, RangeScan
    from fpm_drake.fpm.safety import STOPPED_INVALID_INPUT

    state = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    goal = np.array([4.0, 0.0, 0.0])
    (state if bad == "pose" else goal)[0] = math.nan
    controller = FpmController(FpmParams(), OmniWheelParams())
    context = controller.CreateDefaultContext()
    controller.scan_input.FixValue(context, AbstractValue.Make(
        RangeScan(np.full(360, 4.0), np.zeros(360, dtype=bool))))
    controller.obstacles_input.FixValue(context, AbstractValue.Make(
        DetectedObstacles(np.zeros((0, 2)), np.zeros(0), 0)))
    controller.robot_state_input.FixValue(context, state)
    controller.goal_input.FixValue(context, goal)
    controller.measured_input.FixValue(context, np.zeros(4))
    Simulator(controller, context).Initialize()  # the initialization event decides
    def output(name):
        return controller.GetOutputPort(name).Eval(context)

    np.testing.assert_array_equal(output("translational_command")[:2], 0.0)
    np.testing.assert_array_equal(output("rotational_command")[:1], 0.0)
    np.testing.assert_array_equal(output("wheel_speeds"), 0.0)
    for port in (controller.GetOutputPort("translational_safety"),
                 controller.GetOutputPort("rotational_safety")):
        assert port.Eval(context)[0] == STOPPED_INVALID_INPUT


def test_decide_rejects_a_non_finite_goal():
    from fpm_drake.fpm.decision import decide
    from fpm_drake.fpm.planar_scene import DetectedObstacles

    obstacles = DetectedObstacles(np.zeros((0, 2)), np.zeros(0), 0)
    with pytest.raises(ValueError, match="p_RG and goal_heading_R must be finite"):
        decide(FpmParams(), obstacles, np.full(360, 4.0), np.array([math.nan, 0.0]), 0.0)
    with pytest.raises(ValueError, match="must be finite"):
        decide(FpmParams(), obstacles, np.full(360, 4.0), np.array([1.0, 0.0]), math.inf)


TURN_INTO_WALL = """
name: turn_into_wall
method: capsule
robot:
  start: {x: 0.0, y: 0.0, theta: 0.0}
goal: {x: -0.8, y: -2.5, theta: 1.5}
world:
  walls: [{name: wall, start: [0.34, -3.0], end: [0.34, 3.0]}]
simulation: {mode: kinematic, duration: 3.0}
controller:
  guidance: {mode: none}
  passage: {enabled: false}
  tracking: {enabled: false}
  translational: {recede_speed: 0.0}   # a turn alone (recede would back off the wall)
"""


def test_a_turn_into_a_wall_is_the_robots_contact_and_the_governor_holds_it():
    # The body's front 0.14 m from a wall; the goal heading asks for a turn
    # that swings a front corner into it while the robot moves along it.
    scenario = load_scenario(data=TURN_INTO_WALL)
    ungoverned = dataclasses.replace(scenario, controller=dataclasses.replace(
        scenario.controller, safety=dataclasses.replace(scenario.controller.safety,
                                                        enabled=False)))
    summary = simulate(ungoverned, log_pmfs=False).summary
    assert summary["collided"]
    assert summary["contact"]["cause"] == "robot"  # turning, not translating
    assert abs(summary["contact"]["speed_m_s"]) < 0.02 < abs(summary["contact"]["omega_rad_s"])
    governed = simulate(scenario, log_pmfs=False).summary
    assert governed["contacts"] == 0 and governed["min_clearance_m"] > 0.0
