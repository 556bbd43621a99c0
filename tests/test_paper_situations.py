"""Paper §4.1: the translational decision in Situations I and II (Figs. 11–12),
and mirror symmetry of the whole decision."""

import dataclasses
import math

import numpy as np
import pytest

from fpm_drake.fpm.directions import ccw_to_paper_cw
from fpm_drake.fpm.parameters import FpmParams, method_params
from fpm_drake.fpm.planar_scene import PlanarScene
from fpm_drake.fpm.step import decide_in_scene
from fpm_drake.robot_model import robot_capsule
from fpm_drake.scenario import load_named_scenario

pytestmark = pytest.mark.fast

TOLERANCE = 0.1  # rad, the tolerance on the paper's reported directions


def decide_scenario(name):
    scenario = load_named_scenario(name)
    params = scenario.fpm_params(robot_capsule(scenario.robot))
    return decide_in_scene(params, scenario.world.planar_scene(0.0),
                           scenario.robot.start.as_array(), scenario.goal.as_array())


@pytest.mark.parametrize("name, paper_cw", [
    ("paper_situation_1", -1.35),  # §4.1.1: goes round
    ("paper_situation_2", 1.37),   # §4.1.2: through the gap
])
def test_reproduces_the_papers_direction(name, paper_cw):
    decision = decide_scenario(name)
    phi_out_ccw = decision.translational.phi_out
    # The paper measures clockwise from the front; the API counter-clockwise:
    # paper_cw = −ccw.
    assert ccw_to_paper_cw(phi_out_ccw) == pytest.approx(-phi_out_ccw)
    assert abs(-phi_out_ccw - paper_cw) <= TOLERANCE


def test_situation_two_heads_through_the_gap_toward_the_goal():
    decision = decide_scenario("paper_situation_2")
    world_direction = math.pi / 4 + decision.translational.phi_out
    goal_bearing = math.atan2(0.0 - 2.0, 4.0 - 1.0)
    assert world_direction == pytest.approx(goal_bearing, abs=0.05)
    assert decision.translational.v_out > 0.45


def mirror(point, X_WR):
    """Reflects a world point across the line through the robot along its heading."""
    x, y, theta = X_WR
    c, s = math.cos(2 * theta), math.sin(2 * theta)
    d = np.asarray(point) - (x, y)
    return np.array([x + c * d[0] + s * d[1], y + s * d[0] - c * d[1]])


@pytest.mark.parametrize("method", ["capsule", "circle"])
@pytest.mark.parametrize("theta", [-math.pi / 4, math.pi / 4, 0.3])
def test_mirrored_situation_mirrors_the_decision(method, theta):
    params = method_params(method, FpmParams())
    X_WR = np.array([1.0, 2.0, theta])
    circles = np.array([[1.5, 0.5, 0.3], [3.0, 2.0, 0.3], [2.2, 3.1, 0.2]])
    boxes = np.array([[4.5, 1.0, 0.4, 0.5, 0.1]])
    goal = np.array([4.0, 0.0, 0.2])
    decision = decide_in_scene(params, PlanarScene(circles, boxes), X_WR, goal)

    m_circles = np.column_stack([[mirror(c[:2], X_WR) for c in circles], circles[:, 2]])
    m_boxes = np.column_stack([[mirror(b[:2], X_WR) for b in boxes], 2 * theta - boxes[:, 2],
                               boxes[:, 3:]])
    m_goal = np.append(mirror(goal[:2], X_WR), 2 * theta - goal[2])
    mirrored = decide_in_scene(params, PlanarScene(m_circles, m_boxes), X_WR, m_goal)

    assert mirrored.translational.phi_out == pytest.approx(-decision.translational.phi_out,
                                                           abs=1e-9)
    assert mirrored.translational.v_out == pytest.approx(decision.translational.v_out)
    assert mirrored.rotational.phi_ori == pytest.approx(-decision.rotational.phi_ori, abs=1e-6)
    assert mirrored.rotational.omega == pytest.approx(-decision.rotational.omega, abs=1e-6)
    np.testing.assert_allclose(mirrored.translational.mu_mix[1:],
                               decision.translational.mu_mix[1:][::-1], atol=1e-9)


def test_method_one_is_a_parameter_set():
    circle = method_params("circle")
    assert circle.capsule.radius == 0.6 and circle.capsule.left == circle.capsule.right == 0
    assert not circle.rotational.enabled
    # The paper's notches, for a move for ever (eq. 6).
    circle = dataclasses.replace(circle, translational=dataclasses.replace(
        circle.translational, travel=0.0))
    decision = decide_in_scene(circle, PlanarScene([[2.5, 1.2, 0.3], [2.5, -1.2, 0.3]]),
                               (0.0, 0.0, 0.0), (8.0, 0.0, 0.0))
    assert decision.rotational.omega == 0.0
    # The 0.6 m circle cannot head straight between columns 2.4 m apart.
    assert abs(decision.translational.phi_out) > 0.05


def test_the_math_imports_without_drake():
    import subprocess
    import sys

    code = ("import sys, fpm_drake.fpm.decision, fpm_drake.fpm.kinematics, fpm_drake.fpm.capsule; "
            "sys.exit(1 if 'pydrake' in sys.modules else 0)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
