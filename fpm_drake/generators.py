"""Seeded scenario generators. Each returns the same :class:`Scenario` dataclass
as the YAML files (validated), and the same seed always gives the same
scenario. The start and the goal are always kept free of obstacles.

Families (:data:`FAMILIES`):

- ``gap``: a doorway of width w between two walls or two columns, approached
  at any angle;
- ``four_column_gap``: the paper's §4.2 layout with a variable inner spacing;
- ``corridor``: a corridor with a second wide robot coming the other way, both
  running FPM and seeing each other only through sensing (paper Fig. 1);
- ``random_clutter``: columns and boxes at a given density;
- ``moving_crossing``: moving cylinders crossing the path (speed ≤ v_max).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from fpm_drake.fpm.validation import require_choice, require_range
from fpm_drake.scenario import (
    BoxSpec,
    ControllerSpec,
    CylinderSpec,
    GoalSpec,
    MovingCylinderSpec,
    OtherRobotSpec,
    Pose2d,
    RobotSpec,
    Scenario,
    ScenarioError,
    SimulationSpec,
    WallSpec,
    WorldSpec,
)

KEEP_FREE_RADIUS = 1.2
"""[m] no generated obstacle comes closer than this to the start or the goal
(the robot's half-width is 0.5 m; the rest keeps its first decision free)."""


def _rng(seed: int) -> np.random.Generator:
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ScenarioError(f"seed must be an integer >= 0 (got {seed!r})")
    return np.random.default_rng(int(seed))


def _scenario(name, description, start, goal, world, method, mode, duration,
              controller=None, other_robots=(), capsule=None) -> Scenario:
    scenario = Scenario(
        name=name, description=description, method=method,
        robot=RobotSpec(start=Pose2d(*map(float, start)), capsule=capsule),
        goal=GoalSpec(x=float(goal[0]), y=float(goal[1]), theta=float(goal[2])),
        world=world, controller=controller or ControllerSpec(),
        simulation=SimulationSpec(mode=mode, duration=duration),
        other_robots=list(other_robots))
    return scenario.validate()


def gap(width: float, kind: str = "columns", approach_angle: float = 0.0, seed: int = 0,
        method: str = "capsule", mode: str = "kinematic", distance: float = 3.5,
        column_radius: float = 0.3, wall_length: float = 4.0, side_walls: bool = False,
        duration: float = 60.0) -> Scenario:
    """A gap of clear width ``width`` [m] (surface to surface) between two
    columns or two walls, centred at the origin on the line x = 0; the robot
    crosses it along a straight line at ``approach_angle`` [rad] to the gap's
    normal, from ``distance`` before it to ``distance`` after. With
    ``side_walls``, walls continue outward from the columns (a doorway with
    round jambs), so the gap cannot be bypassed. The seed jitters the start
    (±0.2 m sideways, ±0.2 rad heading)."""
    require_range("width", width, low=0.0, low_inclusive=False)
    require_choice("kind", kind, ("columns", "walls"))
    require_range("approach_angle", approach_angle, low=-1.2, high=1.2)
    require_range("distance", distance, low=KEEP_FREE_RADIUS + 1.0)
    rng = _rng(seed)
    lateral, heading_jitter = rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2)
    direction = np.array([math.cos(approach_angle), math.sin(approach_angle)])
    normal = np.array([-direction[1], direction[0]])
    start = -distance * direction + lateral * normal
    goal = distance * direction
    world = WorldSpec()
    half = 0.5 * width
    if kind == "columns":
        r = column_radius
        world.cylinders = [CylinderSpec(name=f"column_{i}", x=0.0, y=side * (half + r), radius=r)
                           for i, side in enumerate((1.0, -1.0))]
        if side_walls:
            world.walls = [WallSpec(name=f"side_wall_{i}", start=[0.0, side * (half + 2 * r)],
                                    end=[0.0, side * (half + 2 * r + wall_length)],
                                    thickness=0.1)
                           for i, side in enumerate((1.0, -1.0))]
    else:
        world.walls = [WallSpec(name=f"wall_{i}", start=[0.0, side * half],
                                end=[0.0, side * (half + wall_length)], thickness=0.1)
                       for i, side in enumerate((1.0, -1.0))]
    name = f"gap_{kind}{'_walled' if side_walls and kind == 'columns' else ''}" \
           f"_w{width:.2f}_a{approach_angle:+.2f}_s{seed}"
    return _scenario(name, f"{kind} gap of {width:.2f} m, approach {approach_angle:+.2f} rad",
                     (*start, approach_angle + heading_jitter), (*goal, approach_angle), world,
                     method, mode, duration)


def four_column_gap(spacing: float, seed: int = 0, method: str = "capsule",
                    mode: str = "kinematic", duration: float = 60.0) -> Scenario:
    """The paper's §4.2 layout (columns r = 0.3 m at x = 2.5, start (0, 0),
    goal (8, 0)) with an inner clear spacing ``spacing`` [m] (the paper's is
    1.8 m: centres at ±1.2) and the outer columns touching the inner ones
    (centres 0.6 m further out). The seed jitters the start by ±0.1 m."""
    require_range("spacing", spacing, low=0.0, low_inclusive=False)
    rng = _rng(seed)
    inner = 0.5 * spacing + 0.3
    world = WorldSpec(cylinders=[
        CylinderSpec(name=f"column_{i}", x=2.5, y=y, radius=0.3)
        for i, y in enumerate((inner, -inner, inner + 0.6, -(inner + 0.6)))])
    start = (rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), 0.0)
    return _scenario(f"four_column_gap_s{spacing:.2f}_seed{seed}",
                     f"paper §4.2 layout with a {spacing:.2f} m inner spacing", start,
                     (8.0, 0.0, 0.0), world, method, mode, duration)


def corridor(width: float = 3.0, length: float = 10.0, seed: int = 0, method: str = "capsule",
             mode: str = "kinematic", duration: float = 80.0) -> Scenario:
    """A straight corridor of ``width`` [m] between two walls; the robot goes
    from one end to the other while a second wide robot (also FPM, same
    method) comes the other way. The seed offsets both sideways (±0.3 m)."""
    require_range("width", width, low=0.0, low_inclusive=False)
    require_range("length", length, low=2 * KEEP_FREE_RADIUS + 2.0)
    rng = _rng(seed)
    offset_a, offset_b = rng.uniform(-0.3, 0.3, 2) * min(1.0, width / 3.0)
    half = 0.5 * width
    margin = 2.0
    world = WorldSpec(walls=[
        WallSpec(name="wall_left", start=[-margin, half + 0.05], end=[length + margin,
                                                                       half + 0.05]),
        WallSpec(name="wall_right", start=[-margin, -half - 0.05],
                 end=[length + margin, -half - 0.05])])
    other = OtherRobotSpec(name="oncoming", start=Pose2d(length, offset_b, math.pi),
                           goal=GoalSpec(x=0.0, y=0.0, theta=math.pi), method=method)
    return _scenario(f"corridor_w{width:.2f}_s{seed}",
                     f"corridor {width:.2f} m wide with an oncoming wide robot",
                     (0.0, offset_a, 0.0), (length, 0.0, 0.0), world, method, mode, duration,
                     other_robots=[other])


def _free_of(point, start, goal, clearance) -> bool:
    return (math.dist(point, start[:2]) > clearance and math.dist(point, goal[:2]) > clearance)


def random_clutter(density: float, seed: int = 0, length: float = 10.0, width: float = 6.0,
                   box_fraction: float = 0.3, method: str = "capsule", mode: str = "kinematic",
                   duration: float = 80.0) -> Scenario:
    """Columns (r ∈ [0.15, 0.35] m) and boxes (sides ∈ [0.3, 1.0] m, any yaw) at
    ``density`` obstacles per m² over a ``length`` × ``width`` field between
    the start (0, 0) and the goal (length, 0); a ``box_fraction`` of them
    boxes. Obstacles that would come within KEEP_FREE_RADIUS of the start
    or the goal are redrawn."""
    require_range("density", density, low=0.0, high=1.0)
    require_range("box_fraction", box_fraction, low=0.0, high=1.0)
    rng = _rng(seed)
    start, goal = (0.0, 0.0, 0.0), (length, 0.0, 0.0)
    count = int(round(density * length * width))
    world = WorldSpec()
    placed = 0
    attempts = 0
    while placed < count and attempts < 100 * (count + 1):
        attempts += 1
        x, y = rng.uniform(0.0, length), rng.uniform(-width / 2, width / 2)
        if rng.random() < box_fraction:
            a, b = rng.uniform(0.3, 1.0, 2)
            reach = 0.5 * math.hypot(a, b)
            if _free_of((x, y), start, goal, KEEP_FREE_RADIUS + reach):
                world.boxes.append(BoxSpec(name=f"box_{placed}", x=x, y=y,
                                           yaw=rng.uniform(-math.pi, math.pi), length=a, width=b))
                placed += 1
        else:
            r = rng.uniform(0.15, 0.35)
            if _free_of((x, y), start, goal, KEEP_FREE_RADIUS + r):
                world.cylinders.append(CylinderSpec(name=f"column_{placed}", x=x, y=y, radius=r))
                placed += 1
    return _scenario(f"random_clutter_d{density:.3f}_s{seed}",
                     f"random clutter, {placed} obstacles ({density:.3f} per m²)", start, goal,
                     world, method, mode, duration)


def moving_crossing(count: int = 3, speed: float = 0.3, seed: int = 0, length: float = 10.0,
                    method: str = "capsule", mode: str = "kinematic", duration: float = 80.0
                    ) -> Scenario:
    """``count`` cylinders crossing the straight start–goal path at random
    places, each at ``speed`` [m/s] (≤ v_max) sideways, timed to cross about
    when the robot, at v_max, would get there."""
    require_range("count", count, low=0, high=50)
    v_max = ControllerSpec().translational.v_max
    require_range("speed", speed, low=0.0, low_inclusive=False, high=v_max)
    rng = _rng(seed)
    movers = []
    for i in range(int(count)):
        x = rng.uniform(2.0, length - 2.0)
        side = rng.choice([-1.0, 1.0])
        arrival = x / v_max + rng.uniform(-3.0, 3.0)  # when the robot would be at x
        y0 = side * speed * max(arrival, 0.0)  # so that it crosses y = 0 at `arrival`
        movers.append(MovingCylinderSpec(name=f"mover_{i}", radius=rng.uniform(0.2, 0.35),
                                         start=[x, float(y0)], velocity=[0.0, -side * speed]))
    return _scenario(f"moving_crossing_n{count}_v{speed:.2f}_s{seed}",
                     f"{count} cylinders crossing at {speed:.2f} m/s", (0.0, 0.0, 0.0),
                     (length, 0.0, 0.0), WorldSpec(moving_cylinders=movers), method, mode,
                     duration)


def gap_opening(family: str, parameters: dict):
    """(x of the gap line, half opening) for the gap families, else None.

    Both gap generators put the obstacles on a line x = const of the world
    and the opening around y = 0.
    """
    if family == "gap":
        return 0.0, 0.5 * float(parameters["width"])
    if family == "four_column_gap":
        return 2.5, 0.5 * float(parameters["spacing"])
    return None


def passed_through(x, y, line_x: float, half_opening: float) -> bool:
    """Did the path (x, y) cross the line x = line_x within |y| < half_opening?"""
    x, y = np.asarray(x), np.asarray(y)
    k = np.flatnonzero((x[:-1] - line_x) * (x[1:] - line_x) <= 0.0)
    k = k[x[k + 1] != x[k]]
    y_cross = y[k] + (line_x - x[k]) / (x[k + 1] - x[k]) * (y[k + 1] - y[k])
    return bool(np.any(np.abs(y_cross) < half_opening))


def mixed_world(seed: int = 0, density: float = 0.06, movers: int = 3, walls: int = 2,
                noise_std: float = 0.02, dropout_probability: float = 0.02,
                length: float = 10.0, width: float = 8.0, method: str = "capsule",
                mode: str = "kinematic", duration: float = 60.0) -> Scenario:
    """The safety campaign's world: random clutter (columns and boxes), a few
    random walls, moving cylinders crossing at random speeds up to v_max, and
    noisy scans with drop-outs; the start and the goal kept free. Everything,
    including the sensor noise, follows from the seed."""
    rng = _rng(seed)
    base = random_clutter(density, seed=seed, length=length, width=width, method=method,
                          mode=mode, duration=duration)
    start, goal = (0.0, 0.0, 0.0), (length, 0.0, 0.0)
    world = dataclasses.replace(base.world, walls=[], moving_cylinders=[])
    for i in range(int(walls)):
        for _ in range(50):
            x, y = rng.uniform(1.5, length - 1.5), rng.uniform(-width / 2, width / 2)
            yaw, half = rng.uniform(-math.pi, math.pi), 0.5 * rng.uniform(0.8, 2.5)
            ends = [[x - half * math.cos(yaw), y - half * math.sin(yaw)],
                    [x + half * math.cos(yaw), y + half * math.sin(yaw)]]
            if all(_free_of(e, start, goal, KEEP_FREE_RADIUS + 0.2) for e in ends) and \
                    _free_of((x, y), start, goal, KEEP_FREE_RADIUS + 0.2):
                world.walls.append(WallSpec(name=f"wall_{i}", start=ends[0], end=ends[1]))
                break
    v_max = base.controller.translational.v_max
    for i in range(int(movers)):
        x = rng.uniform(2.5, length - 2.5)
        side = rng.choice([-1.0, 1.0])
        speed = rng.uniform(0.1, v_max)
        arrival = x / v_max + rng.uniform(-4.0, 4.0)
        world.moving_cylinders.append(MovingCylinderSpec(
            name=f"mover_{i}", radius=rng.uniform(0.2, 0.35),
            start=[x, float(side * max(speed * max(arrival, 0.0), 2.0))],
            velocity=[0.0, -side * speed]))
    sensors = dataclasses.replace(base.sensors, range_noise_std=noise_std,
                                  dropout_probability=dropout_probability, seed=int(seed))
    scenario = dataclasses.replace(base, name=f"mixed_world_s{seed}",
                                   description="safety campaign world", world=world,
                                   sensors=sensors)
    return scenario.validate()


FAMILIES = {
    "gap": gap,
    "four_column_gap": four_column_gap,
    "corridor": corridor,
    "random_clutter": random_clutter,
    "moving_crossing": moving_crossing,
    "mixed_world": mixed_world,
}


def generate(family: str, **params) -> Scenario:
    """``FAMILIES[family](**params)``, with unknown parameters reported by name."""
    require_choice("family", family, tuple(FAMILIES))
    import inspect

    allowed = inspect.signature(FAMILIES[family]).parameters
    unknown = sorted(set(params) - set(allowed))
    if unknown:
        raise ScenarioError(f"{family}: unknown parameter(s) {', '.join(unknown)}; allowed: "
                            f"{', '.join(allowed)}")
    return FAMILIES[family](**params)


def with_method(scenario: Scenario, method: str) -> Scenario:
    """The same scenario run with another method (other robots keep theirs)."""
    return dataclasses.replace(scenario, method=method).validate()
