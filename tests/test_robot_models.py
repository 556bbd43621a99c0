"""Robot models other than the shipped wide robot (issue 32): wheels, capsule
and footprint read from a URDF, refusals, a user's own model driving through
a gap, the navigation builder in a diagram built by hand."""

import dataclasses
import math
import textwrap

import numpy as np
import pytest
from pydrake.geometry import Box
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import PlanarJoint
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from fpm_drake.cli import main as cli_main
from fpm_drake.fpm.capsule import capsule_contains
from fpm_drake.fpm.parameters import OmniWheelParams, WheelLayout
from fpm_drake.navigation import FpmNavigationConfig, add_fpm_navigation
from fpm_drake.robot_model import body_half_depth, model_footprint, model_wheels, robot_capsule
from fpm_drake.scenario import GoalSpec, RobotSpec, load_named_scenario, load_scenario
from fpm_drake.simulation import simulate

CART = "package://fpm_drake/mecanum_cart.urdf"
KIWI = "package://fpm_drake/three_omni_base.urdf"
WIDE = "package://fpm_drake/wide_robot.urdf"


def wheel_link(name, x, y, yaw, radius=0.05, joint_name=None):
    """A URDF wheel link and its continuous joint on ``base_link``, the axle
    along the joint frame's z, turned to ``yaw`` in the floor plane."""
    return f"""
  <link name="{name}">
    <inertial><mass value="0.5"/><inertia ixx="0.0004" iyy="0.0004" izz="0.0006"
      ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><cylinder radius="{radius}" length="0.04"/></geometry></visual>
  </link>
  <joint name="{joint_name or name + '_joint'}" type="continuous">
    <parent link="base_link"/><child link="{name}"/>
    <origin xyz="{x} {y} {radius}" rpy="0 1.5707963267948966 {yaw}"/>
    <axis xyz="0 0 1"/>
  </joint>"""


def user_urdf(wheels: str, depth=0.5, width=1.2) -> str:
    return textwrap.dedent(f"""\
        <?xml version="1.0"?>
        <robot name="user_base">
          <link name="base_link">
            <inertial><origin xyz="0 0 0.25"/><mass value="20"/>
              <inertia ixx="2.5" iyy="0.6" izz="2.8" ixy="0" ixz="0" iyz="0"/></inertial>
            <collision><origin xyz="0 0 0.25"/>
              <geometry><box size="{depth} {width} 0.3"/></geometry></collision>
          </link>""") + wheels + "\n</robot>\n"


def plus_wheels(half_depth=0.15, half_width=0.5) -> str:
    """Four omni wheels in a "+" (front, left, back, right), axles radial: not
    eq. (23)'s X."""
    return "".join(wheel_link(n, x, y, math.atan2(y, x)) for n, (x, y) in [
        ("wheel_front", (half_depth, 0.0)), ("wheel_left", (0.0, half_width)),
        ("wheel_back", (-half_depth, 0.0)), ("wheel_right", (0.0, -half_width))])


@pytest.mark.fast
def test_the_shipped_models_give_their_wheel_rows():
    wide = model_wheels(model=WIDE)
    assert isinstance(wide, OmniWheelParams)  # the paper's layout, eq. (23)'s closed form
    assert wide.gradient_angle == pytest.approx(math.pi / 8, abs=1e-6)
    assert wide.half_diagonal == pytest.approx(0.38, abs=1e-6)
    cart = model_wheels(model=CART)
    assert isinstance(cart, WheelLayout) and cart.num_wheels == 4
    k = 0.2 + 0.55  # the textbook mecanum rows, FL, FR, RL, RR
    np.testing.assert_allclose(cart.jacobian, [[1, -1, -k], [1, 1, k], [1, 1, -k], [1, -1, k]],
                               atol=1e-6)
    assert cart.wheel_radius == pytest.approx(0.08)
    kiwi = model_wheels(model=KIWI)
    assert kiwi.num_wheels == 3
    beta = np.array([0.0, 2 * math.pi / 3, -2 * math.pi / 3])
    np.testing.assert_allclose(kiwi.jacobian, np.column_stack(
        [-np.sin(beta), np.cos(beta), np.full(3, 0.21)]), atol=1e-6)


@pytest.mark.fast
@pytest.mark.parametrize("model, depth", [(WIDE, 0.4), (CART, 0.6), (KIWI, 0.45)])
def test_each_model_gets_a_capsule_that_contains_it(model, depth):
    capsule = robot_capsule(RobotSpec(model=model))
    assert capsule_contains(capsule, model_footprint("none", model), tolerance=1e-9)
    assert 2 * body_half_depth("none", model) == pytest.approx(depth)
    assert capsule.radius >= depth / 2 - 1e-9  # the narrow side is the capsule's radius


def refused(tmp_path, capsys, model_text: str | None, model_name="robot.urdf") -> str:
    """The one error line of ``simulate`` on a scenario whose robot.model is
    ``model_text`` written to ``model_name`` (None: not written)."""
    if model_text is not None:
        (tmp_path / model_name).write_text(model_text)
    (tmp_path / "scenario.yaml").write_text(
        f"name: own\nrobot: {{model: {model_name}}}\ngoal: {{x: 3.0, y: 0.0}}\n")
    status = cli_main(["simulate", str(tmp_path / "scenario.yaml"), "--out",
                       str(tmp_path / "out"), "--no-html"])
    assert status == 2
    lines = [line for line in capsys.readouterr().err.splitlines() if "error" in line]
    assert len(lines) == 1 and not (tmp_path / "out").exists()
    return lines[0]


@pytest.mark.fast
def test_a_model_that_is_missing_unreadable_or_not_holonomic_is_refused(tmp_path, capsys):
    assert "no such file" in refused(tmp_path, capsys, None)
    assert "cannot be read" in refused(tmp_path, capsys, "<robot name='x'><link name='a'/>")
    assert "at least three wheels" in refused(tmp_path, capsys, user_urdf(""))
    parallel = "".join(wheel_link(f"wheel_{i}", x, y, math.pi / 2) for i, (x, y) in
                       enumerate([(0.2, 0.4), (0.2, -0.4), (-0.2, 0.4), (-0.2, -0.4)]))
    line = refused(tmp_path, capsys, user_urdf(parallel))  # a skid-steer: axles all along y
    assert "not holonomic" in line and "robot.urdf" in line
    (tmp_path / "scenario.yaml").write_text(  # a fourth wheel the three-wheel base lacks
        f"name: own\nrobot: {{model: '{KIWI}', drive: {{failed_wheel: 4}}}}\n"
        "goal: {x: 3.0, y: 0.0}\n")
    assert cli_main(["simulate", str(tmp_path / "scenario.yaml"), "--out",
                     str(tmp_path / "out"), "--no-html"]) == 2
    assert "failed_wheel must be in [0, 3]" in capsys.readouterr().err


@pytest.mark.fast
def test_every_link_of_the_model_counts_for_its_footprint(tmp_path):
    """A bumper on a fixed joint is part of the body: the footprint, the
    capsule and the robot's own geometry (which the sensors leave out)."""
    bumper = """
  <link name="bumper"><collision><origin xyz="0 0 0.2"/>
    <geometry><box size="0.1 0.8 0.1"/></geometry></collision></link>
  <joint name="bumper_mount" type="fixed"><parent link="base_link"/><child link="bumper"/>
    <origin xyz="0.3 0 0"/></joint>"""
    model = tmp_path / "bumped.urdf"
    model.write_text(user_urdf(plus_wheels() + bumper))
    footprint = model_footprint("none", str(model))
    assert footprint[:, 0].max() == pytest.approx(0.35)  # the bumper's front, not 0.25
    assert capsule_contains(robot_capsule(RobotSpec(model=str(model))), footprint,
                            tolerance=1e-9)


@pytest.mark.fast
def test_models_that_break_the_convention_are_refused_naming_the_file(tmp_path, capsys):
    welded = user_urdf(plus_wheels()).replace(
        "</robot>", '<link name="world"/><joint name="fix" type="fixed">'
        '<parent link="world"/><child link="base_link"/></joint></robot>')
    assert "must be free" in refused(tmp_path, capsys, welded)
    uneven = plus_wheels().replace('radius="0.05" length', 'radius="0.07" length', 1)
    assert "radii differ" in refused(tmp_path, capsys, user_urdf(uneven))
    (tmp_path / "folder.urdf").mkdir()
    assert "is a folder" in refused(tmp_path, capsys, None, "folder.urdf")


@pytest.mark.fast
def test_a_suite_entrys_robot_file_is_relative_to_the_suite(tmp_path):
    from fpm_drake.batch import expand_suite, load_suite

    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "base.urdf").write_text(user_urdf(plus_wheels()))
    (tmp_path / "suite.yaml").write_text(textwrap.dedent("""\
        name: own
        methods: [capsule]
        entries:
          - family: gap
            params: {width: 1.3}
            robot: models/base.urdf
        """))
    suite = load_suite(str(tmp_path / "suite.yaml"))
    assert suite.entries[0].robot == str(tmp_path / "models" / "base.urdf")
    (task,) = expand_suite(suite, tmp_path / "out")
    assert task.scenario().robot.model == str(tmp_path / "models" / "base.urdf")
    assert task.run_id.endswith("_base__capsule")


def add_user_robots(plant, folder, count: int, spacing: float = 0.0) -> list:
    """``count`` copies of a user URDF written into ``folder`` (four omni
    wheels in a "+"), each on a PlanarJoint ``spacing`` apart along y; the
    plant finalized."""
    model = folder / "user_base.urdf"
    model.write_text(user_urdf(plus_wheels()))
    parser = Parser(plant)
    parser.SetAutoRenaming(True)
    robots = [parser.AddModels(str(model))[0] for _ in range(count)]
    for i, robot in enumerate(robots):
        joint = plant.AddJoint(PlanarJoint(f"planar_{i}", plant.world_frame(),
                                           plant.GetBodyByName("base_link", robot).body_frame()))
        joint.set_default_translation([0.0, spacing * i])
    plant.Finalize()
    return robots


@pytest.mark.fast
def test_a_second_robot_on_one_force_input_is_refused_in_one_line(tmp_path):
    from fpm_drake.fpm.validation import ParameterError

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.01), builder)
    robots = add_user_robots(plant, tmp_path, count=2, spacing=2.0)
    config = FpmNavigationConfig(goal=GoalSpec(x=3.0, y=0.0))
    add_fpm_navigation(builder=builder, plant=plant, scene_graph=scene_graph,
                       model_instance=robots[0], config=config)
    with pytest.raises(ParameterError, match="connect_base=False"):
        add_fpm_navigation(builder=builder, plant=plant, scene_graph=scene_graph,
                           model_instance=robots[1],
                           config=dataclasses.replace(config, name="second"))


def test_a_three_wheel_base_and_a_mecanum_cart_pass_their_shipped_scenarios():
    for name in ("three_omni_gap", "mecanum_cart_doorway"):
        scenario = load_named_scenario(name).replaced(mode="kinematic")
        result = simulate(scenario, log_pmfs=False)
        assert result.summary["outcome"] == "reached_goal", name
        assert result.summary["min_clearance_m"] >= 0.15, name
        wheel_columns = [c for c in result.trajectory if c.startswith("wheel_")]
        assert len(wheel_columns) == (3 if name == "three_omni_gap" else 4)


def test_a_users_own_urdf_drives_through_a_gap(tmp_path):
    """A model written here (not shipped), four omni wheels in a "+", 1.2 m
    wide and 0.5 m deep, through a 1.25 m door it fits only turned."""
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "user_base.urdf").write_text(user_urdf(plus_wheels()))
    (tmp_path / "door.yaml").write_text(textwrap.dedent("""\
        name: user_door
        robot: {model: models/user_base.urdf, start: {x: -3.0, y: -0.4, theta: 0.0}}
        goal: {x: 3.0, y: 0.3, theta: 0.0}
        world:
          walls:
            - {start: [0.0, -6.0], end: [0.0, -0.625]}
            - {start: [0.0, 0.625], end: [0.0, 6.0]}
        simulation: {mode: kinematic, duration: 60.0}
        """))
    scenario = load_scenario(tmp_path / "door.yaml")
    assert scenario.robot.model == str(tmp_path / "models" / "user_base.urdf")
    result = simulate(scenario, log_pmfs=False)
    assert result.summary["outcome"] == "reached_goal"
    assert result.summary["path_length_m"] < 8.0  # through the door, not round a wall
    assert result.summary["min_clearance_m"] >= 0.15
    # It turned side-on to pass: the 1.2 m body cannot cross the 1.25 m door square-on.
    x, theta = np.asarray(result.trajectory["x"]), np.asarray(result.trajectory["theta"])
    at_door = np.abs(x) < 0.1
    assert at_door.any() and np.all(np.abs(np.cos(theta[at_door])) < 0.5)


def test_add_fpm_navigation_drives_a_robot_in_a_diagram_built_by_hand(tmp_path):
    """The builder in a plant of our own: a user URDF on a PlanarJoint, a wall
    with a 1.25 m gap, Drake's Simulator; it passes the gap keeping d_s/2."""
    model = tmp_path / "user_base.urdf"
    model.write_text(user_urdf(plus_wheels()))
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=0.01, discrete_contact_approximation="lagged"), builder)
    (robot,) = Parser(plant).AddModels(str(model))
    base = plant.AddJoint(PlanarJoint("planar", plant.world_frame(),
                                      plant.GetBodyByName("base_link").body_frame()))
    base.set_default_translation([-2.5, 0.3])
    for side in (1.0, -1.0):
        X_WG = RigidTransform([0.0, side * (0.625 + 4.0), 0.5])
        plant.RegisterCollisionGeometry(plant.world_body(), X_WG, Box(0.1, 8.0, 1.0),
                                        f"wall{side:+.0f}", CoulombFriction(0.5, 0.5))
    plant.Finalize()
    navigation = add_fpm_navigation(builder=builder, plant=plant, scene_graph=scene_graph,
                                    model_instance=robot,
                                    config=FpmNavigationConfig(goal=GoalSpec(x=2.5, y=0.0)))
    builder.ExportOutput(navigation.ports.state, "state")
    builder.ExportOutput(navigation.clearance_output, "clearance")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_context()
    closest, crossed_inside = math.inf, False
    x_before = -2.5
    while context.get_time() < 40.0:
        simulator.AdvanceTo(context.get_time() + 0.1)
        x, y = diagram.GetOutputPort("state").Eval(context)[:2]
        closest = min(closest, diagram.GetOutputPort("clearance").Eval(context)[0])
        if x_before < 0.0 <= x:
            crossed_inside = abs(y) < 0.625
        x_before = x
        if math.hypot(x - 2.5, y) < 0.1:
            break
    assert navigation.robot.wheels.num_wheels == 4
    assert isinstance(navigation.robot.wheels, WheelLayout)
    assert crossed_inside and math.hypot(x - 2.5, y) < 0.1
    assert closest >= 0.15


@pytest.mark.slow
def test_robots_of_different_sizes_meet_in_a_corridor():
    """The 1.4 m cart and the 1.0 m robot, each on its own model, meet head
    on in a 2.6 m corridor and both reach their goals without contact,
    passing each other inside it (0.6 + 0.4 m of bodies side-on and three
    d_s fit): before the robots passed side-on sharing d_s, the cart backed
    out and went round outside (74.5 s)."""
    scenario = load_named_scenario("cart_meets_robot").replaced(mode="kinematic")
    result = simulate(scenario, log_pmfs=False)
    summary, trajectory = result.summary, result.trajectory
    assert summary["capsule"]["left"] > 0.55  # the cart's capsule, not the wide robot's
    assert summary["outcome"] == "reached_goal" and summary["contacts"] == 0
    assert all(t is not None for t in summary["other_robots_time_to_goal_s"].values())
    half_width = scenario.world.walls[0].start[1]
    for name in ("y", "wide_robot_y"):
        assert np.abs(trajectory[name]).max() < half_width
    assert trajectory["x"].min() > -0.5 and trajectory["wide_robot_x"].max() < 10.5
    assert summary["time_to_goal_s"] < 40.0


def test_two_kinematic_robots_in_a_plant_built_by_hand_reach_their_goals(tmp_path):
    """base: kinematic — a plant registered with SceneGraph but never stepped,
    two user robots connected together (connect_fpm_navigations); each drives
    to its own goal, and the two bases pose their own geometry."""
    from pydrake.geometry import SceneGraph
    from pydrake.multibody.plant import MultibodyPlant

    from fpm_drake.navigation import connect_fpm_navigations

    builder = DiagramBuilder()
    scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
    plant = MultibodyPlant(0.0)
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    robots = add_user_robots(plant, tmp_path, count=2, spacing=3.0)
    goals = [GoalSpec(x=2.0, y=0.0, theta=0.5), GoalSpec(x=-2.0, y=3.0, theta=-0.5)]
    navigations = [add_fpm_navigation(
        builder=builder, plant=plant, scene_graph=scene_graph, model_instance=robot,
        config=FpmNavigationConfig(goal=goal, name=f"base_{i}", base="kinematic"),
        connect_base=False) for i, (robot, goal) in enumerate(zip(robots, goals))]
    connect_fpm_navigations(builder=builder, plant=plant, scene_graph=scene_graph,
                            navigations=navigations)
    for i, navigation in enumerate(navigations):
        builder.ExportOutput(navigation.ports.state, f"state_{i}")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(20.0)
    context = simulator.get_context()
    for i, goal in enumerate(goals):
        x, y, theta = diagram.GetOutputPort(f"state_{i}").Eval(context)[:3]
        assert math.hypot(x - goal.x, y - goal.y) < 0.1 and abs(theta - goal.theta) < 0.1
    # The geometry went with the bases: SceneGraph sees each chassis at its pose.
    sg_context = scene_graph.GetMyContextFromRoot(context)
    for robot, goal in zip(robots, goals):
        frame = plant.GetBodyFrameIdOrThrow(plant.GetBodyByName("base_link", robot).index())
        pose = scene_graph.get_query_output_port().Eval(sg_context).GetPoseInWorld(frame)
        assert np.allclose(pose.translation()[:2], [goal.x, goal.y], atol=0.1)


@pytest.mark.fast
def test_a_kinematic_base_on_a_stepped_plant_and_mixed_bases_are_refused(tmp_path):
    from fpm_drake.fpm.validation import ParameterError
    from fpm_drake.navigation import connect_fpm_navigations

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.01), builder)
    (robot,) = add_user_robots(plant, tmp_path, count=1)
    config = FpmNavigationConfig(goal=GoalSpec(x=3.0), base="kinematic")
    with pytest.raises(ParameterError, match="base 'kinematic' poses a plant that is not "
                                             "stepped"):
        add_fpm_navigation(builder=builder, plant=plant, scene_graph=scene_graph,
                           model_instance=robot, config=config)
    with pytest.raises(ParameterError, match="base must be one of"):
        add_fpm_navigation(builder=builder, plant=plant, scene_graph=scene_graph,
                           model_instance=robot,
                           config=dataclasses.replace(config, base="wheels"))
    plant_base = add_fpm_navigation(builder=builder, plant=plant, scene_graph=scene_graph,
                                    model_instance=robot,
                                    config=dataclasses.replace(config, base="plant"),
                                    connect_base=False)
    kinematic = dataclasses.replace(plant_base, base="kinematic")
    with pytest.raises(ParameterError, match="share one base kind"):
        connect_fpm_navigations(builder=builder, plant=plant, scene_graph=scene_graph,
                                navigations=[plant_base, kinematic])


@pytest.mark.fast
def test_make_closed_loop_builds_every_robot_with_add_fpm_navigation(monkeypatch):
    """The scenario's closed loop is the component's: one add_fpm_navigation
    per robot, whose controller is the loop's, in plant and kinematic mode."""
    from fpm_drake.simulation import builder as loop_builder

    calls = []

    def recording(**kwargs):
        navigation = add_fpm_navigation(**kwargs)
        calls.append((kwargs["config"].name, kwargs["config"].base, navigation))
        return navigation

    monkeypatch.setattr(loop_builder, "add_fpm_navigation", recording)
    scenario = load_named_scenario("cart_meets_robot")
    for mode in ("kinematic", "plant"):
        calls.clear()
        loop = loop_builder.make_closed_loop(scenario.replaced(mode=mode), log_pmfs=False)
        assert [(name, base) for name, base, _ in calls] == [
            (name, mode) for name in scenario.robot_names()]
        assert loop.controller is calls[0][2].controllers.controller
        assert [r.capsule for r in loop.world.robots] == [n.robot.capsule for *_, n in calls]


@pytest.mark.fast
def test_wiring_mistakes_in_a_plant_built_by_hand_are_refused_in_one_line(tmp_path):
    """A second kinematic robot connected on its own, a navigation connected
    twice, the same instance twice, nothing to connect, a kinematic step
    longer than the control period, a known map without its scene."""
    from pydrake.geometry import SceneGraph
    from pydrake.multibody.plant import MultibodyPlant

    from fpm_drake.fpm.parameters import ControllerParams, GuidanceParams
    from fpm_drake.fpm.validation import ParameterError
    from fpm_drake.navigation import connect_fpm_navigations

    builder = DiagramBuilder()
    scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
    plant = MultibodyPlant(0.0)
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    robots = add_user_robots(plant, tmp_path, count=2, spacing=3.0)
    config = FpmNavigationConfig(goal=GoalSpec(x=3.0), base="kinematic")

    def add(robot, name, **kwargs):
        return add_fpm_navigation(builder=builder, plant=plant, scene_graph=scene_graph,
                                  model_instance=robot,
                                  config=dataclasses.replace(config, name=name, **kwargs),
                                  **({} if "connect_base" not in kwargs
                                     else {"connect_base": kwargs.pop("connect_base")}))

    with pytest.raises(ParameterError, match=r"kinematic_time_step must be <= "
                                             r"controller.control_period"):
        add(robots[0], "slow", kinematic_time_step=0.1)
    known = ControllerParams(guidance=GuidanceParams(mode="known"))
    with pytest.raises(ParameterError, match="guidance.mode 'known' needs known_scene"):
        add(robots[0], "blind_map", controller=known)
    with pytest.raises(ParameterError, match="no navigation to connect"):
        connect_fpm_navigations(builder=builder, plant=plant, scene_graph=scene_graph,
                                navigations=[])
    first = add_fpm_navigation(builder=builder, plant=plant, scene_graph=scene_graph,
                               model_instance=robots[0], config=config, connect_base=False)
    with pytest.raises(ParameterError, match="given twice"):
        connect_fpm_navigations(builder=builder, plant=plant, scene_graph=scene_graph,
                                navigations=[first, first])
    add_fpm_navigation(builder=builder, plant=plant, scene_graph=scene_graph,
                       model_instance=robots[1],
                       config=dataclasses.replace(config, name="second"))  # connected alone
    with pytest.raises(ParameterError, match="geometry pose input in SceneGraph is connected "
                                             "already"):
        add_fpm_navigation(builder=builder, plant=plant, scene_graph=scene_graph,
                           model_instance=robots[0],
                           config=dataclasses.replace(config, name="third"))
    with pytest.raises(ParameterError, match="add every robot with connect_base=False"):
        connect_fpm_navigations(builder=builder, plant=plant, scene_graph=scene_graph,
                                navigations=[first])


def test_a_kinematic_robot_beside_a_free_crate_and_with_an_arm_of_its_own(tmp_path):
    """What the base joint carries is the robot's body, whatever its model
    instance (a bar welded on, sticking out sideways: the capsule grows to
    contain it); a free body no robot owns keeps its default pose while the
    kinematic base moves."""
    from pydrake.geometry import SceneGraph
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import SpatialInertia, UnitInertia

    def build(with_bar: bool):
        builder = DiagramBuilder()
        scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
        plant = MultibodyPlant(0.0)
        plant.RegisterAsSourceForSceneGraph(scene_graph)
        model = tmp_path / "user_base.urdf"
        model.write_text(user_urdf(plus_wheels()))
        (robot,) = Parser(plant).AddModels(str(model))
        plant.AddJoint(PlanarJoint("planar", plant.world_frame(),
                                   plant.GetBodyByName("base_link", robot).body_frame()))
        inertia = SpatialInertia(1.0, np.zeros(3), UnitInertia.SolidBox(0.1, 0.1, 0.1))
        if with_bar:  # in a model instance of its own, welded onto the chassis
            tool = plant.AddModelInstance("tool")
            bar = plant.AddRigidBody("bar", tool, inertia)
            plant.RegisterCollisionGeometry(bar, RigidTransform(), Box(0.1, 0.4, 0.1), "bar",
                                            CoulombFriction(0.5, 0.5))
            plant.WeldFrames(plant.GetBodyByName("base_link", robot).body_frame(),
                             bar.body_frame(), RigidTransform([0.0, 0.75, 0.1]))
        crate = plant.AddRigidBody("crate", plant.AddModelInstance("crate"), inertia)
        plant.RegisterCollisionGeometry(crate, RigidTransform(), Box(0.3, 0.3, 0.3), "crate",
                                        CoulombFriction(0.5, 0.5))
        plant.SetDefaultFloatingBaseBodyPose(crate, RigidTransform([0.0, 3.0, 0.15]))
        plant.Finalize()
        navigation = add_fpm_navigation(
            builder=builder, plant=plant, scene_graph=scene_graph, model_instance=robot,
            config=FpmNavigationConfig(goal=GoalSpec(x=1.0), base="kinematic"))
        return builder, plant, scene_graph, crate, navigation

    *_, bare = build(with_bar=False)
    builder, plant, scene_graph, crate, armed = build(with_bar=True)
    assert armed.robot.footprint[:, 1].max() >= 0.75 + 0.2 - 1e-9
    assert bare.robot.capsule.reach < 0.8 <= 0.95 - 1e-6 <= armed.robot.capsule.reach
    builder.ExportOutput(armed.ports.state, "state")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(1.0)
    context = simulator.get_context()
    assert diagram.GetOutputPort("state").Eval(context)[0] > 0.05  # the base moved
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(context))
    crate_frame = plant.GetBodyFrameIdOrThrow(crate.index())
    assert np.allclose(query.GetPoseInWorld(crate_frame).translation(), [0.0, 3.0, 0.15])
