"""The closed loop: paper §4.2 reproduced, agreement with `decide`, export."""

import dataclasses
import filecmp
import json
import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from fpm_drake.export import load_npz_trajectory, load_run, write_run
from fpm_drake.fpm.step import decide_in_scene
from fpm_drake.robot_model import model_wheels, robot_capsule
from fpm_drake.scenario import load_named_scenario
from fpm_drake.simulation import make_closed_loop, simulate

INNER_Y = 1.2  # the inner columns at (2.5, ±1.2)
COLUMN_X = 2.5


@pytest.fixture(scope="module")
def method_one():
    return simulate(load_named_scenario("paper_gap_method_1"), log_pmfs=False)


@pytest.fixture(scope="module")
def method_two():
    return simulate(load_named_scenario("paper_gap_method_2"))


def crossings_of_the_column_line(trajectory):
    """y where the path crosses x = 2.5 (linear interpolation)."""
    x, y = trajectory["x"], trajectory["y"]
    k = np.flatnonzero((x[:-1] < COLUMN_X) & (x[1:] >= COLUMN_X))
    return y[k] + (COLUMN_X - x[k]) / (x[k + 1] - x[k]) * (y[k + 1] - y[k])


def test_method_one_never_passes_and_never_collides(method_one):
    summary, trajectory = method_one.summary, method_one.trajectory
    crossings = crossings_of_the_column_line(trajectory)
    assert np.all(np.abs(crossings) > INNER_Y)  # never between the inner columns
    assert not summary["collided"] and summary["min_clearance_m"] > 0.0
    assert not summary["reached_goal"] and summary["time_to_goal_s"] is None
    assert summary["stuck"] or summary["sim_time_s"] >= 60.0 - 1e-9
    assert np.all(trajectory["cmd_omega"] == 0.0)  # no rotation control


def test_method_two_passes_the_gap_turning_and_reaches_the_goal(method_two):
    summary, trajectory = method_two.summary, method_two.trajectory
    crossings = crossings_of_the_column_line(trajectory)
    assert len(crossings) >= 1 and np.all(np.abs(crossings) < INNER_Y)
    assert summary["reached_goal"] and not summary["collided"]
    x, y, theta = summary["final_pose"]
    assert math.hypot(x - 8.0, y) <= 0.05
    assert abs(theta) <= 0.05
    assert summary["min_clearance_m"] > 0.0
    between = np.abs(trajectory["x"] - COLUMN_X) < 0.3
    assert np.max(np.abs(trajectory["theta"][between])) > 1.0  # it turned to pass
    assert summary["time_to_goal_s"] < 60.0


@pytest.mark.parametrize("name, wheel_limit", [("paper_situation_1", None),
                                               ("paper_situation_2", None),
                                               ("paper_situation_2", 0.3)])
def test_first_control_step_agrees_with_decide(name, wheel_limit):
    scenario = load_named_scenario(name)
    if wheel_limit is not None:  # saturated: eq. 23's limit scales the whole twist
        drive = dataclasses.replace(scenario.robot.drive, max_wheel_speed=wheel_limit)
        scenario = dataclasses.replace(
            scenario, robot=dataclasses.replace(scenario.robot, drive=drive)).validate()
    loop = make_closed_loop(scenario, mode="kinematic")
    simulator = Simulator(loop.diagram)
    simulator.Initialize()  # the controllers' initialization event decides at t = 0
    context = simulator.get_context()
    controller_context = loop.controller.GetMyContextFromRoot(context)

    def output(port):
        return loop.controller.GetOutputPort(port).Eval(controller_context)

    params = scenario.fpm_params(robot_capsule(scenario.robot))
    drive = scenario.robot.drive
    expected = decide_in_scene(params, scenario.world.planar_scene(0.0),
                               scenario.robot.start.as_array(), scenario.goal.as_array(),
                               model_wheels(scenario.robot.arm, drive.max_wheel_speed),
                               drive.motor_time_constant).summary()
    assert output("translational_command")[2] == pytest.approx(expected["phi_out"], abs=1e-9)
    assert output("translational_command")[3] == pytest.approx(expected["v_out"], abs=1e-9)
    assert output("rotational_command")[1] == pytest.approx(expected["phi_ori"], abs=1e-9)
    assert output("rotational_command")[0] == pytest.approx(expected["omega"], abs=1e-9)
    np.testing.assert_allclose(output("twist"), expected["command_twist"], atol=1e-9)
    np.testing.assert_allclose(output("wheel_speeds"), expected["wheel_speeds"], atol=1e-9)
    assert np.abs(expected["wheel_speeds"]).max() <= drive.max_wheel_speed + 1e-12


def test_same_scenario_twice_gives_an_identical_csv(tmp_path):
    scenario = load_named_scenario("paper_gap_method_2")
    for run in ("a", "b"):
        simulate(scenario, out_dir=tmp_path / run, mode="kinematic", duration=8.0,
                 log_pmfs=False)
    assert filecmp.cmp(tmp_path / "a" / "trajectory.csv", tmp_path / "b" / "trajectory.csv",
                       shallow=False)


def test_export_round_trip(method_two, tmp_path):
    write_run(method_two, tmp_path)
    loaded = load_run(tmp_path)
    assert list(loaded.trajectory) == list(method_two.trajectory)
    for column, values in method_two.trajectory.items():
        np.testing.assert_array_equal(loaded.trajectory[column], values)  # 17 digits: exact
    npz = load_npz_trajectory(tmp_path)
    for column, values in method_two.trajectory.items():
        np.testing.assert_array_equal(npz[column], values)
    for name, values in method_two.pmfs.items():
        np.testing.assert_array_equal(loaded.pmfs[name], values)
    assert loaded.summary == json.loads(json.dumps(method_two.summary))
    header = (tmp_path / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert header[:7] == ["t", "x", "y", "theta", "v_x", "v_y", "omega"]
    for column in ("wheel_1", "wheel_4", "clearance", "cmd_phi_out",
                   "cmd_target_heading"):
        assert column in header
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("scenario", "method", "reached_goal", "collided", "stuck", "time_to_goal_s",
                "sim_time_s", "wall_time_s", "path_length_m", "min_clearance_m", "final_pose"):
        assert key in summary


def test_pmfs_are_logged_for_every_control_step(method_two):
    pmfs = method_two.pmfs
    steps = len(pmfs["pmf_t"])
    assert steps >= method_two.summary["sim_time_s"] / 0.05 - 1
    for name in ("translational_mu_mix", "rotational_mu_mix", "rotational_h"):
        assert pmfs[name].shape == (steps, 360)
        assert np.all((pmfs[name][:, :] >= 0) | (name == "rotational_h"))



def test_the_rest_of_a_control_step_is_matched_to_it_by_time():
    """The tracker's, the planner's and the map's updates are added to the
    controller's of the same instant: the initialization updates at t = 0
    with each other, the map's every fourth step with the step it falls on."""
    from fpm_drake.simulation import updates_at_control_steps
    from fpm_drake.timing import StepTiming

    def recorded(times, durations):
        timing = StepTiming()
        timing.times, timing.durations = list(times), list(durations)
        return timing

    period = 0.05
    times = [0.0, 0.0] + [period * k for k in range(1, 9)]
    controller = recorded(times, [1.0] * len(times))
    tracker = recorded(times, [0.1 * (i + 1) for i in range(len(times))])
    mapper = recorded([0.0, 0.0, 0.2, 0.4], [5.0, 6.0, 7.0, 8.0])
    rest = updates_at_control_steps(controller, [tracker, None, mapper], period)
    assert rest == pytest.approx([0.1 + 5.0, 0.2 + 6.0, 0.3, 0.4, 0.5, 0.6 + 7.0, 0.7, 0.8,
                                  0.9, 1.0 + 8.0])
    assert updates_at_control_steps(controller, [None, None], period) is None


@pytest.mark.slow
@pytest.mark.parametrize("example", ["closed_loop.py", "own_robot.py"])
def test_the_examples_run(example):
    """The README's Python examples run as written (they read the loggers
    and the controller's layouts directly)."""
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "examples" / example
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip()
