"""The heading plan along the path (fpm_drake.fpm.heading_plan): the capsule
turns *with* its position round a corner that no single heading passes."""

import dataclasses
import math

import numpy as np
import pytest

from fpm_drake.fpm import backend
from fpm_drake.fpm.capsule import Capsule, capsule_signed_distance
from fpm_drake.fpm.directions import wrap_angle
from fpm_drake.fpm.heading_plan import (
    HEADING_TOLERANCE,
    PLAN_LENGTH,
    REJOIN_BINS,
    _feasible_arcs,
    capsule_clearance_on_map,
    heading_bin,
    plan_headings,
    planned_heading,
)
from fpm_drake.fpm.parameters import FpmParams, GuidanceParams
from fpm_drake.fpm.planar_scene import _rectangle, world_to_robot
from fpm_drake.fpm.planner import (
    Polyline,
    clearance_map,
    cost_model_for,
    grid_around,
    plan_path,
    rasterize,
    traversal_cost,
)
from fpm_drake.fpm.rotational import rotational_decision
from fpm_drake.generators import junction

FITTED = Capsule(radius=0.208, left=0.444, right=0.444)
D_S = 0.3


def corner_map(width: float = 1.6, resolution: float = 0.1):
    """The static walls of a T junction of corridors ``width`` wide (the
    side corridor comes down x = 5 into the main one along x), their grid
    and its clearance."""
    world = dataclasses.replace(junction(width=width, angle=math.pi / 2), other_robots=[]).world
    scene = world.planar_scene(0.0, moving=False)
    grid = grid_around([(0.0, -1.0), (10.0, 8.0)], 1.0, resolution, 10**6)
    return scene, grid, clearance_map(rasterize(scene, grid), grid.resolution)


def wall_points(scene, spacing: float = 0.01) -> np.ndarray:
    """Points along the outline of every box of ``scene`` (x, y, yaw, half
    length, half width), ``spacing`` apart."""
    points = []
    for box in scene.boxes:
        corners = _rectangle(box)
        for p, q in zip(corners, np.roll(corners, -1, axis=0)):
            count = max(2, int(math.ceil(np.hypot(*(q - p)) / spacing)) + 1)
            points.append(p + np.linspace(0.0, 1.0, count)[:, None] * (q - p))
    return np.vstack(points)


def walled_scenario(name: str, start: str, goal: str, simulation: str, walls,
                    controller: str = ("{translational: {travel: 0.0}, "
                                       "guidance: {planner: grid}}")):
    """A scenario of 0.1 m thick walls ``(name, (x, y), (x, y))``; ``start``,
    ``goal``, ``simulation`` and ``controller`` are YAML flow mappings. By
    default the guidance is the 2-D plan with its heading plan (what these
    tests are of) and the notches are eq. (6)'s, for a move for ever: these
    corridors test the heading plan and passage alignment, which finite-move
    notches (``translational.travel``) make less needed round a corner."""
    from fpm_drake.scenario import load_scenario

    text = "\n".join(
        [f"name: {name}", f"robot: {{start: {start}}}", f"goal: {goal}",
         f"simulation: {simulation}", f"controller: {controller}", "world:", "  walls:"]
        + [f"  - {{name: {n}, start: [{a[0]}, {a[1]}], end: [{b[0]}, {b[1]}], thickness: 0.1}}"
           for n, a, b in walls])
    return load_scenario(data=text)


def test_the_map_clearance_of_the_capsule_is_its_distance_to_the_walls():
    """Read from the distance transform along the segment P_R P_L, the
    capsule's clearance in a 1.6 m corridor is the exact one to within a
    cell: across the corridor 0.8 − Ca − CL, along it 0.8 − Ca."""
    _, grid, clearance = corner_map()
    points = np.array([[2.0, 0.0], [8.0, 0.0]])
    seen = capsule_clearance_on_map(clearance, grid, points, [0.0, math.pi / 2], FITTED)
    across, along = 0.8 - FITTED.radius - FITTED.left, 0.8 - FITTED.radius
    assert np.all(np.abs(seen[:, 0] - across) <= grid.resolution)
    assert np.all(np.abs(seen[:, 1] - along) <= grid.resolution)


def test_feasible_arcs_are_labelled_round_the_circle():
    """Arcs of consecutive feasible bins get one label each, an arc that
    wraps from the last bin to the first is one arc, and a bin's place along
    its arc counts from the arc's first bin."""
    mask = np.array([[True, True, False, True, False, True],
                     [True] * 6])
    run, position, full = _feasible_arcs(mask)
    assert list(full) == [False, True]
    assert run[0, 0] == run[0, 1] == run[0, 5]  # 5, 0, 1 wrap round
    assert run[0, 3] != run[0, 0] and run[0, 3] >= 0
    assert run[0, 2] == run[0, 4] == -1
    assert position[0, 0] - position[0, 5] == 1 and position[0, 1] - position[0, 0] == 1


def test_the_plan_turns_the_capsule_round_a_corner_no_heading_passes():
    """A 1.6 m T corner: no one heading keeps d_s along the whole path, but
    following the plan's policy from a heading with the long axis along the
    side corridor keeps it at every path point — checked against the walls
    themselves, not the map — and leaves the long axis along the main
    corridor."""
    scene, grid, clearance = corner_map()
    model = cost_model_for(FITTED, D_S, GuidanceParams())
    path = plan_path(traversal_cost(clearance, model), grid, (5.0, 4.0), (1.0, 0.0))
    assert path is not None
    line = Polyline.of(path.points)
    plan = plan_headings(line, clearance, grid, FITTED, D_S)
    walls = wall_points(scene, spacing=0.02)

    def exact_clearance(point, theta):
        return float(capsule_signed_distance(
            FITTED, world_to_robot(walls, (point[0], point[1], theta))).min())

    # A turn is needed: every heading, held all along, comes within d_s.
    points, _ = line.at(np.arange(0.0, line.total_length, plan.step))
    assert all(min(exact_clearance(p, h) for p in points) < D_S for h in plan.headings)
    theta, s, turned = 0.0, 0.0, []  # the long axis along the side corridor
    worst = math.inf
    while s < line.total_length - 0.5:
        advice = planned_heading(plan, s, theta, 1.5)
        if advice is not None:
            assert advice.admissible[heading_bin(theta)]  # it can go on from here
            theta = advice.heading
        point, _ = line.at(np.array([s]))
        worst = min(worst, exact_clearance(point[0], theta))
        turned.append(theta)
        s += plan.step
    slack = 0.5 * math.sqrt(2.0) * grid.resolution
    assert worst >= D_S - slack
    # The long axis (the robot's y axis) along the main corridor at the end.
    assert abs(math.cos(turned[-1])) < math.cos(math.radians(60.0))
    # It turned more than 60° on the way.
    assert np.ptp(np.unwrap(turned)) > math.radians(60.0)


def test_a_heading_off_the_plan_is_turned_back_onto_it_when_near():
    """Round the T corner, from every heading that keeps d_s nowhere near the
    plan's (as at a replan made from inside a corner): the advice is the
    nearest heading that can go on, up to REJOIN_BINS off; further off, none."""
    _, grid, clearance = corner_map()
    model = cost_model_for(FITTED, D_S, GuidanceParams())
    path = plan_path(traversal_cost(clearance, model), grid, (5.0, 4.0), (1.0, 0.0))
    plan = plan_headings(Polyline.of(path.points), clearance, grid, FITTED, D_S)
    m = len(plan.headings)
    rejoined = dropped = 0
    for i in range(len(plan.feasible) - 1):
        finite = np.flatnonzero(np.isfinite(plan.cost_to_go[i]))
        if plan.full[i] or len(finite) == 0:
            continue
        for b in range(m):
            off = np.abs((finite - b + m // 2) % m - m // 2)
            if off.min() <= HEADING_TOLERANCE:
                continue
            advice = planned_heading(plan, i * plan.step, plan.headings[b], 1.5)
            if off.min() > REJOIN_BINS:
                assert advice is None
                dropped += 1
                continue
            assert advice is not None
            j = heading_bin(advice.heading)
            assert np.isfinite(plan.cost_to_go[i, j]) and advice.admissible[j]
            assert abs((j - b + m // 2) % m - m // 2) == off.min()
            rejoined += 1
    assert rejoined > 50 and dropped > 0


def test_a_wide_robot_turns_a_1_4_m_corridors_corner_after_a_replan_inside_it(monkeypatch):
    """A corridor 1.4 m clear (the turned capsule needs 1.016 m) with a 90°
    corner, plant mode: a replan from inside the corner left the capsule at a
    heading the new plan admits nowhere near, and with no advice the usual
    rotational FPM swung it broadside into the corner (held there at 5 cm).
    Turned back onto the plan it goes round."""
    import fpm_drake.fpm.heading_plan as heading_plan
    from fpm_drake.simulation import simulate

    walls = [("l1", (3.25, 0.0), (3.25, 5.75)), ("r1", (4.75, 0.0), (4.75, 4.25)),
             ("l2", (3.25, 5.75), (10.5, 5.75)), ("r2", (4.75, 4.25), (10.5, 4.25)),
             ("cap0", (3.25, 0.0), (4.75, 0.0)), ("cap1", (10.5, 5.75), (10.5, 4.25))]
    scenario = walled_scenario("corridor_corner_1_4", "{x: 4.0, y: 3.0, theta: 3.14159}",
                               "{x: 9.5, y: 5.0, theta: 1.5708}",
                               "{duration: 40.0, mode: plant}", walls)
    summary = simulate(scenario, log_pmfs=False).summary
    assert summary["outcome"] == "reached_goal" and summary["contacts"] == 0
    # No advice once off the plan (the old rule): it does not get round.
    monkeypatch.setattr(heading_plan, "REJOIN_BINS", HEADING_TOLERANCE)
    assert simulate(scenario, log_pmfs=False).summary["outcome"] != "reached_goal"


def test_no_planned_heading_where_the_map_leaves_the_heading_free():
    _, grid, clearance = corner_map()
    line = Polyline.of([[1.0, 6.5], [3.0, 6.5]])  # open ground above the corridors
    plan = plan_headings(line, clearance, grid, FITTED, D_S)
    assert plan.full.all()
    assert planned_heading(plan, 0.5, 0.3, 1.0) is None


def test_a_target_straight_behind_is_turned_to_the_way_the_robot_turns():
    """With the goal heading 180° from the robot's, the side of the turn
    follows the robot's own yaw rate (it used to flip from step to step)."""
    params = FpmParams(capsule=FITTED)
    ranges = np.full(params.num_directions, np.inf)
    p_RG = np.array([0.1, 0.0])  # at the goal: its heading decides
    for behind in (math.pi - 0.004, -math.pi + 0.004):
        for turning in (0.5, -0.5):
            decision = rotational_decision(params, ranges, p_RG, behind, None, None, turning)
            assert math.copysign(1.0, decision.omega) == math.copysign(1.0, turning)
            assert abs(wrap_angle(decision.phi_ori - behind)) < 0.02


def test_a_wide_robot_alone_turns_a_1_6_m_corner_only_with_the_heading_plan():
    """The joining robot's trip of the 1.6 m junction, alone: down the side
    corridor and round the corner into the main one. Without the heading
    plan it dithers at the corner's mouth (docs/design.md §8.10)."""
    from fpm_drake.simulation import simulate

    base = junction(width=1.6, angle=math.pi / 2, seed=0)
    joining = base.other_robots[0]
    alone = dataclasses.replace(
        base, robot=dataclasses.replace(base.robot, start=joining.start), goal=joining.goal,
        other_robots=[], simulation=dataclasses.replace(base.simulation, duration=45.0))
    result = simulate(alone.validate(), log_pmfs=False)
    assert result.summary["outcome"] == "reached_goal" and result.summary["contacts"] == 0
    # Without the plan, and with eq. 6's notches (finite-move notches turn it
    # round this corner too, docs/design.md §8.12).
    guidance = dataclasses.replace(alone.controller.guidance, heading_plan=False)
    translational = dataclasses.replace(alone.controller.translational, travel=0.0)
    without = dataclasses.replace(alone, controller=dataclasses.replace(
        alone.controller, guidance=guidance, translational=translational))
    assert simulate(without.validate(), log_pmfs=False).summary["outcome"] != "reached_goal"


def test_the_plan_ends_before_a_point_where_nothing_fits_and_guides_up_to_it():
    """A goal 0.45 m off the main corridor's axis: the path's last points
    keep d_s on the map at no heading. The plan stops before them and still
    turns the robot round the corner (an unreachable end used to leave every
    earlier point without a way on, and the plan gave no advice at all)."""
    _, grid, clearance = corner_map()
    model = cost_model_for(FITTED, D_S, GuidanceParams())
    path = plan_path(traversal_cost(clearance, model), grid, (5.0, 4.0), (1.0, 0.45))
    line = Polyline.of(path.points)
    plan = plan_headings(line, clearance, grid, FITTED, D_S)
    assert plan.feasible.any(axis=1).all()
    every = len(np.arange(0.0, min(line.total_length, PLAN_LENGTH) + 0.5 * plan.step,
                          plan.step))
    assert len(plan.feasible) < every  # it stopped short of the path's end
    advice = [planned_heading(plan, s, 0.0, 1.5) for s in np.arange(0.0, 3.0, plan.step)]
    assert sum(a is not None for a in advice) > 20


def test_advice_only_within_the_window_of_what_constrains_the_heading():
    """From open ground toward the side corridor's mouth: no advice while the
    corridor is farther than the window, advice once it is within it."""
    _, grid, clearance = corner_map()
    line = Polyline.of([[5.0, 8.5], [5.0, 5.0]])  # down the side corridor's axis
    plan = plan_headings(line, clearance, grid, FITTED, D_S)
    # Broadside (its half-depth Ca toward them) the capsule keeps d_s from
    # the walls' ends (y = 6.85) down to Ca + d_s above them:
    first = int(np.argmin(plan.full)) * plan.step
    assert abs((8.5 - first) - (6.85 + FITTED.radius + D_S)) < 0.15
    assert planned_heading(plan, first - 1.0 - 0.2, 0.0, 1.0) is None
    assert planned_heading(plan, first - 1.0 + 0.2, 0.0, 1.0) is not None


def test_the_controller_keeps_alignment_where_the_plan_admits_it_else_the_plan():
    """Before a 1.2 m door passage alignment has a target. The controller
    turns to it with no planned heading and where the plan admits it; where
    the plan does not admit it, to the planned heading."""
    from pydrake.common.value import AbstractValue
    from pydrake.systems.analysis import Simulator

    from fpm_drake.controllers import FpmController
    from fpm_drake.fpm.directions import direction_grid
    from fpm_drake.fpm.heading_plan import HEADING_BINS
    from fpm_drake.fpm.parameters import OmniWheelParams, TrackingParams, TranslationalParams
    from fpm_drake.fpm.planar_scene import PlanarScene, detect_obstacles, range_scan
    from fpm_drake.fpm.step import decide_in_scene
    from fpm_drake.signals import RotationalCommand

    params = FpmParams(capsule=FITTED, tracking=TrackingParams(enabled=False),
                       translational=TranslationalParams(travel=0.0))  # eq. 6's notches
    door = PlanarScene(boxes=[[0.0, 3.6, math.pi / 2, 3.0, 0.05],
                              [0.0, -3.6, math.pi / 2, 3.0, 0.05]])
    X_WR, goal = (-1.5, 0.0, 0.0), np.array([3.5, 0.0, 0.0])
    aligned = decide_in_scene(params, door, X_WR, goal).alignment.target_R
    assert aligned is not None
    directions = direction_grid(params.num_directions)
    scan = range_scan(door, X_WR, directions, params.translational.sensing_range)
    obstacles = detect_obstacles(door, X_WR, params.translational.sensing_range, scan,
                                 directions)

    def desired(planned, admissible):
        controller = FpmController(params, OmniWheelParams(), planned_heading=True)
        context = controller.CreateDefaultContext()
        controller.scan_input.FixValue(context, AbstractValue.Make(scan))
        controller.obstacles_input.FixValue(context, AbstractValue.Make(obstacles))
        controller.robot_state_input.FixValue(context, np.array([*X_WR, 0.0, 0.0, 0.0]))
        controller.goal_input.FixValue(context, goal)
        controller.measured_input.FixValue(context, np.zeros(4))
        controller.planned_heading_input.FixValue(context, [planned])
        controller.admissible_headings_input.FixValue(context, np.full(HEADING_BINS,
                                                                       admissible))
        Simulator(controller, context).Initialize()  # the initialization event decides
        command = RotationalCommand(controller.GetOutputPort("rotational_command").Eval(context))
        return float(command.desired_heading)

    planned = wrap_angle(aligned + 1.0)  # some other heading
    assert desired(math.nan, 1.0) == pytest.approx(aligned, abs=1e-9)
    assert desired(planned, 1.0) == pytest.approx(aligned, abs=1e-9)
    assert desired(planned, 0.0) == pytest.approx(planned, abs=1e-9)


def test_a_wide_robot_turns_a_1_4_m_corridors_corner_from_the_corridor(monkeypatch):
    """A corridor 1.4 m clear with one 90° corner, entered along its first leg
    (plant mode). In the corner no way ahead is straight, and the narrow
    outline's best direction became straight back along the first leg: passage
    alignment, turning for that retreat, held the capsule along the first leg
    (a heading the plan admits), undid the heading plan's turn, and the robot
    shuttled to and fro at the mouth. Alignment is now off for a retreat, the
    plan turns the capsule and it goes round (at 36 s)."""
    import fpm_drake.fpm.passage as passage
    from fpm_drake.simulation import simulate

    walls = [("l0", (-1.0, 0.75), (3.25, 0.75)), ("r0", (-1.0, -0.75), (4.75, -0.75)),
             ("l1", (3.25, 0.75), (3.25, 5.0)), ("r1", (4.75, -0.75), (4.75, 5.0)),
             ("cap0", (-1.0, 0.75), (-1.0, -0.75)), ("cap1", (3.25, 5.0), (4.75, 5.0))]
    scenario = walled_scenario("corridor_corner_1_4", "{x: 0.0, y: 0.0, theta: 1.5708}",
                               "{x: 4.0, y: 4.0, theta: 3.1416}",
                               "{duration: 60.0, mode: plant}", walls)
    summary = simulate(scenario, log_pmfs=False).summary
    assert summary["outcome"] == "reached_goal" and summary["contacts"] == 0
    monkeypatch.setattr(passage, "leads_toward", lambda direction, goal_bearing: True)
    # The reference's helper is patched: the reference must run.
    monkeypatch.setattr(backend, "BACKEND", "numpy")
    assert simulate(scenario, log_pmfs=False).summary["outcome"] != "reached_goal"
