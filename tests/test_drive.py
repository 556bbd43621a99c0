"""The omni base drive in the MultibodyPlant: twist tracking, saturation, contact."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from fpm_drake.fpm.kinematics import inverse_kinematics, saturate_twist
from fpm_drake.scenario import load_scenario
from fpm_drake.world import make_world


def drive(wheel_command, world_yaml="{}", duration=2.0, mode="plant", theta=0.3):
    scenario = load_scenario(data=f"name: t\nrobot: {{start: {{theta: {theta}}}}}\n"
                                  f"world: {world_yaml}\n")
    world = make_world(scenario.replaced(mode=mode))
    builder = DiagramBuilder()
    world_system = builder.AddSystem(world.diagram)
    source = builder.AddSystem(ConstantVectorSource(np.asarray(wheel_command, dtype=float)))
    builder.Connect(source.get_output_port(), world_system.GetInputPort(
        "robot_wheel_speed_command"))
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(duration)
    context = world_system.GetMyContextFromRoot(simulator.get_context())
    return world, world_system, context


def body_twist(state):
    x, y, theta, v_x, v_y, omega = state
    c, s = math.cos(theta), math.sin(theta)
    return np.array([c * v_x + s * v_y, -s * v_x + c * v_y, omega])


@pytest.mark.parametrize("mode", ["plant", "kinematic"])
@pytest.mark.parametrize("twist", [(0.4, 0.0, 0.0), (0.0, 0.4, 0.0), (0.0, 0.0, 0.8),
                                   (0.3, -0.2, 0.5)])
def test_commanded_twists_are_tracked(twist, mode):
    scenario_wheels = make_world(load_scenario(data="name: t").replaced(mode=mode)).robots[
        0].wheels
    command = inverse_kinematics(np.array(twist), scenario_wheels.jacobian)
    _, world_system, context = drive(command, mode=mode)
    achieved = body_twist(world_system.GetOutputPort("robot_state").Eval(context))
    error = np.linalg.norm(achieved - np.array(twist))
    assert error <= 0.02 * np.linalg.norm(twist)  # steady state within 2 %
    np.testing.assert_allclose(world_system.GetOutputPort("robot_wheel_speeds").Eval(context),
                               command, atol=1e-6)


def test_saturation_keeps_the_twist_direction():
    wheels = make_world(load_scenario(data="name: t")).robots[0].wheels
    requested = np.array([1.5, 1.0, 2.0])  # far beyond the 1 m/s wheel limit
    scaled, speeds, scale = saturate_twist(requested, wheels.jacobian, wheels.max_wheel_speed)
    assert scale > 1.5
    _, world_system, context = drive(speeds)
    achieved = body_twist(world_system.GetOutputPort("robot_state").Eval(context))
    np.testing.assert_allclose(achieved, requested / scale, rtol=0.02, atol=1e-3)
    cosine = achieved @ requested / np.linalg.norm(achieved) / np.linalg.norm(requested)
    assert cosine > 0.9999
    assert np.max(np.abs(world_system.GetOutputPort("robot_wheel_speeds").Eval(context))) \
        <= wheels.max_wheel_speed + 1e-9


def test_body_pushed_into_a_wall_stops_without_tunnelling():
    wheels = make_world(load_scenario(data="name: t")).robots[0].wheels
    command = inverse_kinematics(np.array([0.5, 0.0, 0.0]), wheels.jacobian)
    # A 0.1 m wall whose near face is at x = 1.0; the chassis front is at x + 0.2.
    _, world_system, context = drive(
        command, "{walls: [{start: [1.05, -3], end: [1.05, 3], thickness: 0.1}]}",
        duration=6.0, theta=0.0)
    x, y, theta, v_x, v_y, omega = world_system.GetOutputPort("robot_state").Eval(context)
    penetration = x + 0.2 - 1.0
    assert -1e-3 < penetration < 0.01  # it is touching, and 400 N sinks in only millimetres
    assert abs(v_x) < 0.01  # stopped, still pushing
    assert world_system.GetOutputPort("robot_clearance").Eval(context)[0] > -0.01


@pytest.mark.parametrize("mode", ["plant", "kinematic"])
def test_the_motors_follow_the_motor_model(mode):
    """The C++ motor primitives behave as kinematics.motor_response, whose steps
    compose exactly (so the IK can predict a whole control period at once)."""
    from fpm_drake.fpm.kinematics import motor_response

    command = np.array([0.5, -0.3, 0.2, 2.0])  # the last beyond the 1 m/s limit
    _, world_system, context = drive(command, duration=0.1, mode=mode)
    measured = world_system.GetOutputPort("robot_wheel_speeds").Eval(context)
    one_go = motor_response(np.zeros(4), command, 0.1, 0.05, 1.0)
    stepwise = motor_response(motor_response(np.zeros(4), command, 0.05, 0.05, 1.0), command,
                              0.05, 0.05, 1.0)
    np.testing.assert_allclose(stepwise, one_go, atol=1e-12)
    np.testing.assert_allclose(measured, one_go, atol=1e-9)
    assert measured[3] < 1.0  # clamped to the speed limit
