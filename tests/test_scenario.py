"""Scenario files: loading with yaml_load_typed, unknown keys, value checks."""

import math

import pytest

from fpm_drake.scenario import (
    MovingCylinderSpec,
    ScenarioError,
    builtin_scenarios,
    load_named_scenario,
    load_scenario,
)

pytestmark = pytest.mark.fast

MINIMAL = """
name: tiny
robot: {start: {x: 0.0, y: 0.0, theta: 0.0}}
goal: {x: 3.0, y: 0.0}
world:
  cylinders: [{x: 1.5, y: 0.5, radius: 0.2}]
"""


@pytest.mark.parametrize("name", builtin_scenarios())
def test_builtin_scenarios_load(name):
    scenario = load_named_scenario(name)
    assert scenario.name == name


def test_the_paper_scenarios_are_built_in():
    assert {"paper_situation_1", "paper_situation_2"} <= set(builtin_scenarios())


def test_paper_situation_files_state_the_paper_setup():
    one = load_named_scenario("paper_situation_1")
    two = load_named_scenario("paper_situation_2")
    assert one.robot.start.theta == pytest.approx(-math.pi / 4)
    assert two.robot.start.theta == pytest.approx(math.pi / 4)
    for s in (one, two):
        assert (s.robot.start.x, s.robot.start.y) == (1.0, 2.0)
        assert [(c.x, c.y, c.radius) for c in s.world.cylinders] == [(1.5, 0.5, 0.3),
                                                                     (3.0, 2.0, 0.3)]
        assert (s.robot.capsule.radius, s.robot.capsule.left, s.robot.capsule.right) == (
            0.3, 0.3, 0.3)


def test_defaults_fill_missing_keys():
    scenario = load_scenario(data=MINIMAL)
    assert scenario.method == "capsule"
    assert scenario.controller.translational.v_max == 0.5
    assert scenario.robot.capsule is None
    assert scenario.world.cylinders[0].height == 1.0


@pytest.mark.parametrize("text, message", [
    (MINIMAL + "colour: red\n", r"unknown key 'colour'"),
    (MINIMAL.replace("radius: 0.2", "radius: 0.2, radiuss: 1"),
     r"unknown key 'world.cylinders\[0\].radiuss'"),
    (MINIMAL + "controller: {translational: {vmax: 1}}\n",
     r"unknown key 'controller.translational.vmax'"),
    (MINIMAL.replace("radius: 0.2", "radius: -0.2"), r"world.cylinders\[0\].radius must be > 0"),
    (MINIMAL.replace("radius: 0.2", "radius: .nan"), r"world.cylinders\[0\].radius"),
    (MINIMAL.replace("x: 3.0", "x: .inf"), r"goal.x must be a finite number"),
    (MINIMAL + "controller: {translational: {eta: 1.5}}\n",
     r"controller.translational.eta must be >= 0 and < 1"),
    (MINIMAL + "controller: {num_directions: 12}\n", r"controller.num_directions"),
    (MINIMAL + "method: square\n", r"method must be one of"),
    (MINIMAL.replace("radius: 0.2", "radius: big"), r"could not convert|radius"),
    (MINIMAL.replace("robot: {", "robot: {arm: up, "),
     r"robot.arm must be one of 'none', 'left', 'right'"),
    (MINIMAL + "robot: {arm: left}\n", r"key 'robot' appears twice"),
    ("name: [unclosed", r"not valid YAML"),
    ("- 1\n- 2\n", r"scenario must be a mapping"),
])
def test_bad_input_names_the_field(text, message):
    with pytest.raises(ScenarioError, match=message):
        load_scenario(data=text)


def test_unknown_scenario_name_lists_builtins():
    with pytest.raises(ScenarioError, match="paper_situation_1"):
        load_named_scenario("no_such_scenario")


def test_moving_cylinder_paths():
    constant = MovingCylinderSpec(start=[0.0, 0.0], velocity=[0.2, -0.1])
    assert constant.position(2.0) == pytest.approx([0.4, -0.2])
    loop = MovingCylinderSpec(start=[0.0, 0.0], waypoints=[[1.0, 0.0]], speed=0.5, loop=True)
    assert loop.position(1.0) == pytest.approx([0.5, 0.0])
    assert loop.position(3.0) == pytest.approx([0.5, 0.0])  # on its way back
    assert loop.position(4.0) == pytest.approx([0.0, 0.0])
    once = MovingCylinderSpec(start=[0.0, 0.0], waypoints=[[1.0, 0.0]], speed=0.5, loop=False)
    assert once.position(10.0) == pytest.approx([1.0, 0.0])
