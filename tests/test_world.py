"""The Drake world: sensing through the query object, the clearance monitor,
the robot model and its capsule."""

import math

import numpy as np
import pytest
from pydrake.geometry import Role
from pydrake.systems.framework import DiagramBuilder

from fpm_drake.fpm.capsule import Capsule, capsule_contains
from fpm_drake.fpm.directions import direction_grid
from fpm_drake.robot_model import CapsuleDoesNotContainBody, model_footprint, robot_capsule
from fpm_drake.scenario import RobotSpec, load_scenario
from fpm_drake.world import make_world

GRID = direction_grid(360)
FRONT = 180  # index of ψ = 0


def world_for(yaml_world: str, start=(0.0, 0.0, 0.0), mode="kinematic", extra=""):
    scenario = load_scenario(data=f"""
name: test
robot: {{start: {{x: {start[0]}, y: {start[1]}, theta: {start[2]}}}}}
world: {yaml_world}
{extra}
""")
    world = make_world(scenario.replaced(mode=mode))
    context = world.diagram.CreateDefaultContext()
    return world, context


def evaluate(world, context, port):
    return world.diagram.GetOutputPort(port).Eval(context)


def test_cylinder_range_is_analytic():
    world, context = world_for("{cylinders: [{x: 3.0, y: 1.0, radius: 0.4}]}")
    ranges = evaluate(world, context, "robot_ranges")
    bearing = math.atan2(1.0, 3.0)
    k = int(np.argmin(np.abs(GRID - bearing)))
    psi = GRID[k]
    # Ray–circle: t = (c·u) − sqrt((c·u)² − |c|² + r²).
    b = 3.0 * math.cos(psi) + 1.0 * math.sin(psi)
    assert ranges[k] == pytest.approx(b - math.sqrt(b * b - 10.0 + 0.16), abs=1e-9)
    assert ranges[0] == 4.0  # behind: nothing within the range a = 4 m
    obstacles = evaluate(world, context, "robot_obstacles")
    assert obstacles.num_circles == 1
    np.testing.assert_allclose(obstacles.p_RQ[0], [3.0, 1.0], atol=1e-12)
    assert obstacles.radii[0] == pytest.approx(0.4)


def test_wall_and_rotated_robot():
    # A wall along y = 2 seen by a robot turned +90° (so the wall is ahead).
    world, context = world_for(
        "{walls: [{start: [-5, 2.05], end: [5, 2.05], thickness: 0.1}]}",
        start=(0.0, 0.0, math.pi / 2))
    ranges = evaluate(world, context, "robot_ranges")
    mask = np.abs(GRID) < math.acos(2.0 / 4.0) - 0.01
    np.testing.assert_allclose(ranges[mask], 2.0 / np.cos(GRID[mask]), atol=1e-9)
    obstacles = evaluate(world, context, "robot_obstacles")
    assert obstacles.num_circles == 0
    np.testing.assert_allclose(obstacles.p_RQ[:, 0], 2.0, atol=1e-9)  # points ahead, at 2 m
    assert np.all(obstacles.radii == 0.0)


def test_box_at_an_angle():
    world, context = world_for(
        "{boxes: [{x: 3.0, y: 0.0, yaw: 0.7853981633974483, length: 1.0, width: 1.0}]}")
    ranges = evaluate(world, context, "robot_ranges")
    assert ranges[FRONT] == pytest.approx(3.0 - math.sqrt(0.5), abs=1e-9)


def test_moving_obstacle_is_sensed_where_it_is_at_that_time():
    world, context = world_for(
        "{moving_cylinders: [{radius: 0.3, start: [3.0, -2.0], velocity: [0.0, 0.5]}]}")
    assert evaluate(world, context, "robot_ranges")[FRONT] == 4.0  # at t = 0 it is off-axis
    context.SetTime(4.0)  # now at (3, 0)
    assert evaluate(world, context, "robot_ranges")[FRONT] == pytest.approx(2.7, abs=1e-9)
    np.testing.assert_allclose(evaluate(world, context, "moving_obstacle_positions"), [3.0, 0.0])
    assert evaluate(world, context, "robot_clearance")[0] == pytest.approx(1.0)  # capped


def sphere_traced_range(query_object, excluded, origin, direction, max_range):
    """Marches along the beam by the smallest signed distance to any geometry
    (Drake's ComputeSignedDistanceToPoint) — slow, but independent."""
    t = 0.0
    while t < max_range:
        point = origin + t * direction
        distances = [d.distance for d in query_object.ComputeSignedDistanceToPoint(point, 10.0)
                     if d.id_G not in excluded]
        step = min(distances) if distances else max_range
        if step < 1e-7:
            return t
        t += step
    return max_range


def test_random_scene_against_sphere_tracing_oracle():
    rng = np.random.default_rng(11)
    cylinders = ", ".join(
        f"{{x: {x:.3f}, y: {y:.3f}, radius: {r:.3f}}}"
        for x, y, r in zip(rng.uniform(-3.5, 3.5, 8), rng.uniform(-3.5, 3.5, 8),
                           rng.uniform(0.1, 0.4, 8)) if math.hypot(x, y) > 1.5)
    boxes = ", ".join(
        f"{{x: {x:.3f}, y: {y:.3f}, yaw: {yaw:.3f}, length: {lx:.3f}, width: {ly:.3f}}}"
        for x, y, yaw, lx, ly in zip(rng.uniform(-3.5, 3.5, 5), rng.uniform(-3.5, 3.5, 5),
                                     rng.uniform(-3, 3, 5), rng.uniform(0.2, 1.0, 5),
                                     rng.uniform(0.2, 1.0, 5)) if math.hypot(x, y) > 1.8)
    world, context = world_for(f"{{cylinders: [{cylinders}], boxes: [{boxes}]}}",
                               start=(0.0, 0.0, 0.4))
    ranges = evaluate(world, context, "robot_ranges")
    query_object = evaluate(world, context, "query_object")
    excluded = set(world.robots[0].geometry_ids)
    origin = np.array([0.0, 0.0, 0.25])
    for k in range(0, 360, 10):
        psi = GRID[k] + 0.4
        direction = np.array([math.cos(psi), math.sin(psi), 0.0])
        assert ranges[k] == pytest.approx(
            sphere_traced_range(query_object, excluded, origin, direction, 4.0), abs=1e-5)


def test_clearance_against_analytic_box_to_cylinder_distance():
    # Robot (0.4 m deep, 1.0 m wide) at the origin; a column of radius 0.3
    # at (1.0, 0.2): the nearest face is x = 0.2, so clearance = 1.0 − 0.2 − 0.3.
    world, context = world_for("{cylinders: [{x: 1.0, y: 0.2, radius: 0.3}]}",
                               extra="sensors: {clearance_max_distance: 5.0}")
    assert evaluate(world, context, "robot_clearance")[0] == pytest.approx(0.5, abs=1e-6)
    # Past the corner (0.2, 0.5): distance to the corner minus the radius.
    world, context = world_for("{cylinders: [{x: 1.0, y: 1.5, radius: 0.3}]}",
                               extra="sensors: {clearance_max_distance: 5.0}")
    assert evaluate(world, context, "robot_clearance")[0] == pytest.approx(
        math.hypot(0.8, 1.0) - 0.3, abs=1e-6)
    # Overlap: negative. (A scenario may not start in an obstacle, so the
    # kinematic base is moved there in the context.)
    world, context = world_for("{cylinders: [{x: 1.0, y: 0.2, radius: 0.3}]}")
    base = world.diagram.GetSubsystemByName("robot_base")
    base.GetMyMutableContextFromRoot(context).SetDiscreteState([0.6, 0.0, 0.0, 0, 0, 0, 0])
    assert evaluate(world, context, "robot_clearance")[0] == pytest.approx(-0.1, abs=1e-6)


def test_model_capsule_fit_and_arm():
    plain = robot_capsule(RobotSpec(arm="none"))
    assert capsule_contains(plain, model_footprint("none"))
    assert plain.left == pytest.approx(plain.right)
    assert plain.radius == pytest.approx(0.2077, abs=1e-3)  # depth 0.4 m, width 1.0 m
    left_arm = robot_capsule(RobotSpec(arm="left"))
    # The arm reaches 0.3 m beyond the side (y = 0.8 m): the capsule is asymmetric.
    assert left_arm.left > left_arm.right
    assert left_arm.left + left_arm.radius >= 0.8 - 1e-9
    assert capsule_contains(left_arm, model_footprint("left"))
    right_arm = robot_capsule(RobotSpec(arm="right"))
    assert right_arm.right == pytest.approx(left_arm.left)
    # The paper's capsule contains the plain body, not the one with an arm.
    assert robot_capsule(RobotSpec(capsule=Capsule(0.3, 0.3, 0.3))) == Capsule(0.3, 0.3, 0.3)
    with pytest.raises(CapsuleDoesNotContainBody, match="robot.capsule .* does not contain"):
        robot_capsule(RobotSpec(capsule=Capsule(0.3, 0.3, 0.3), arm="left"))


def test_world_checks_the_capsule_at_start_up():
    scenario = load_scenario(data="name: t\nrobot: {capsule: {radius: 0.1, left: 0.1, right: 0.1}}")
    with pytest.raises(ValueError, match="does not contain the robot's collision geometry"):
        make_world(scenario)


def test_world_geometry_roles_and_ports():
    world, context = world_for("{cylinders: [{x: 2, y: 0, radius: 0.3}], "
                               "moving_cylinders: [{radius: 0.3, start: [4, 4]}]}", mode="plant")
    diagram = world.diagram
    assert diagram.get_name() == "world"
    for port in ("robot_state", "robot_wheel_speeds", "robot_ranges", "robot_range_scan",
                 "robot_obstacles", "robot_clearance", "query_object",
                 "moving_obstacle_positions"):
        assert diagram.HasOutputPort(port)
    assert diagram.HasInputPort("robot_wheel_speed_command")
    inspector = world.scene_graph.model_inspector()
    # Static obstacles are anchored; the floor is not a proximity geometry.
    assert inspector.NumAnchoredGeometries() >= 1
    assert inspector.NumGeometriesWithRole(Role.kProximity) == 1 + 1 + 1  # chassis, column, mover
    builder = DiagramBuilder()
    builder.AddSystem(world.diagram)


def test_moving_obstacle_through_columns_and_robot_in_the_plant():
    """The plant cannot touch geometry it does not own: the world filters it,
    so a mover crossing a column and the robot neither crashes the plant nor
    goes unseen by the clearance monitor."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.primitives import ConstantVectorSource

    scenario = load_scenario(data="""
name: crossing
world:
  cylinders: [{x: 1.0, y: 2.0, radius: 0.3}]
  moving_cylinders: [{radius: 0.3, start: [1.0, 3.0], velocity: [-0.25, -0.75]}]
""")
    world = make_world(scenario.replaced(mode="plant"))
    builder = DiagramBuilder()
    system = builder.AddSystem(world.diagram)
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(4)))
    builder.Connect(zero.get_output_port(), system.GetInputPort("robot_wheel_speed_command"))
    simulator = Simulator(builder.Build())
    context = system.GetMyContextFromRoot(simulator.get_context())
    clearances = []
    for t in np.arange(0.5, 6.0, 0.5):
        simulator.AdvanceTo(t)
        clearances.append(system.GetOutputPort("robot_clearance").Eval(context)[0])
    assert min(clearances) < 0.0  # the mover struck the robot at rest
    state = system.GetOutputPort("robot_state").Eval(context)
    np.testing.assert_allclose(state[:3], 0.0, atol=1e-9)  # it was a ghost to the plant
