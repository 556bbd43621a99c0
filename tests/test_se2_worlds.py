"""SE(2) worlds: the body's exact clearance, the lattice check, the six
families (BARN-like ones among them) and their witnesses, their parameters'
bounds, mirrored twins, the suites and the OMPL reference script."""

import csv
import importlib.util
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from pydrake.common.yaml import yaml_dump_typed

from fpm_drake.batch import Suite, SuiteEntry, expand_suite, load_suite, suite_size
from fpm_drake.batch.execution import _row
from fpm_drake.fpm.parameters import ControllerParams
from fpm_drake.fpm.planar_scene import PlanarScene, convex_overlap, range_scan, robot_to_world
from fpm_drake.fpm.validation import ParameterError
from fpm_drake.generators import (
    FAMILIES,
    MIRROR_SUFFIX,
    SE2_BOUNDS,
    SE2_BUILDERS,
    WITNESS_SLACK,
    corridor_sides,
    generate,
    generate_with_witness,
    mirrored,
    mirrored_poses,
    walls_around,
)
from fpm_drake.robot_model import model_footprint
from fpm_drake.scenario import ScenarioError, WorldSpec
from fpm_drake.se2_feasibility import (
    BODY_HALF_EXTENTS,
    SAFETY_DISTANCE,
    body_clearance,
    lattice_feasible,
    path_clearance,
)

pytestmark = pytest.mark.fast

SE2_PARAMS = {
    "bend": [{"width": 1.1}, {"width": 1.4, "angle": 3 * math.pi / 4, "shape": "Z"}],
    "door_then_turn": [{"door_width": 1.1, "corridor_width": 1.1},
                       {"door_width": 1.4, "corridor_width": 1.6}],
    "half_turn_goal": [{"kind": "dead_end"}, {"kind": "L", "width": 1.1}, {"kind": "pocket"}],
    "furniture": [{"count": 30}, {"count": 80}],
    "multi_door_room": [{"doors": 2}, {"doors": 4, "clutter": 20}],
    "barn": [{"fill": 0.2}, {"fill": 0.35, "smoothing": 4}],
}
COARSE = {"resolution": 0.05, "headings": 96}
"""A lattice fine enough for passages with 0.025 m of slack (the tests')."""
CASES = [(family, params) for family, options in SE2_PARAMS.items() for params in options]


def _rectangle(pose, hx, hy):
    return robot_to_world(np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]]), pose)


def _boundary(polygon, n=200):
    return np.vstack([a + np.linspace(0, 1, n)[:, None] * (b - a)
                      for a, b in zip(polygon, np.roll(polygon, -1, axis=0))])


def test_the_body_is_the_shipped_chassis_and_d_s_the_controllers():
    footprint = model_footprint("none")
    assert np.max(np.abs(footprint[:, 0])) == pytest.approx(BODY_HALF_EXTENTS[0])
    assert np.max(np.abs(footprint[:, 1])) == pytest.approx(BODY_HALF_EXTENTS[1])
    assert SAFETY_DISTANCE == ControllerParams().translational.safety_distance


def test_body_clearance_in_closed_form():
    column = PlanarScene(circles=[[1.0, 0.0, 0.3]])
    assert body_clearance(column, (0.0, 0.0, 0.0)) == pytest.approx(0.5)  # 1 - 0.2 - 0.3
    assert body_clearance(column, (0.0, 0.0, math.pi / 2)) == pytest.approx(0.2)  # long side
    box = PlanarScene(boxes=[[2.0, 0.0, 0.0, 0.5, 0.5]])
    assert body_clearance(box, (0.0, 0.0, 0.0)) == pytest.approx(1.3)
    # A thin box across the body: overlapping, though no corner of either
    # lies inside the other (only the separating axes see it).
    cross = PlanarScene(boxes=[[0.0, 0.0, 0.0, 1.0, 0.05]])
    assert body_clearance(cross, (0.0, 0.0, 0.0)) < 0.0


def test_body_clearance_matches_brute_force():
    rng = np.random.default_rng(7)
    for _ in range(25):
        pose = rng.uniform([-1, -1, -3], [1, 1, 3])
        box = np.array([*rng.uniform(-1.6, 1.6, 2), rng.uniform(-3, 3), *rng.uniform(0.05, 0.8,
                                                                                      2)])
        body, other = _rectangle(pose, *BODY_HALF_EXTENTS), _rectangle(box[:3], *box[3:])
        exact = body_clearance(PlanarScene(boxes=[box]), pose)
        if convex_overlap(body, other):
            assert exact <= 0.0
        else:
            a, b = _boundary(body), _boundary(other)
            brute = np.min(np.hypot(*(a[:, None, :] - b[None]).transpose(2, 0, 1)))
            assert exact == pytest.approx(brute, abs=6e-3)
    for _ in range(25):
        pose = rng.uniform([-1, -1, -3], [1, 1, 3])
        circle = np.array([*rng.uniform(-1.6, 1.6, 2), rng.uniform(0.05, 0.5)])
        points = _boundary(_rectangle(pose, *BODY_HALF_EXTENTS))
        brute = np.min(np.hypot(*(points - circle[:2]).T)) - circle[2]
        exact = body_clearance(PlanarScene(circles=[circle]), pose)
        inside = np.all(np.abs(robot_to_world(circle[None, :2] - pose[:2], (0, 0, -pose[2]))[0])
                        <= BODY_HALF_EXTENTS)
        if brute > 0.0 and not inside:
            assert exact == pytest.approx(brute, abs=6e-3)
        else:
            assert exact <= 0.0


def test_path_clearance_certifies_a_path_and_catches_a_collision():
    scene = PlanarScene(circles=[[2.0, 1.0, 0.3]])
    passing = path_clearance(scene, [(0.0, 0.0, 0.0), (4.0, 0.0, 0.0)])
    # Heading 0: the body's half-width 0.5 along y, so 1 - 0.5 - 0.3 at x = 2.
    assert passing.least_sample == pytest.approx(0.2, abs=1e-6)
    assert passing.least_sample - 0.005 - 1e-9 <= passing.certified <= passing.least_sample
    through = path_clearance(scene, [(0.0, 1.0, 0.0), (4.0, 1.0, 0.0)])
    assert through.certified < 0.0
    # A turn in place sweeps the corners: at π/4 the column is nearer.
    turning = path_clearance(PlanarScene(circles=[[0.9, 0.0, 0.3]]),
                             [(0.0, 0.0, 0.0), (0.0, 0.0, math.pi / 2)])
    assert turning.least_sample < 0.9 - 0.3 - math.hypot(*BODY_HALF_EXTENTS) + 0.01


@pytest.mark.parametrize("door, feasible", [(1.2, True), (0.95, False)])
def test_lattice_finds_the_door_only_where_the_body_fits(door, feasible):
    from fpm_drake.generators import _wall_with_doors

    walls = walls_around(np.array([(-2.5, -1.5), (2.5, -1.5), (2.5, 1.5), (-2.5, 1.5)]))
    walls += _wall_with_doors((0.0, -1.5), (0.0, 1.5), [(1.5, door)], 0.1, "divider")
    scene = WorldSpec(walls=walls).planar_scene(0.0)
    result = lattice_feasible(scene, (-1.5, 0.0, 0.0), (1.5, 0.0, 0.0), **COARSE)
    # 0.95 m < 0.4 m + 2 d_s: no way exists, so the sound check must say so too.
    assert result.feasible is feasible


def test_lattice_needs_a_wider_spot_for_a_half_turn():
    # A closed straight corridor 1.2 m wide: the body fits only sideways, and
    # facing the other way needs a half turn, which only a wider spot allows.
    start, goal = (1.2, 0.0, math.pi / 2), (4.0, 0.0, -math.pi / 2)
    right, left = corridor_sides(np.array([[0.0, 0.0], [5.0, 0.0]]), 1.2)
    narrow = WorldSpec(walls=walls_around(np.array(right + left))).planar_scene(0.0)
    assert not lattice_feasible(narrow, start, goal, **COARSE).feasible
    same_way = lattice_feasible(narrow, start, (4.0, 0.0, math.pi / 2), **COARSE)
    assert same_way.feasible
    # The same corridor bent once, with its turning room: the half turn fits there.
    right, left = corridor_sides(np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 3.0]]), 1.2,
                                 {1: (0.5, 1.8)})
    roomy = WorldSpec(walls=walls_around(np.array(right + left))).planar_scene(0.0)
    assert lattice_feasible(roomy, start, goal, **COARSE).feasible


def test_walls_around_close_the_outline():
    right, left = corridor_sides(np.array([[0.0, 0.0], [4.0, 0.0], [4.0 + 3.0, 3.0]]), 1.2,
                                 {1: (0.4, 1.7)})
    scene = WorldSpec(walls=walls_around(np.array(right + left))).planar_scene(0.0)
    directions = np.linspace(-math.pi, math.pi, 3600, endpoint=False)
    for point in ((1.0, 0.0), (4.0, 0.0), (5.5, 1.5)):
        scan = range_scan(scene, (*point, 0.0), directions, 30.0)
        assert np.all(scan.ranges < 10.0), point  # every beam hits a wall: no gap


@pytest.mark.parametrize("family, params", CASES)
def test_witness_joins_start_and_goal_keeping_the_safety_distance(family, params):
    for seed in range(3):
        scenario, witness = generate_with_witness(family, seed=seed, **params)
        start, goal = scenario.robot.start.as_array(), scenario.goal.as_array()
        for pose, end in ((start, witness[0]), (goal, witness[-1])):
            assert end[:2] == pytest.approx(pose[:2], abs=1e-9)
            assert math.remainder(end[2] - pose[2], 2 * math.pi) == pytest.approx(0.0,
                                                                                  abs=1e-9)
        scene = scenario.world.planar_scene(0.0)
        assert path_clearance(scene, witness).certified >= SAFETY_DISTANCE + WITNESS_SLACK
        # No obstacle overlaps the body (with d_s) at the start or the goal.
        assert body_clearance(scene, np.array([start, goal])).min() >= SAFETY_DISTANCE


@pytest.mark.parametrize("family", sorted(SE2_BUILDERS))
def test_families_are_deterministic_and_vary_with_the_seed(family):
    params = SE2_PARAMS[family][0]
    a = yaml_dump_typed(generate(family, seed=5, **params))
    assert yaml_dump_typed(generate(family, seed=5, **params)) == a
    assert yaml_dump_typed(generate(family, seed=6, **params)) != a


def test_lattice_confirms_a_half_turn_world_and_its_wider_spot():
    # Started inside the dead end facing away from the goal's heading: the
    # way out to the room, a half turn there, back in — found independently.
    scenario = next(s for s in (generate("half_turn_goal", kind="dead_end", seed=seed)
                                for seed in range(10)) if "starting inside" in s.description)
    scene = scenario.world.planar_scene(0.0)
    start, goal = scenario.robot.start.as_array(), scenario.goal.as_array()
    assert lattice_feasible(scene, start, goal, **COARSE).feasible
    # Shut the corridor's mouth (a block in the room before it): no half turn.
    mouth_x, mouth_y = -0.2, 0.0
    c, s = math.cos(_orientation(scenario)), math.sin(_orientation(scenario))
    block = [mouth_x * c - mouth_y * s, mouth_x * s + mouth_y * c, _orientation(scenario), 0.1,
             1.0]
    shut = PlanarScene.concatenate([scene, PlanarScene(boxes=[block])])
    assert body_clearance(shut, np.array([start, goal])).min() >= SAFETY_DISTANCE
    assert not lattice_feasible(shut, start, goal, **COARSE).feasible


def _orientation(scenario) -> float:
    """The turn of a half_turn_goal world's canonical frame: its corridor's axis
    (start and goal lie on it, the corridor leaving the room at the origin)."""
    start, goal = scenario.robot.start.as_array(), scenario.goal.as_array()
    return math.atan2(goal[1] - start[1], goal[0] - start[0])


@pytest.mark.parametrize("family", sorted(SE2_BUILDERS))
def test_the_mirror_option_is_the_exact_mirror_obstacle_by_obstacle(family):
    params = SE2_PARAMS[family][-1]
    scenario, witness = generate_with_witness(family, seed=1, **params)
    twin, twin_witness = generate_with_witness(family, seed=1, mirror=True, **params)
    assert twin.name == scenario.name + MIRROR_SUFFIX
    assert yaml_dump_typed(twin) == yaml_dump_typed(mirrored(scenario))
    assert yaml_dump_typed(mirrored(twin)) == yaml_dump_typed(scenario)
    assert twin_witness == pytest.approx(mirrored_poses(witness))
    scene, mirror = scenario.world.planar_scene(0.0), twin.world.planar_scene(0.0)
    flip = np.array([1.0, -1.0, 1.0])
    assert mirror.circles == pytest.approx(scene.circles * flip)
    boxes = scene.boxes * np.array([1.0, -1.0, -1.0, 1.0, 1.0])
    assert mirror.boxes[:, [0, 1, 3, 4]] == pytest.approx(boxes[:, [0, 1, 3, 4]])
    # Yaws negated (a rectangle's yaw counts modulo a half turn).
    for trig in (np.sin, np.cos):
        assert trig(2 * mirror.boxes[:, 2]) == pytest.approx(trig(2 * boxes[:, 2]), abs=1e-12)
    for pose, twin_pose in ((scenario.robot.start, twin.robot.start), (scenario.goal, twin.goal)):
        assert (twin_pose.x, twin_pose.y) == pytest.approx((pose.x, -pose.y))
        assert math.remainder(twin_pose.theta + pose.theta, 2 * math.pi) == pytest.approx(
            0.0, abs=1e-12)
    # The body is symmetric: the mirrored witness keeps the same clearances.
    assert body_clearance(mirror, twin_witness) == pytest.approx(
        body_clearance(scene, witness), abs=1e-9)


def test_mirrored_swaps_an_arm_and_mirrors_moving_obstacles_and_other_robots():
    import dataclasses

    base = generate("junction", seed=2)
    base = dataclasses.replace(base, robot=dataclasses.replace(base.robot, arm="left"))
    moving = generate("moving_crossing", count=2, seed=3)
    twin = mirrored(base)
    assert twin.robot.arm == "right"
    assert twin.other_robots[0].start.y == pytest.approx(-base.other_robots[0].start.y)
    assert twin.other_robots[0].goal.theta == pytest.approx(
        math.remainder(-base.other_robots[0].goal.theta, 2 * math.pi))
    mover, mover_twin = moving.world.moving_cylinders[0], mirrored(moving).world.moving_cylinders[0]
    assert mover_twin.velocity == pytest.approx([mover.velocity[0], -mover.velocity[1]])
    assert mover_twin.position(3.0) == pytest.approx(mover.position(3.0) * [1.0, -1.0])


def test_suite_mirror_twins_add_the_mirrored_worlds(tmp_path):
    suite = Suite(name="twins", methods=["capsule"], entries=[SuiteEntry(
        family="doorway", params={"width": 1.2, "offset": 1.5}, seeds=[0, 1],
        mirror_twins=True)])
    tasks = expand_suite(suite, tmp_path)
    assert [t.mirrored for t in tasks] == [False, True, False, True]
    original, twin = tasks[0], tasks[1]
    assert yaml_dump_typed(mirrored(original.scenario())) == twin.scenario_yaml
    # The twin's door is at y = -1.5: a crossing there passed through it.
    crossing = {"x": [-1.0, 1.0], "y": [-1.5, -1.5]}
    assert _row(twin, {}, crossing)["passed_gap"] is True
    assert _row(original, {}, crossing)["passed_gap"] is False
    assert suite_size(suite) == len(tasks)


BAD_PARAMETERS = [
    ("bend", {"width": 0.9}, "bend.width", ">= 1.02 and <= 3"),
    ("bend", {"angle": 3.0}, "bend.angle", ">= 1.0472 and <= 2.61799"),
    ("bend", {"shape": "U"}, "bend.shape", "'L', 'Z'"),
    ("door_then_turn", {"corridor_width": 1.0}, "door_then_turn.corridor_width",
     ">= 1.02 and <= 3"),
    ("half_turn_goal", {"kind": "loop"}, "half_turn_goal.kind", "'dead_end', 'L', 'pocket'"),
    ("half_turn_goal", {"width": 1.7}, "half_turn_goal.width", ">= 1.02 and <= 1.6"),
    ("furniture", {"count": 2.5}, "furniture.count", "integer >= 0 and <= 200"),
    ("furniture", {"length": math.nan}, "furniture.length", ">= 6 and <= 40"),
    ("multi_door_room", {"doors": 1}, "multi_door_room.doors", "integer >= 2 and <= 8"),
    ("multi_door_room", {"door_min": 1.3, "door_max": 1.2}, "multi_door_room.door_min",
     ">= 1.02 and <= 1.2"),
    ("furniture", {"mirror": "yes"}, "furniture.mirror", "true or false"),
    ("barn", {"fill": 0.5}, "barn.fill", ">= 0.1 and <= 0.4"),
    ("barn", {"smoothing": 7}, "barn.smoothing", "integer >= 0 and <= 6"),
]


@pytest.mark.parametrize("family, params, key, allowed", BAD_PARAMETERS)
def test_bad_parameters_are_refused_in_one_line_naming_key_and_range(family, params, key,
                                                                     allowed):
    with pytest.raises(ParameterError) as error:
        generate(family, **params)
    message = str(error.value)
    assert "\n" not in message
    assert message.startswith(f"{key} must be") and allowed in message
    assert f"got {params[key.split('.')[1]]!r}" in message


def test_every_bounded_parameter_is_a_family_parameter():
    import inspect

    for family, bounds in SE2_BOUNDS.items():
        assert set(bounds) <= set(inspect.signature(FAMILIES[family]).parameters), family


def test_a_suite_with_a_bad_parameter_fails_in_one_line():
    suite = Suite(name="bad", methods=["capsule"], entries=[SuiteEntry(
        family="bend", params={"width": 1.0})])
    with pytest.raises(ScenarioError) as error:
        expand_suite(suite, "unused")
    assert "\n" not in str(error.value) and "bend.width must be >= 1.02" in str(error.value)


@pytest.mark.parametrize("name, families, first_seed", [
    ("se2", set(SE2_BUILDERS) - {"barn"}, 1000),
    ("se2_fresh", set(SE2_BUILDERS) - {"barn"}, 2000),
    ("barn", {"barn"}, 3000),
])
def test_the_se2_suites_are_small_over_their_families_with_fresh_seeds(name, families,
                                                                       first_seed):
    suite = load_suite(name)
    assert {e.family for e in suite.entries} == families
    assert 20 <= suite_size(suite) <= 60
    # Every family also runs mirrored twins.
    assert {e.family for e in suite.entries if e.mirror_twins} == families
    # Fresh seeds: none of the suite's seeds is one these tests build, and no
    # two suites share one.
    seeds = [seed for e in suite.entries for seed in e.seeds]
    assert first_seed <= min(seeds) and max(seeds) < first_seed + 1000


def test_barn_automaton_follows_barns_rule():
    from fpm_drake.generators import _cellular_automaton

    rng = np.random.default_rng(0)
    # No smoothing: the random fill at its share.
    assert _cellular_automaton(rng, (200, 200), 0.25, 0).mean() == pytest.approx(0.25, abs=0.01)

    class Fixed:
        """A generator whose random() returns a fixed grid (filled where 0)."""

        def __init__(self, grid):
            self.grid = grid

        def random(self, shape):
            return np.where(self.grid, 0.0, 1.0)

    grid = np.zeros((7, 7), dtype=bool)
    grid[1, 1] = True                     # a lone cell: emptied (≤ 1 neighbour)
    grid[4:7, 4:7] = True                 # a 3 × 3 block, its centre removed
    grid[5, 5] = False
    grid[4, 1] = grid[4, 2] = True        # a pair: each has 1 neighbour, emptied
    once = _cellular_automaton(Fixed(grid), grid.shape, 0.5, 1)
    assert not once[1, 1] and not once[4, 1] and not once[4, 2]
    assert once[5, 5]                     # 8 filled neighbours: filled
    assert once[4:7, 4:7].all()           # block cells keep ≥ 2 neighbours
    # The world: cells become boxes, more with more fill; none on the way.
    sparse, _ = generate_with_witness("barn", fill=0.1, seed=4)
    dense, witness = generate_with_witness("barn", fill=0.4, seed=4)
    assert 0 < len(sparse.world.boxes) < len(dense.world.boxes)
    cells = dense.world.planar_scene(0.0).boxes
    cells = cells[np.isclose(cells[:, 4], 0.15)]  # the cells' runs, not the walls
    assert len(cells) and np.allclose(cells[:, 2], 0.0)
    assert np.allclose(np.remainder(cells[:, 1], 0.3), 0.15)


def _reference_module():
    path = Path(__file__).resolve().parent.parent / "benchmarks" / "se2_reference.py"
    spec = importlib.util.spec_from_file_location("se2_reference", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_ompl_reference_finds_a_certified_way_through_a_door():
    pytest.importorskip("ompl", reason="OMPL is the benchmark's optional extra: "
                                       "pip install -e '.[bench]'")
    from fpm_drake.generators import _wall_with_doors

    walls = walls_around(np.array([(-2.5, -1.5), (2.5, -1.5), (2.5, 1.5), (-2.5, 1.5)]))
    walls += _wall_with_doors((0.0, -1.5), (0.0, 1.5), [(1.5, 1.3)], 0.1, "divider")
    scene = WorldSpec(walls=walls).planar_scene(0.0)
    module = _reference_module()
    poses = module.plan(scene, (-1.5, 0.0, 0.0), (1.5, 0.0, 0.0), SAFETY_DISTANCE,
                        time_limit=20.0, improve_time=1.0)
    assert poses is not None
    assert module.xy_length(poses) >= 3.0 - 1e-9
    assert path_clearance(scene, poses, shortest_turn=True).certified >= SAFETY_DISTANCE


def test_reference_without_ompl_says_so_in_one_line_and_exits_2(tmp_path, monkeypatch,
                                                                 capsys):
    worlds = tmp_path / "worlds.json"
    worlds.write_text("[]")
    monkeypatch.setitem(sys.modules, "ompl", None)  # import ompl fails
    with pytest.raises(SystemExit) as stop:
        _reference_module().main(["bounds", str(worlds), "--out", str(tmp_path / "b.csv")])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "OMPL" in err and "pip install" in err
    assert not (tmp_path / "b.csv").exists()


def test_reference_compare_joins_runs_to_bounds_by_world(tmp_path):
    module = _reference_module()
    world = {"world_id": "w_s1", "circles": [[2.0, 0.0, 0.3]], "boxes": []}
    (tmp_path / "worlds.json").write_text(json.dumps([world]))
    runs = tmp_path / "batch"
    for run_id, y in (("w_s1__capsule", 0.0), ("w_s1_mirror__capsule", 0.0)):
        (runs / "runs" / run_id).mkdir(parents=True)
        np.savez(runs / "runs" / run_id / "trajectory.npz", x=np.array([0.0, 1.0]),
                 y=np.array([y, y]), theta=np.zeros(2))
    columns = ["run_id", "family", "success", "outcome", "time_to_goal_s", "min_clearance_m"]
    with open(runs / "results.csv", "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        writer.writerow(["w_s1__capsule", "bend", "True", "success", "30.0", "0.25"])
        writer.writerow(["w_s1_mirror__capsule", "bend", "True", "success", "33.0", "0.24"])
    module.write_csv(tmp_path / "bounds.csv", [
        {"world_id": "w_s1", "bound_time_s": 20.0, "reference_source": "witness"},
        {"world_id": "w_s1_mirror", "bound_time_s": 20.0, "reference_source": "witness"}],
        module.BOUND_COLUMNS)
    rows = module.joined_rows(runs / "results.csv", tmp_path / "bounds.csv",
                              tmp_path / "worlds.json")
    assert [r["time_over_bound"] for r in rows] == pytest.approx([1.5, 1.65])
    # The body at (1, 0), heading 0: its front face at x = 1.2, the column's at 1.7.
    assert rows[0]["true_clearance_m"] == pytest.approx(0.5)
    table = module.summary_markdown(rows)
    assert "| bend | 2/2 | 1.57 | 1.65 | 0.500 | 0.240 |" in table
    assert "| w_s1 | success | 30.0 | success | 33.0 | +10 % |" in table
