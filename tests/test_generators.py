"""Scenario generators: deterministic per seed, start and goal kept free."""

import math

import numpy as np
import pytest
from pydrake.common.yaml import yaml_dump_typed

from fpm_drake.generators import FAMILIES, KEEP_FREE_RADIUS, generate
from fpm_drake.scenario import ScenarioError

pytestmark = pytest.mark.fast

PARAMS = {
    "gap": {"width": 1.2, "kind": "walls", "approach_angle": 0.4},
    "four_column_gap": {"spacing": 1.5},
    "corridor": {"width": 3.0},
    "junction": {"width": 1.8, "angle": 1.0},
    "random_clutter": {"density": 0.15},
    "moving_crossing": {"count": 4, "speed": 0.4},
    "mixed_world": {"density": 0.08},
    "doorway": {"width": 1.2, "offset": 1.5, "approach_angle": 0.5},
    "office_floor": {"rooms_x": 3, "rooms_y": 2},
    "dense_clutter": {"density": 0.2},
    "bend": {"width": 1.2, "shape": "Z"},
    "door_then_turn": {"door_width": 1.2, "corridor_width": 1.3},
    "half_turn_goal": {"kind": "L", "width": 1.2},
    "furniture": {"count": 30},
    "multi_door_room": {"doors": 3},
    "barn": {"fill": 0.3},
}


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_deterministic_per_seed(family):
    # Compared as the YAML Drake writes (its MultibodyPlantConfig has no ==).
    a = yaml_dump_typed(generate(family, seed=3, **PARAMS[family]))
    b = yaml_dump_typed(generate(family, seed=3, **PARAMS[family]))
    assert a == b
    assert yaml_dump_typed(generate(family, seed=4, **PARAMS[family])) != a


def _clearance(scene, point):
    d = [math.hypot(cx - point[0], cy - point[1]) - r for cx, cy, r in scene.circles]
    for bx, by, yaw, hx, hy in scene.boxes:
        c, s = math.cos(yaw), math.sin(yaw)
        lx = c * (point[0] - bx) + s * (point[1] - by)
        ly = -s * (point[0] - bx) + c * (point[1] - by)
        d.append(math.hypot(max(abs(lx) - hx, 0), max(abs(ly) - hy, 0)))
    return min(d) if d else math.inf


@pytest.mark.parametrize("family", sorted(FAMILIES))
@pytest.mark.parametrize("seed", range(5))
def test_start_and_goal_are_free(family, seed):
    scenario = generate(family, seed=seed, **PARAMS[family])
    start, goal = scenario.robot.start.as_array(), scenario.goal.as_array()
    scene = scenario.world.planar_scene(0.0)
    # The robot's half-width is 0.5 m: nothing may overlap it at the start or goal.
    assert _clearance(scene, start) > 0.5
    assert _clearance(scene, goal) > 0.5


def test_random_clutter_density_and_keep_free_radius():
    scenario = generate("random_clutter", density=0.2, seed=1)
    count = len(scenario.world.cylinders) + len(scenario.world.boxes)
    assert count == round(0.2 * 10 * 6)
    for c in scenario.world.cylinders:
        assert math.hypot(c.x, c.y) > KEEP_FREE_RADIUS
        assert math.hypot(c.x - 10.0, c.y) > KEEP_FREE_RADIUS


def test_gap_width_is_the_clear_width():
    columns = generate("gap", width=1.1, kind="columns")
    (a, b) = columns.world.cylinders
    assert math.hypot(a.x - b.x, a.y - b.y) - a.radius - b.radius == pytest.approx(1.1)
    walls = generate("gap", width=0.9, kind="walls").world.walls
    assert walls[0].start[1] - walls[1].start[1] == pytest.approx(0.9)


def test_moving_obstacles_never_exceed_v_max():
    scenario = generate("moving_crossing", count=5, speed=0.5, seed=2)
    for mover in scenario.world.moving_cylinders:
        assert np.hypot(*mover.velocity) <= scenario.controller.translational.v_max + 1e-12
    with pytest.raises(ValueError, match="speed must be > 0 and <= 0.5"):
        generate("moving_crossing", speed=0.8)


def test_corridor_has_an_oncoming_fpm_robot():
    scenario = generate("corridor", width=3.0)
    (other,) = scenario.other_robots
    assert other.start.theta == pytest.approx(math.pi)
    assert scenario.robot_names() == ["robot", "oncoming"]


@pytest.mark.parametrize("angle", [math.pi / 2, math.pi / 4, 2.5])
def test_junction_side_corridor_has_the_width_and_the_other_robot_comes_out_of_it(angle):
    width = 1.8
    scenario = generate("junction", width=width, angle=angle, seed=2)
    walls = {w.name: (np.array(w.start), np.array(w.end)) for w in scenario.world.walls}
    (left_a, left_b), (right_a, right_b) = walls["side_left"], walls["side_right"]
    along = (left_b - left_a) / np.linalg.norm(left_b - left_a)
    assert math.atan2(along[1], along[0]) == pytest.approx(angle)
    side = right_b - right_a
    assert abs(side[0] * along[1] - side[1] * along[0]) < 1e-9  # parallel
    offset = right_a - left_a
    # Centre lines one wall thickness (0.1 m) further apart than the clear width.
    assert abs(offset[0] * along[1] - offset[1] * along[0]) == pytest.approx(width + 0.1)
    # Both side walls start on the main corridor's left wall, where it is open.
    top = scenario.world.walls[1].start[1]
    assert left_a[1] == pytest.approx(top) and right_a[1] == pytest.approx(top)
    assert walls["main_left_start"][1][0] <= min(left_a[0], right_a[0])
    assert walls["main_left_end"][0][0] >= max(left_a[0], right_a[0])
    (other,) = scenario.other_robots
    p = np.array([other.start.x, other.start.y]) - left_a
    # On the side corridor's axis, facing down it, between both walls' ends.
    assert p[0] * along[1] - p[1] * along[0] == pytest.approx(0.5 * (width + 0.1))
    assert other.start.theta == pytest.approx(math.atan2(-along[1], -along[0]))
    for a, b in ((left_a, left_b), (right_a, right_b)):
        start = np.array([other.start.x, other.start.y])
        assert 0.0 < (start - a) @ along < (b - a) @ along
    np.testing.assert_allclose(left_b - right_b, left_a - right_a - (
        (left_a - right_a) @ along) * along)  # the far ends level across
    assert (other.goal.x, other.goal.y) == (scenario.robot.start.x, scenario.robot.start.y)


def test_a_junction_whose_opening_leaves_the_main_corridor_is_refused():
    with pytest.raises(ScenarioError, match="junction: .*length"):
        generate("junction", width=2.5, angle=math.pi / 6, length=4.4)


def test_unknown_parameters_are_named():
    with pytest.raises(ScenarioError, match="unknown parameter.*widht"):
        generate("gap", widht=1.0)
    with pytest.raises(ValueError, match="family must be one of"):
        generate("maze")


def test_dense_clutter_leaves_a_way_for_the_turned_capsule_and_none_for_the_circle():
    from fpm_drake.fpm.parameters import METHOD_I_CIRCLE_RADIUS
    from fpm_drake.fpm.planner import shortest_path
    from fpm_drake.robot_model import robot_capsule

    d_s = 0.3
    for seed in (0, 3):
        scenario = generate("dense_clutter", seed=seed, density=0.25)
        columns = scenario.world.cylinders
        assert len(columns) >= 8 and len(scenario.world.walls) == 4
        for i, a in enumerate(columns):
            for b in columns[i + 1:]:
                gap = math.hypot(a.x - b.x, a.y - b.y) - a.radius - b.radius
                assert gap <= 0.0 or gap >= 1.3  # overlapping columns are one obstacle
            assert abs(a.y) + a.radius <= 3.0 - 1.3  # and as far from the side walls
        scene = scenario.world.planar_scene(0.0)
        start, goal = (0.0, 0.0), (scenario.goal.x, scenario.goal.y)
        narrowest = robot_capsule(scenario.robot).radius + d_s
        assert shortest_path(scene, start, goal, narrowest) is not None
        assert shortest_path(scene, start, goal, METHOD_I_CIRCLE_RADIUS + d_s) is None
    # Without walls the circle goes round the field.
    open_field = generate("dense_clutter", seed=0, density=0.25, walled=False)
    assert not open_field.world.walls


def test_office_floor_rooms_are_joined_and_the_goal_is_in_another_room():
    scenario = generate("office_floor", seed=4, rooms_x=3, rooms_y=2, room_size=4.0)
    start, goal = scenario.robot.start, scenario.goal
    assert (int(start.x // 4), int(start.y // 4)) == (0, 0)
    assert (int(goal.x // 4), int(goal.y // 4)) != (0, 0)
    # Every door is at least door_min wide: the gaps along each inner wall line.
    for line in (4.0, 8.0):
        pieces = sorted((min(w.start[1], w.end[1]), max(w.start[1], w.end[1]))
                        for w in scenario.world.walls
                        if w.start[0] == w.end[0] == line)
        gaps = [b[0] - a[1] for a, b in zip(pieces, pieces[1:]) if b[0] - a[1] > 1e-6]
        assert all(g >= 1.1 - 1e-9 for g in gaps)


def test_doorway_offset_puts_the_door_off_the_straight_way():
    scenario = generate("doorway", width=1.2, offset=2.0, seed=1)
    ends = sorted(y for w in scenario.world.walls for y in (w.start[1], w.end[1]))
    assert ends[1] == pytest.approx(1.4) and ends[2] == pytest.approx(2.6)
