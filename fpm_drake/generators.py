"""Seeded scenario generators. Each returns the same :class:`Scenario` dataclass
as the YAML files (validated), and the same seed always gives the same
scenario. The start and the goal are always kept free of obstacles.

Families (:data:`FAMILIES`):

- ``gap``: a doorway of width w between two walls or two columns, approached
  at any angle;
- ``four_column_gap``: the paper's §4.2 layout with a variable inner spacing;
- ``corridor``: a corridor with a second wide robot coming the other way, both
  running FPM and seeing each other only through sensing (paper Fig. 1);
- ``junction``: two corridors meeting at an angle, a second wide robot coming
  out of the side one toward the robot;
- ``random_clutter``: columns and boxes at a given density;
- ``moving_crossing``: moving cylinders crossing the path (speed ≤ v_max);
- ``doorway``: a long wall with one door at any offset, approached at any angle;
- ``office_floor``: rooms joined by doors, the goal in another room;
- ``dense_clutter``: a closed room packed with columns, every gap ≥ ``min_gap``
  (the turned capsule's) and, by the planner's check, no way through for the
  circle;
- ``mixed_world``: the safety campaign's worlds;
- the SE(2) worlds, where position and heading must be planned together,
  each feasible for the true 0.4 × 1.0 m body keeping d_s (a certified
  witness path, :func:`generate_with_witness`) and each with a ``mirror``
  option (y → −y): ``bend`` (closed L and Z corridors), ``door_then_turn``
  (a door, then at once a sideways corridor), ``half_turn_goal`` (a goal a
  half turn away in a narrow place: dead end, L, pocket), ``furniture``
  (columns and boxes of random yaw in a room), ``multi_door_room`` (a
  room with several doors and clutter) and ``barn`` (BARN's cellular-
  automaton clutter, scaled ×2).
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import math

import numpy as np
from scipy.ndimage import convolve

from fpm_drake.fpm.parameters import METHOD_I_CIRCLE_RADIUS, ControllerParams
from fpm_drake.fpm.planar_scene import PlanarScene
from fpm_drake.fpm.planner import shortest_path
from fpm_drake.fpm.validation import Bounds, require_choice, require_range, shown
from fpm_drake.robot_model import robot_capsule
from fpm_drake.scenario import (
    BoxSpec,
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
from fpm_drake.se2_feasibility import (
    BODY_HALF_EXTENTS,
    PATH_STEP,
    SAFETY_DISTANCE,
    body_clearance,
    body_reach,
    densify,
    obstacle_clearances,
    path_clearance,
)

KEEP_FREE_RADIUS = 1.2
"""[m] no generated obstacle comes closer than this to the start or the goal
(the robot's half-width is 0.5 m; the rest keeps its first decision free)."""


def _rng(seed: int) -> np.random.Generator:
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ScenarioError(f"seed must be an integer >= 0 (got {shown(seed)})")
    return np.random.default_rng(int(seed))


def _scenario(name, description, start, goal, world, method, mode, duration,
              controller=None, other_robots=(), capsule=None) -> Scenario:
    scenario = Scenario(
        name=name, description=description, method=method,
        robot=RobotSpec(start=Pose2d(*map(float, start)), capsule=capsule),
        goal=GoalSpec(x=float(goal[0]), y=float(goal[1]), theta=float(goal[2])),
        world=world, controller=controller or ControllerParams(),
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


def junction(width: float = 2.0, angle: float = math.pi / 2, length: float = 10.0,
             side_length: float = 6.0, seed: int = 0, method: str = "capsule",
             mode: str = "kinematic", duration: float = 80.0) -> Scenario:
    """Two corridors of ``width`` [m] meeting at an angle: a main corridor
    along x, the robot going from one end to the other, and a side corridor
    of ``side_length`` leaving its left wall at the middle at ``angle`` [rad]
    to the main axis (π/2: a T junction; less: it leans toward the robot's
    goal, so a robot coming out of it turns back sharply). A second wide
    robot (also FPM, same method) comes down the side corridor and turns into
    the main one toward the robot's start (its goal there side-on): the two
    meet at an angle, at the junction or just past it. The seed offsets the
    robot sideways (±0.3 m) and sets how far up the side corridor the other
    starts (2.5–4.5 m beyond where both its walls stand)."""
    require_range("width", width, low=0.0, low_inclusive=False)
    require_range("angle", angle, low=math.pi / 6, high=5 * math.pi / 6)
    require_range("length", length, low=2 * KEEP_FREE_RADIUS + 2.0)
    require_range("side_length", side_length, low=5.0)
    rng = _rng(seed)
    offset = float(rng.uniform(-0.3, 0.3) * min(1.0, width / 3.0))
    up = float(rng.uniform(2.5, 4.5))
    wall = 0.5 * width + 0.05  # wall centre lines (walls 0.1 m thick)
    margin = 2.0
    middle = 0.5 * length
    along = np.array([math.cos(angle), math.sin(angle)])  # up the side corridor
    across = np.array([-along[1], along[0]])

    # Each side wall is the side corridor's axis through (middle, 0) moved
    # ``side`` times ``wall`` across; ``meet``: how far along it (from that
    # base) it meets the main left wall. At an angle one meets it further up
    # than the other: the side corridor proper starts where both stand, and
    # both end side_length beyond.
    bases = {side: np.array([middle, 0.0]) + side * wall * across for side in (1.0, -1.0)}
    meet = {side: (wall - base[1]) / along[1] for side, base in bases.items()}
    inside = max(meet.values())
    (left_meet, left_end), (right_meet, right_end) = (
        (bases[side] + meet[side] * along, bases[side] + (inside + side_length) * along)
        for side in (1.0, -1.0))
    opening = sorted((float(left_meet[0]), float(right_meet[0])))
    if opening[0] < KEEP_FREE_RADIUS + 0.5 or opening[1] > length - KEEP_FREE_RADIUS - 0.5:
        raise ScenarioError(
            f"junction: the side corridor's opening (x {opening[0]:.2f} to {opening[1]:.2f} m) "
            f"must lie within the main corridor, {KEEP_FREE_RADIUS + 0.5:.1f} m from its ends: "
            f"make length (got {length}) larger or the angle (got {angle:.2f}) nearer π/2")
    walls = [
        WallSpec(name="main_right", start=[-margin, -wall], end=[length + margin, -wall]),
        WallSpec(name="main_left_start", start=[-margin, wall], end=[opening[0], wall]),
        WallSpec(name="main_left_end", start=[opening[1], wall], end=[length + margin, wall]),
        WallSpec(name="side_left", start=left_meet.tolist(), end=left_end.tolist()),
        WallSpec(name="side_right", start=right_meet.tolist(), end=right_end.tolist()),
    ]
    # On the side corridor's axis, ``up`` into it, facing down it; its goal
    # where the robot starts, side-on (the long axis along the corridor:
    # facing along it at the seed's offset, a wide robot in a 1.6 m corridor
    # would stand within the safety governor's stop clearance of a wall).
    other_start = np.array([middle, 0.0]) + (inside + up) * along
    other = OtherRobotSpec(
        name="joining", start=Pose2d(float(other_start[0]), float(other_start[1]),
                                     math.atan2(-along[1], -along[0])),
        goal=GoalSpec(x=0.0, y=offset, theta=math.pi / 2), method=method)
    return _scenario(f"junction_w{width:.2f}_a{math.degrees(angle):.0f}_s{seed}",
                     f"corridors {width:.2f} m wide meeting at {math.degrees(angle):.0f}°, "
                     "another wide robot coming out of the side one",
                     (0.0, offset, 0.0), (length, 0.0, 0.0), WorldSpec(walls=walls), method,
                     mode, duration, other_robots=[other])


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
    v_max = ControllerParams().translational.v_max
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


def doorway(width: float = 1.2, offset: float = 0.0, approach_angle: float = 0.0,
            seed: int = 0, wall_length: float = 14.0, distance: float = 3.5,
            method: str = "capsule", mode: str = "kinematic", duration: float = 60.0
            ) -> Scenario:
    """A long wall on the line x = 0 with one doorway of clear width ``width``
    [m] centred at y = ``offset``; the robot crosses from ``distance`` before
    the wall to ``distance`` after it along a line at ``approach_angle`` [rad]
    to the wall's normal through the origin, so with an offset the door is not
    on its straight way. The wall (``wall_length`` in all, 0.1 m thick) is long
    enough that going round it is far longer than the door. The seed jitters
    the start (±0.3 m sideways, ±0.3 rad heading)."""
    require_range("width", width, low=0.0, low_inclusive=False)
    require_range("approach_angle", approach_angle, low=-1.2, high=1.2)
    require_range("distance", distance, low=KEEP_FREE_RADIUS + 1.0)
    half_wall = 0.5 * wall_length
    require_range("offset", offset, low=-half_wall + width, high=half_wall - width)
    rng = _rng(seed)
    lateral, heading_jitter = rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)
    direction = np.array([math.cos(approach_angle), math.sin(approach_angle)])
    normal = np.array([-direction[1], direction[0]])
    start = -distance * direction + lateral * normal
    goal = distance * direction
    low, high = offset - 0.5 * width, offset + 0.5 * width
    world = WorldSpec(walls=[
        WallSpec(name="wall_low", start=[0.0, -half_wall], end=[0.0, low]),
        WallSpec(name="wall_high", start=[0.0, high], end=[0.0, half_wall])])
    return _scenario(f"doorway_w{width:.2f}_o{offset:+.2f}_a{approach_angle:+.2f}_s{seed}",
                     f"a {width:.2f} m doorway at y = {offset:+.2f} in a {wall_length:.0f} m "
                     f"wall, approach {approach_angle:+.2f} rad", (*start,
                                                                    approach_angle +
                                                                    heading_jitter),
                     (*goal, approach_angle), world, method, mode, duration)


def office_floor(seed: int = 0, rooms_x: int = 3, rooms_y: int = 2, room_size: float = 4.0,
                 door_min: float = 1.1, door_max: float = 1.6, method: str = "capsule",
                 mode: str = "kinematic", duration: float = 120.0) -> Scenario:
    """Rooms joined by doors: a ``rooms_x`` × ``rooms_y`` grid of square rooms
    of side ``room_size`` [m] inside outer walls. The doors (clear width drawn
    in [door_min, door_max], at a random place along their wall) join the
    rooms along a random spanning tree plus, with probability 0.3, each other
    wall, at least a metre from the room corners (room to line up with
    them); the robot starts in a corner room and its goal is in the room
    farthest from it by doors, both at random free poses."""
    require_range("rooms_x", rooms_x, low=1, high=8)
    require_range("rooms_y", rooms_y, low=1, high=8)
    require_range("room_size", room_size, low=2.5, high=20.0)
    require_range("door_min", door_min, low=0.2, high=door_max)
    require_range("door_max", door_max, low=door_min, high=room_size - 1.0)
    rng = _rng(seed)
    nx, ny, size = int(rooms_x), int(rooms_y), float(room_size)
    rooms = [(i, j) for i in range(nx) for j in range(ny)]
    # A random spanning tree over the rooms (randomised depth-first search).
    doors, seen, stack = set(), {(0, 0)}, [(0, 0)]
    while stack:
        i, j = stack[-1]
        options = [(i + di, j + dj) for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1))
                   if (i + di, j + dj) in rooms and (i + di, j + dj) not in seen]
        if not options:
            stack.pop()
            continue
        nxt = options[rng.integers(len(options))]
        doors.add(frozenset(((i, j), nxt)))
        seen.add(nxt)
        stack.append(nxt)
    for a_room in rooms:
        for b_room in ((a_room[0] + 1, a_room[1]), (a_room[0], a_room[1] + 1)):
            if b_room in rooms and rng.random() < 0.3:
                doors.add(frozenset((a_room, b_room)))
    walls = []
    thickness = 0.1

    def wall_with_door(start, end, door):
        """The wall from start to end, with a door gap if ``door``."""
        start, end = np.asarray(start, float), np.asarray(end, float)
        if door is None:
            walls.append(WallSpec(name=f"wall_{len(walls)}", start=start.tolist(),
                                  end=end.tolist(), thickness=thickness))
            return
        along = end - start
        length = float(np.hypot(*along))
        width, centre = door
        unit = along / length
        for a, b in ((0.0, centre - 0.5 * width), (centre + 0.5 * width, length)):
            if b - a > 1e-6:
                walls.append(WallSpec(name=f"wall_{len(walls)}",
                                      start=(start + a * unit).tolist(),
                                      end=(start + b * unit).tolist(), thickness=thickness))

    def door_for(a_room, b_room):
        if frozenset((a_room, b_room)) not in doors:
            return None
        width = rng.uniform(door_min, door_max)
        margin = min(0.5 * width + 1.0, 0.5 * size)  # room to line up with it
        return width, rng.uniform(margin, size - margin)

    width_x, width_y = nx * size, ny * size
    for corners in (((0, 0), (width_x, 0)), ((width_x, 0), (width_x, width_y)),
                    ((width_x, width_y), (0, width_y)), ((0, width_y), (0, 0))):
        wall_with_door(*corners, None)
    for i in range(1, nx):  # walls between columns of rooms, one per room row
        for j in range(ny):
            wall_with_door((i * size, j * size), (i * size, (j + 1) * size),
                           door_for((i - 1, j), (i, j)))
    for j in range(1, ny):
        for i in range(nx):
            wall_with_door((i * size, j * size), ((i + 1) * size, j * size),
                           door_for((i, j - 1), (i, j)))
    # The goal room: the farthest from the start room by doors.
    distance, frontier = {(0, 0): 0}, [(0, 0)]
    while frontier:
        room = frontier.pop(0)
        for other in rooms:
            if other not in distance and frozenset((room, other)) in doors:
                distance[other] = distance[room] + 1
                frontier.append(other)
    goal_room = max(rooms, key=lambda r: (distance.get(r, -1), r))
    inset = 1.0

    def pose_in(room):
        i, j = room
        return (i * size + rng.uniform(inset, size - inset),
                j * size + rng.uniform(inset, size - inset), rng.uniform(-math.pi, math.pi))

    start, goal = pose_in((0, 0)), pose_in(goal_room)
    return _scenario(f"office_floor_{nx}x{ny}_s{seed}",
                     f"{nx} × {ny} rooms of {size:g} m joined by {len(doors)} doors",
                     start, goal, WorldSpec(walls=walls), method, mode, duration)


DENSE_BLOCKING_ROUNDS = 80
"""How many columns :func:`dense_clutter` adds at most to take the circle's
last way through."""


def dense_clutter(density: float = 0.2, min_gap: float = 1.3, seed: int = 0,
                  length: float = 10.0, width: float = 6.0, walled: bool = True,
                  method: str = "capsule", mode: str = "kinematic",
                  duration: float = 90.0) -> Scenario:
    """Columns (r ∈ [0.1, 0.25] m) over a ``length`` × ``width`` field between
    the start (0, 0) and the goal (length, 0), where every gap fits the turned
    capsule and — in the walled room, by the planner's check — no way leads
    through for the 0.6 m circle (2·(0.6 + d_s) = 1.8 m; single gaps may be
    wider, but not a whole way). The default
    ``min_gap`` of 1.3 m is what the shipped robot passes between two columns
    at any approach angle up to 45° in the gap sweep (BENCHMARKS.md; the
    geometric limit 2·(Ca + d_s) is 1.02 m; in a field every gap comes at
    its own angle, with little room to turn before it).

    First up to ``density`` columns per m² at random, no two closer than
    ``min_gap`` [m] surface to surface (by rejection, so crowded fields hold
    fewer). With ``walled`` (the default) the field is a closed room (walls
    ``min_gap`` beyond the field's sides, 2 m beyond its ends) and more
    columns are then put on the circle's way — each ``min_gap`` clear of the
    walls and of every column it does not overlap, a cluster of overlapping
    columns being one obstacle — until the planner
    (:func:`fpm_drake.fpm.planner.shortest_path`) finds no way for the circle
    with d_s, keeping one for the turned capsule; the description says if a
    way for the circle is left after DENSE_BLOCKING_ROUNDS columns. Without
    walls the circle can go round the field."""
    require_range("density", density, low=0.0, high=1.0)
    require_range("min_gap", min_gap, low=0.0)
    rng = _rng(seed)
    start, goal = (0.0, 0.0, 0.0), (length, 0.0, 0.0)
    half = 0.5 * width
    inner = half - (min_gap if walled else 0.0)  # column surfaces stay within

    def fits(x, y, r, overlap_allowed):
        if not _free_of((x, y), start, goal, KEEP_FREE_RADIUS + r) or abs(y) + r > inner:
            return False
        gaps = [math.hypot(x - cx, y - cy) - r - cr for cx, cy, cr in columns]
        return all(g >= min_gap or (overlap_allowed and g <= 0.0) for g in gaps)

    count = int(round(density * length * width))
    columns = []
    for _ in range(200 * (count + 1)):
        if len(columns) >= count:
            break
        x, y, r = rng.uniform(0.0, length), rng.uniform(-half, half), rng.uniform(0.1, 0.25)
        if fits(x, y, r, overlap_allowed=False):
            columns.append((x, y, r))
    walls = []
    circle_blocked = None
    if walled:
        corners = [(-2.0, -half - 0.05), (length + 2.0, -half - 0.05),
                   (length + 2.0, half + 0.05), (-2.0, half + 0.05)]
        walls = [WallSpec(name=f"wall_{i}", start=list(a), end=list(b))
                 for i, (a, b) in enumerate(zip(corners, corners[1:] + corners[:1]))]
        d_s = ControllerParams().translational.safety_distance
        circle = METHOD_I_CIRCLE_RADIUS + d_s
        narrowest = robot_capsule(RobotSpec()).radius + d_s

        def way(inflation):
            scene = WorldSpec(cylinders=_columns(columns), walls=walls).planar_scene(0.0)
            return shortest_path(scene, start, goal, inflation)

        for _ in range(DENSE_BLOCKING_ROUNDS):
            path = way(circle)
            if path is None:
                break
            # A column on the circle's way (anywhere along it, at random).
            for _ in range(200):
                k = rng.integers(1, len(path.points) - 1)
                x, y = path.points[k] + rng.uniform(-0.3, 0.3, 2)
                r = rng.uniform(0.1, 0.25)
                if fits(x, y, r, overlap_allowed=True):
                    columns.append((x, y, r))
                    if way(narrowest) is None:  # a cluster closed the room off
                        columns.pop()
                        continue
                    break
        circle_blocked = way(circle) is None
    world = WorldSpec(cylinders=_columns(columns), walls=walls)
    description = f"{len(columns)} columns at least {min_gap:.2f} m apart"
    if circle_blocked is not None:
        description += (", in a closed room" + ("" if circle_blocked
                                                 else "; a way for the circle is left"))
    return _scenario(f"dense_clutter_d{density:.2f}_g{min_gap:.2f}_s{seed}"
                     + ("" if walled else "_open"), description, start, goal,
                     world, method, mode, duration)


def _columns(columns) -> list:
    return [CylinderSpec(name=f"column_{i}", x=x, y=y, radius=r)
            for i, (x, y, r) in enumerate(columns)]


def gap_opening(family: str, parameters: dict):
    """(x of the gap line, centre y of the opening, half opening) for the
    families that cross one gap in a line x = const, else None."""
    if family == "gap":
        return 0.0, 0.0, 0.5 * float(parameters["width"])
    if family == "doorway":
        return (0.0, float(parameters.get("offset", 0.0)),
                0.5 * float(parameters.get("width", 1.2)))
    if family == "four_column_gap":
        return 2.5, 0.0, 0.5 * float(parameters["spacing"])
    return None


def passed_through(x, y, line_x: float, half_opening: float, centre: float = 0.0) -> bool:
    """Did the path (x, y) cross the line x = line_x within |y − centre| < half_opening?"""
    x, y = np.asarray(x), np.asarray(y)
    k = np.flatnonzero((x[:-1] - line_x) * (x[1:] - line_x) <= 0.0)
    k = k[x[k + 1] != x[k]]
    y_cross = y[k] + (line_x - x[k]) / (x[k + 1] - x[k]) * (y[k + 1] - y[k])
    return bool(np.any(np.abs(y_cross - centre) < half_opening))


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


# --- SE(2) benchmark worlds (issue 30) ---------------------------------------
#
# Worlds where the position and the heading must be planned together, each
# feasible for the true body (the 0.4 x 1.0 m chassis, se2_feasibility's
# BODY_HALF_EXTENTS) keeping d_s by construction: every builder makes its
# world together with a *witness*, a pose path from the start to the goal
# (straight moves, turns in place where a wider spot leaves room), and the
# world is accepted only when se2_feasibility.path_clearance certifies that
# the witness keeps d_s + WITNESS_SLACK all along. Built in a canonical frame,
# then turned as a whole (a rigid motion keeps every clearance).

WITNESS_SLACK = 0.01
"""[m] the witness of an SE(2) world keeps at least d_s plus this all along
(certified), so that a sampling planner checking at a finite resolution
finds the way too."""
WALL_THICKNESS = 0.1
"""[m] the walls of the SE(2) worlds."""
NARROWEST_PASSAGE = 2.0 * (BODY_HALF_EXTENTS[0] + SAFETY_DISTANCE + WITNESS_SLACK)
"""[m] the narrowest clear width an SE(2) world's passage may have: the body's
depth (0.4 m) plus d_s and WITNESS_SLACK on both sides (it fits sideways)."""
HALF_TURN_KINDS = ("dead_end", "L", "pocket")
"""The narrow places of :func:`half_turn_goal`."""
_FLAG = Bounds(choices=(True, False))

SE2_BOUNDS = {
    "bend": {"width": Bounds(low=NARROWEST_PASSAGE, high=3.0),
             "angle": Bounds(low=math.pi / 3, high=5 * math.pi / 6),
             "shape": Bounds(choices=("L", "Z")), "mirror": _FLAG},
    "door_then_turn": {"door_width": Bounds(low=NARROWEST_PASSAGE, high=3.0),
                       "corridor_width": Bounds(low=NARROWEST_PASSAGE, high=3.0),
                       "mirror": _FLAG},
    "half_turn_goal": {"kind": Bounds(choices=HALF_TURN_KINDS),
                       "width": Bounds(low=NARROWEST_PASSAGE, high=1.6), "mirror": _FLAG},
    "furniture": {"count": Bounds(integer=True, low=0, high=200),
                  "length": Bounds(low=6.0, high=40.0), "width": Bounds(low=4.0, high=40.0),
                  "mirror": _FLAG},
    "multi_door_room": {"doors": Bounds(integer=True, low=2, high=8),
                        "door_min": Bounds(low=NARROWEST_PASSAGE, high="door_max"),
                        "door_max": Bounds(low="door_min", high=3.0),
                        "clutter": Bounds(integer=True, low=0, high=60), "mirror": _FLAG},
    "barn": {"fill": Bounds(low=0.1, high=0.4), "smoothing": Bounds(integer=True, low=0, high=6),
             "columns": Bounds(integer=True, low=20, high=80),
             "rows": Bounds(integer=True, low=14, high=80), "mirror": _FLAG},
}
"""SE(2) family → parameter → its :class:`~fpm_drake.fpm.validation.Bounds`
(a range end given as a name is that sibling parameter's value): the one
source of the families' checks (:func:`check_se2_parameters`)."""


def check_se2_parameters(family: str, **values) -> None:
    """Raises ParameterError (one line: ``family.key``, the allowed values and
    the value got) unless every value is within its SE2_BOUNDS."""
    bounds = SE2_BOUNDS[family]

    def end(value):
        return values[value] if isinstance(value, str) else value

    for key, value in values.items():
        bounds[key].check(f"{family}.{key}", value, end(bounds[key].low),
                          end(bounds[key].high))


def _safety_distance() -> float:
    """[m] the controller's default d_s (SAFETY_DISTANCE, checked by the tests)."""
    return float(ControllerParams().translational.safety_distance)


def _turn_radius() -> float:
    """[m] the radius of the disc the body needs free to turn in place keeping
    d_s + WITNESS_SLACK (its half-diagonal plus both)."""
    return body_reach() + _safety_distance() + WITNESS_SLACK


def _wrap(angle: float) -> float:
    return float(math.remainder(angle, 2.0 * math.pi))


def _unit(angle: float) -> np.ndarray:
    return np.array([math.cos(angle), math.sin(angle)])


def walls_around(polygon, thickness: float = WALL_THICKNESS, prefix: str = "wall") -> list:
    """Walls enclosing the free region ``polygon`` ((k, 2) vertices, counter-
    clockwise, simple): one wall per edge, on its outer side, its inner face
    on the edge; at a convex corner of the region each wall runs on past the
    corner far enough to close it."""
    polygon = np.asarray(polygon, dtype=float)
    k = len(polygon)
    walls = []
    for i in range(k):
        a, b = polygon[i], polygon[(i + 1) % k]
        length = float(np.hypot(*(b - a)))
        if length < 1e-9:
            continue
        d = (b - a) / length
        outward = np.array([d[1], -d[0]])  # the region lies to the left

        def overshoot(corner, incoming, outgoing):
            turn = incoming[0] * outgoing[1] - incoming[1] * outgoing[0]
            if turn <= 1e-12:  # reflex or straight: the faces meet from inside
                return 0.0
            interior = math.pi - math.atan2(turn, float(incoming @ outgoing))
            return thickness / math.tan(0.5 * interior)

        before = polygon[i - 1]
        after = polygon[(i + 2) % k]
        d_before = (a - before) / max(float(np.hypot(*(a - before))), 1e-12)
        d_after = (after - b) / max(float(np.hypot(*(after - b))), 1e-12)
        start = a - overshoot(a, d_before, d) * d + 0.5 * thickness * outward
        end = b + overshoot(b, d, d_after) * d + 0.5 * thickness * outward
        walls.append(WallSpec(name=f"{prefix}_{len(walls)}", start=start.tolist(),
                              end=end.tolist(), thickness=thickness))
    return walls


def _miter(point, d_in, d_out, offset: float) -> np.ndarray:
    """The corner of the line ``offset`` to the left of a polyline at ``point``,
    where it turns from direction ``d_in`` to ``d_out``."""
    n_in, n_out = np.array([-d_in[1], d_in[0]]), np.array([-d_out[1], d_out[0]])
    return point + offset * (n_in + n_out) / (1.0 + float(n_in @ n_out))


def corridor_sides(centreline, width: float, rooms=None) -> tuple[list, list]:
    """The outline of a corridor of clear ``width`` along ``centreline`` ((n, 2),
    its bends turning by at most 2π/3): (its right side from the first
    point to the last, its left side from the last back to the first), so
    that ``right + left`` is the corridor's counter-clockwise outline, closed
    at both ends. ``rooms`` maps a bend's index to (depth, length): the outer
    side is pushed out by ``depth`` over ``length`` either side of the bend's
    outer corner (a wider spot to turn in)."""
    points = np.asarray(centreline, dtype=float)
    rooms = rooms or {}
    half = 0.5 * width
    directions = np.diff(points, axis=0)
    directions /= np.hypot(directions[:, 0], directions[:, 1])[:, None]
    sides = {}
    for side in (-1.0, 1.0):  # right, left
        normal0 = np.array([-directions[0][1], directions[0][0]])
        line = [points[0] + side * half * normal0]
        for i in range(1, len(points) - 1):
            d_in, d_out = directions[i - 1], directions[i]
            turn = d_in[0] * d_out[1] - d_in[1] * d_out[0]
            corner = _miter(points[i], d_in, d_out, side * half)
            outer = (turn > 0.0) == (side < 0.0)
            if i in rooms and outer:
                depth, length = rooms[i]
                n_in = side * np.array([-d_in[1], d_in[0]])
                n_out = side * np.array([-d_out[1], d_out[0]])
                pushed = _miter(points[i], d_in, d_out, side * (half + depth))
                line += [corner - length * d_in, corner - length * d_in + depth * n_in, pushed,
                         corner + length * d_out + depth * n_out, corner + length * d_out]
            else:
                line.append(corner)
        normal1 = np.array([-directions[-1][1], directions[-1][0]])
        line.append(points[-1] + side * half * normal1)
        sides[side] = line
    return sides[-1.0], sides[1.0][::-1]


def _witness_clearance(world: WorldSpec, witness) -> float:
    """The certified least clearance [m] of the body along the witness."""
    return path_clearance(world.planar_scene(0.0, moving=False), witness).certified


def _keeps(world: WorldSpec, *paths) -> bool:
    needed = _safety_distance() + WITNESS_SLACK
    return all(_witness_clearance(world, path) >= needed for path in paths)


def _across(direction) -> float:
    """The heading at which the body's long side (its y axis) lies along
    ``direction`` (a vector or an angle): the body moves sideways along it."""
    angle = direction if np.isscalar(direction) else math.atan2(direction[1], direction[0])
    return _wrap(angle + 0.5 * math.pi)


def _nearest_equivalent(heading: float, reference: float) -> float:
    """Of ``heading`` and ``heading + π`` (the same footprint), the one nearer
    ``reference``, written as reference + the turn to it."""
    turn = min((_wrap(heading - reference), _wrap(heading + math.pi - reference)), key=abs)
    return reference + turn


@functools.lru_cache(maxsize=64)
def _bend_room(width: float, turn: float) -> tuple[float, float, float]:
    """(depth, length, distance): the least push-out ``depth`` of a bend's
    outer side (over ``length`` either side of its corner) for which the body,
    coming sideways along a corridor of clear ``width`` and turning by
    ``turn`` [rad] into the next leg, can turn in place — by a full half turn
    — at the point ``distance`` out along the bend's outer bisector, keeping
    d_s + WITNESS_SLACK; by search, checked with path_clearance."""
    radius = _turn_radius()
    length = 2.0 * radius
    d_in, d_out = np.array([1.0, 0.0]), _unit(turn)
    centreline = np.array([-4.0 * d_in, [0.0, 0.0], 4.0 * d_out])
    bisector = -(np.array([-d_in[1], d_in[0]]) + np.array([-d_out[1], d_out[0]]))
    bisector /= np.hypot(*bisector)  # toward the outer side (turning left)
    h_in, h_out = _across(d_in), _across(d_out)
    for depth in np.arange(0.0, 2.0, 0.05):
        right, left = corridor_sides(centreline, width, {1: (depth, length)} if depth else None)
        world = WorldSpec(walls=walls_around(right + left))
        for distance in np.arange(0.0, 2.5, 0.05):
            spot = distance * bisector
            foot_in, foot_out = (spot @ d_in) * d_in, (spot @ d_out) * d_out
            arrive = [(*(-2.8 * d_in), h_in), (*foot_in, h_in), (*spot, h_in),
                      (*spot, h_in + math.pi)]
            leave = [(*spot, h_out), (*foot_out, h_out), (*(2.8 * d_out), h_out)]
            if _keeps(world, arrive, leave):
                return float(depth), float(length), float(distance)
    raise ScenarioError(f"no turning room found for a {width:.2f} m corridor turning by "
                        f"{math.degrees(turn):.0f}°")


def _turning_spot(points, i: int, width: float) -> tuple[np.ndarray, tuple]:
    """(the turning spot, the room (depth, length)) at bend ``i`` of a centreline."""
    d_in = points[i] - points[i - 1]
    d_out = points[i + 1] - points[i]
    d_in, d_out = d_in / np.hypot(*d_in), d_out / np.hypot(*d_out)
    cross = d_in[0] * d_out[1] - d_in[1] * d_out[0]
    turn = math.atan2(abs(cross), float(d_in @ d_out))
    depth, length, distance = _bend_room(round(float(width), 4), round(turn, 6))
    bisector = -(np.array([-d_in[1], d_in[0]]) + np.array([-d_out[1], d_out[0]]))
    bisector /= np.hypot(*bisector)
    if cross < 0.0:  # turning right: the outer side is the left
        bisector = -bisector
    return points[i] + distance * bisector, (depth, length)


def _corridor_witness(points, spots, start_heading: float, headings) -> list:
    """Poses along a corridor's centreline ``points`` sideways, turning in place
    at each bend's spot to the next leg's heading (``headings[i]`` for the leg
    after bend i+1, of the two equivalent the nearer one unless given
    exactly); ends at the last point."""
    poses = [(*points[0], start_heading)]
    heading = start_heading
    for i, spot in enumerate(spots, start=1):
        d_in = (points[i] - points[i - 1]) / np.hypot(*(points[i] - points[i - 1]))
        d_out = (points[i + 1] - points[i]) / np.hypot(*(points[i + 1] - points[i]))
        foot_in = points[i] + ((spot - points[i]) @ d_in) * d_in
        foot_out = points[i] + ((spot - points[i]) @ d_out) * d_out
        poses += [(*foot_in, heading), (*spot, heading)]
        target = headings[i - 1]
        heading = heading + _wrap(target - heading)
        poses += [(*spot, heading), (*foot_out, heading)]
    poses.append((*points[-1], heading))
    return poses


def _rigid(scenario: Scenario, witness, angle: float, offset=(0.0, 0.0)):
    """The scenario and its witness turned by ``angle`` about the origin, then
    moved by ``offset``."""
    c, s = math.cos(angle), math.sin(angle)
    rotation = np.array([[c, -s], [s, c]])
    moved = _mapped(scenario, rotation, np.asarray(offset, dtype=float), angle, False)
    witness = np.asarray(witness, dtype=float)
    placed = np.column_stack([witness[:, :2] @ rotation.T + offset, witness[:, 2] + angle])
    return moved, placed


def _mapped(scenario: Scenario, linear: np.ndarray, offset: np.ndarray, turn: float,
            reflect: bool) -> Scenario:
    """The scenario under the map p → linear·p + offset of the plane: a rotation
    by ``turn`` (headings + turn) or, with ``reflect``, the reflection y → −y
    (headings and yaws negated, left and right swapped)."""
    def point(p):
        return (linear @ np.asarray(p, dtype=float) + offset).tolist()

    def heading(theta):
        return _wrap(-theta) if reflect else _wrap(theta + turn)

    def pose(p):
        x, y = point((p.x, p.y))
        return Pose2d(x, y, heading(p.theta))

    def goal(g):
        x, y = point((g.x, g.y))
        return dataclasses.replace(g, x=x, y=y, theta=heading(g.theta))

    def side(arm):
        return {"left": "right", "right": "left"}.get(arm, arm) if reflect else arm

    def capsule(c):
        if c is None or not reflect:
            return c
        return dataclasses.replace(c, left=c.right, right=c.left)

    world = scenario.world
    mapped_world = WorldSpec(
        cylinders=[dataclasses.replace(c, **dict(zip("xy", point((c.x, c.y)))))
                   for c in world.cylinders],
        boxes=[dataclasses.replace(b, **dict(zip("xy", point((b.x, b.y)))), yaw=heading(b.yaw))
               for b in world.boxes],
        walls=[dataclasses.replace(w, start=point(w.start), end=point(w.end))
               for w in world.walls],
        moving_cylinders=[dataclasses.replace(
            m, start=point(m.start), velocity=(linear @ np.asarray(m.velocity, float)).tolist(),
            waypoints=[point(p) for p in m.waypoints]) for m in world.moving_cylinders])
    robot = dataclasses.replace(scenario.robot, start=pose(scenario.robot.start),
                                arm=side(scenario.robot.arm),
                                capsule=capsule(scenario.robot.capsule))
    others = [dataclasses.replace(o, start=pose(o.start), goal=goal(o.goal), arm=side(o.arm),
                                  capsule=capsule(o.capsule)) for o in scenario.other_robots]
    patrol = [[*point(w[:2]), heading(w[2])] for w in scenario.patrol]
    return dataclasses.replace(scenario, robot=robot, goal=goal(scenario.goal),
                               world=mapped_world, other_robots=others, patrol=patrol)


MIRROR_SUFFIX = "_mirror"
"""Added to (or taken from) a scenario's name by :func:`mirrored`."""


def mirrored(scenario: Scenario) -> Scenario:
    """The scenario reflected in the x axis (y → −y): obstacles, starts, goals,
    movers' paths and velocities, patrol; headings and box yaws negated; an
    arm and an asymmetric capsule change sides. Its own inverse: the name
    gains MIRROR_SUFFIX, or loses it if it has it, so mirrored(mirrored(s))
    is s. Mirrored twins measure symmetry (issue 30: the same outcome and
    times within 10 %); the sensor noise is not mirrored (same seed)."""
    reflected = _mapped(scenario, np.diag([1.0, -1.0]), np.zeros(2), 0.0, True)
    name = scenario.name
    name = name[:-len(MIRROR_SUFFIX)] if name.endswith(MIRROR_SUFFIX) else name + MIRROR_SUFFIX
    note = " (mirrored)"
    description = scenario.description
    description = (description[:-len(note)] if description.endswith(note)
                   else description + note)
    return dataclasses.replace(reflected, name=name, description=description).validate()


SE2_BUILDERS = {}
"""SE(2) family name → its builder, returning (scenario, witness poses (n, 3))."""


def _se2_family(builder):
    """Registers an SE(2) family: the builder returns (scenario, witness); the
    family function (same signature) returns the scenario alone."""
    name = builder.__name__.lstrip("_")
    SE2_BUILDERS[name] = builder

    @functools.wraps(builder)
    def family(*args, **kwargs):
        return builder(*args, **kwargs)[0]

    family.__name__ = name
    family.__qualname__ = name
    return family


def generate_with_witness(family: str, **params) -> tuple[Scenario, np.ndarray]:
    """An SE(2) family's scenario and its witness: a pose path (n, 3) from the
    start to the goal pose, linear in (x, y, θ) between poses, along which the
    true body keeps d_s + WITNESS_SLACK (certified by
    :func:`fpm_drake.se2_feasibility.path_clearance`)."""
    require_choice("family", family, tuple(SE2_BUILDERS))
    _require_known(family, params)
    scenario, witness = SE2_BUILDERS[family](**params)
    return scenario, np.asarray(witness, dtype=float)


def mirrored_poses(poses) -> np.ndarray:
    """Poses (n, 3) reflected as :func:`mirrored` reflects a scenario: y and θ negated."""
    return np.asarray(poses, dtype=float) * np.array([1.0, -1.0, -1.0])


def _finished(scenario: Scenario, witness, orientation: float, mirror: bool):
    """The accepted canonical scenario and witness turned by ``orientation``
    (none for 0), then with ``mirror`` reflected (:func:`mirrored`), checked
    again, validated."""
    if orientation:
        scenario, witness = _rigid(scenario, witness, orientation)
    witness = np.asarray(witness, dtype=float)
    if mirror:
        scenario, witness = mirrored(scenario), mirrored_poses(witness)
    if not _keeps(scenario.world, witness):
        raise ScenarioError(f"{scenario.name}: the witness does not keep d_s once placed")
    return scenario.validate(), witness


def _accepted(build, rng, tries: int, what: str):
    """The first (scenario, witness) of ``build(rng)`` whose witness keeps d_s +
    WITNESS_SLACK (``build`` returns None for a draw it rejects itself)."""
    for _ in range(tries):
        made = build(rng)
        if made is None:
            continue
        scenario, witness = made
        if _keeps(scenario.world, witness):
            return scenario, np.asarray(witness, dtype=float)
    raise ScenarioError(f"{what}: no draw in {tries} kept d_s along its witness")


@_se2_family
def bend(width: float = 1.2, angle: float = math.pi / 2, shape: str = "L", seed: int = 0,
         mirror: bool = False, method: str = "capsule", mode: str = "kinematic",
         duration: float = 120.0):
    """A closed corridor of clear ``width`` [m] with one bend (``shape`` L) or
    two opposite ones (Z), ``angle`` [rad] between the legs at each bend
    (π/2: a right angle; 3π/4: a 135° bend, turning by 45°). The body fits a
    leg only sideways (0.4 m + 2 d_s across); at each bend the outer side is
    pushed out just enough (:func:`_bend_room`) for it to turn in place at
    the bend's spot — from 1.1 to 1.4 m no plain bend lets the body turn
    keeping d_s (se2_feasibility's lattice: a plain right-angle bend needs
    about 1.4 m). The seed draws the legs (3–5 m; the middle one of a Z
    2.5–4 m), the way each bend turns (a Z's two opposite), which of the two
    sideways headings start and goal take, and the orientation of the whole
    world; ``mirror`` reflects it (y → −y, :func:`mirrored`)."""
    check_se2_parameters("bend", width=width, angle=angle, shape=shape, mirror=mirror)
    rng = _rng(seed)
    turn = math.pi - float(angle)
    side = float(rng.choice([-1.0, 1.0]))
    first, last = rng.uniform(3.0, 5.0, 2)
    points = [np.zeros(2), np.array([first, 0.0])]
    direction = side * turn
    if shape == "Z":
        points.append(points[-1] + rng.uniform(2.5, 4.0) * _unit(direction))
        direction = 0.0
    points.append(points[-1] + last * _unit(direction))
    points = np.array(points)
    spots, rooms = [], {}
    for i in range(1, len(points) - 1):
        spot, room = _turning_spot(points, i, width)
        spots.append(spot)
        rooms[i] = room
    # Start and goal 1 m in from the closed ends.
    ends = np.array(points, dtype=float)
    ends[0] += (points[1] - points[0]) / np.hypot(*(points[1] - points[0]))
    ends[-1] -= (points[-1] - points[-2]) / np.hypot(*(points[-1] - points[-2]))
    right, left = corridor_sides(points, width, rooms)
    world = WorldSpec(walls=walls_around(right + left))
    start_heading = _across(points[1] - points[0]) + float(rng.choice([0.0, math.pi]))
    leg_headings = []
    heading = start_heading
    for i in range(1, len(points) - 1):
        heading = _nearest_equivalent(_across(points[i + 1] - points[i]), heading)
        leg_headings.append(heading)
    goal_heading = _wrap(leg_headings[-1] + float(rng.choice([0.0, math.pi])))
    leg_headings[-1] = goal_heading
    witness = _corridor_witness(ends, spots, start_heading, leg_headings)
    orientation = float(rng.uniform(-math.pi, math.pi))
    scenario = _scenario(
        f"bend_{shape}_w{width:.2f}_a{math.degrees(angle):.0f}_s{seed}",
        f"closed {shape} corridor {width:.2f} m wide, {math.degrees(angle):.0f}° bends",
        witness[0], witness[-1], world, method, mode, duration)
    return _finished(scenario, witness, orientation, mirror)


@functools.lru_cache(maxsize=64)
def _door_niche(door_width: float, corridor_width: float) -> tuple[float, float]:
    """(depth, x) for :func:`door_then_turn`'s canonical layout: the least depth
    of a niche in the back wall, opposite the door, for which the body,
    through the door sideways, can turn in place by a quarter turn either
    way at (x, 0) keeping d_s + WITNESS_SLACK (0 where none is needed); by
    search, checked with path_clearance."""
    radius = _turn_radius()
    t = WALL_THICKNESS
    for depth in np.arange(0.0, 2.0, 0.05):
        world = WorldSpec(walls=walls_around(_door_corridor_polygon(
            door_width, corridor_width, float(depth), 4.0, 3.0, 4.0)))
        for x in np.arange(t, t + corridor_width + depth, 0.02):
            arrive = [(-1.5, 0.0, 0.5 * math.pi), (x, 0.0, 0.5 * math.pi),
                      (x, 0.0, 0.0), (x, 0.0, math.pi)]
            middle = t + 0.5 * corridor_width
            leave = [(x, 0.0, 0.0), (middle, 0.0, 0.0), (middle, 2.5, 0.0)]
            if _keeps(world, arrive, leave):
                return float(depth), float(x)
    raise ScenarioError(f"door_then_turn: no niche lets the body turn behind a "
                        f"{door_width:.2f} m door into a {corridor_width:.2f} m corridor "
                        f"(turning radius {radius:.2f} m)")


def _door_corridor_polygon(door_width, corridor_width, niche_depth, length, room_depth,
                           room_half) -> np.ndarray:
    """The free region of :func:`door_then_turn` in its canonical frame: a room
    x ∈ [−room_depth, 0], |y| ≤ room_half; the door, |y| ≤ door_width/2
    through the wall x ∈ [0, t]; the corridor x ∈ [t, t + corridor_width]
    from below the door to y = length, with a niche of ``niche_depth`` in its
    back wall opposite the door."""
    t = WALL_THICKNESS
    half_door = 0.5 * door_width
    niche_half = _turn_radius() + 0.3
    low = -(max(half_door, niche_half if niche_depth > 0 else 0.0) + 0.6)
    back = t + corridor_width
    points = [(-room_depth, -room_half), (0.0, -room_half), (0.0, -half_door),
              (t, -half_door), (t, low), (back, low)]
    if niche_depth > 0:
        points += [(back, -niche_half), (back + niche_depth, -niche_half),
                   (back + niche_depth, niche_half), (back, niche_half)]
    points += [(back, length), (t, length), (t, half_door), (0.0, half_door),
               (0.0, room_half), (-room_depth, room_half)]
    return np.array(points)


@_se2_family
def door_then_turn(door_width: float = 1.2, corridor_width: float = 1.3, seed: int = 0,
                   mirror: bool = False, method: str = "capsule", mode: str = "kinematic",
                   duration: float = 120.0):
    """A door of clear ``door_width`` [m] in the wall of a room, and right
    behind it, ``corridor_width`` [m] (clear) from that wall, a wall along
    which a closed sideways corridor leads to the goal, 4–7 m along. The
    body takes the door sideways and the corridor sideways the other way: it
    must turn a quarter turn between the two, in the door's mouth; where the
    corridor leaves it no room (the exact check of :func:`_door_niche`), a
    niche in the back wall opposite the door gives it just enough. The seed
    draws the room's size, the start pose (any heading), the goal's
    distance and heading (either sideways one), which way the corridor
    leads, and the orientation of the whole world; ``mirror`` reflects it
    (y → −y, :func:`mirrored`)."""
    check_se2_parameters("door_then_turn", door_width=door_width,
                         corridor_width=corridor_width, mirror=mirror)
    rng = _rng(seed)
    depth, turn_x = _door_niche(round(float(door_width), 4), round(float(corridor_width), 4))
    room_depth, room_half = rng.uniform(3.5, 5.0), rng.uniform(2.5, 3.5)
    goal_y = rng.uniform(4.0, 7.0)
    length = goal_y + 1.0
    polygon = _door_corridor_polygon(door_width, corridor_width, depth, length, room_depth,
                                     room_half)
    world = WorldSpec(walls=walls_around(polygon))
    middle = WALL_THICKNESS + 0.5 * corridor_width

    def build(rng):
        start = (rng.uniform(-room_depth + 1.0, -1.2), rng.uniform(-room_half + 1.0,
                                                                    room_half - 1.0),
                 rng.uniform(-math.pi, math.pi))
        door_heading = _nearest_equivalent(0.5 * math.pi, start[2])
        goal_heading = float(rng.choice([0.0, math.pi]))
        turned = door_heading + _wrap(goal_heading - door_heading)
        witness = [start, (-1.2, 0.0, door_heading), (turn_x, 0.0, door_heading),
                   (turn_x, 0.0, turned), (middle, 0.0, turned), (middle, goal_y, turned)]
        scenario = _scenario(
            f"door_then_turn_d{door_width:.2f}_c{corridor_width:.2f}_s{seed}",
            f"a {door_width:.2f} m door, then a {corridor_width:.2f} m sideways corridor"
            + (f" (a {depth:.2f} m niche to turn in)" if depth else ""),
            start, (middle, goal_y, goal_heading), world, method, mode, duration)
        return scenario, witness

    scenario, witness = _accepted(build, rng, 50, "door_then_turn")
    if rng.random() < 0.5:  # the corridor leads the other way
        scenario = _mapped(scenario, np.diag([1.0, -1.0]), np.zeros(2), 0.0, True)
        witness = mirrored_poses(witness)
    return _finished(scenario, witness, float(rng.uniform(-math.pi, math.pi)), mirror)


@_se2_family
def half_turn_goal(kind: str = "dead_end", width: float = 1.2, seed: int = 0,
                   mirror: bool = False, method: str = "capsule", mode: str = "kinematic",
                   duration: float = 120.0):
    """The goal stands in a narrow place (clear ``width`` [m], where the body
    fits only sideways and cannot turn) facing the way that needs a half
    turn from the way the robot would come in: ``kind`` dead_end (a closed
    corridor 4–6 m long off a room), L (the same with a right-angle bend,
    its turning room as :func:`bend`'s) or pocket (an alcove 1.3–1.8 m deep
    in a room's wall). The turn fits only in the wider spots on the way (the
    room, the bend's room). The seed draws the sizes, whether the robot
    starts in the room (any heading; the goal then faces the way farther from
    its nearest sideways heading) or, for dead_end and L, in the corridor
    itself facing away from the goal's heading (it must go back out to turn),
    and the orientation of the whole world; ``mirror`` reflects it (y → −y,
    :func:`mirrored`)."""
    check_se2_parameters("half_turn_goal", kind=kind, width=width, mirror=mirror)
    rng = _rng(seed)
    room_depth, room_half = rng.uniform(3.5, 5.0), rng.uniform(2.5, 3.5)
    mouth_y = 0.0
    if kind == "pocket":
        mouth_y = rng.uniform(-room_half + 1.0, room_half - 1.0)
        points = np.array([[0.0, mouth_y], [rng.uniform(1.3, 1.8), mouth_y]])
    elif kind == "dead_end":
        points = np.array([[0.0, 0.0], [rng.uniform(4.0, 6.0), 0.0]])
    else:
        first, second = rng.uniform(3.0, 4.0), rng.uniform(3.0, 4.0)
        side = float(rng.choice([-1.0, 1.0]))
        points = np.array([[0.0, 0.0], [first, 0.0], [first, side * second]])
    spots, rooms = [], {}
    for i in range(1, len(points) - 1):
        spot, room = _turning_spot(points, i, width)
        spots.append(spot)
        rooms[i] = room
    right, left = corridor_sides(points, width, rooms)
    polygon = ([(-room_depth, -room_half), (0.0, -room_half)] + [tuple(p) for p in right]
               + [tuple(p) for p in left] + [(0.0, room_half), (-room_depth, room_half)])
    world = WorldSpec(walls=walls_around(np.array(polygon)))
    reach = _safety_distance() + WITNESS_SLACK + BODY_HALF_EXTENTS[1] + 0.05
    last = (points[-1] - points[-2]) / np.hypot(*(points[-1] - points[-2]))
    goal_xy = points[-1] - reach * last
    lane = np.array(points, dtype=float)
    lane[-1] = goal_xy
    mouth = np.array([-1.3, mouth_y])  # in the room, in front of the corridor
    turn_spot = np.array([-_turn_radius() - 0.05, mouth_y])
    in_corridor = kind != "pocket" and rng.random() < 0.5

    def legs(entering_heading):
        """The sideways headings along the lane, turning the short way at bends."""
        headings, heading = [], entering_heading
        for i in range(1, len(lane) - 1):
            heading = _nearest_equivalent(_across(lane[i + 1] - lane[i]), heading)
            headings.append(heading)
        return headings

    def build(rng):
        if in_corridor:
            # Facing away from the goal's heading, somewhere along the corridor
            # short of the goal: it must go back out to turn.
            along = rng.uniform(1.2, 2.5)
            entering = _across(lane[1] - lane[0]) + float(rng.choice([0.0, math.pi]))
            headings = legs(entering)
            natural = headings[-1] if headings else entering
            goal_heading = _wrap(natural + math.pi)
            if len(lane) == 2:
                start_xy = lane[-1] - along * last
                start = (*start_xy, entering)
                back = [start, (*turn_spot, entering)]
            else:
                start_xy = lane[-2] + rng.uniform(0.35, 0.6) * (goal_xy - lane[-2])
                start = (*start_xy, natural)
                # Back to the bend's room, a half turn there, back in.
                spot = spots[-1]
                foot = lane[-2] + ((spot - lane[-2]) @ last) * last
                back = [start, (*foot, natural), (*spot, natural),
                        (*spot, natural + math.pi), (*foot, natural + math.pi),
                        (*goal_xy, natural + math.pi)]
                scenario = _scenario(
                    f"half_turn_goal_{kind}_w{width:.2f}_s{seed}",
                    f"{kind} {width:.2f} m wide, the goal a half turn away, starting inside",
                    start, (*goal_xy, goal_heading), world, method, mode, duration)
                return scenario, back
            turned = entering + math.pi
            witness = back + [(*turn_spot, turned)]
            witness += [(*p, turned) for p in lane[1:]]
        else:
            start = (rng.uniform(-room_depth + 1.0, -1.5),
                     rng.uniform(-room_half + 1.0, room_half - 1.0),
                     rng.uniform(-math.pi, math.pi))
            natural_in = _nearest_equivalent(_across(lane[1] - lane[0]), start[2])
            headings = legs(natural_in)
            natural = headings[-1] if headings else natural_in
            goal_heading = _wrap(natural + math.pi)
            entering = natural_in + math.pi  # so that the goal comes the short way
            if len(lane) > 2:
                entering = natural_in  # the half turn is made in the bend's room
                headings[-1] = natural + math.pi
            witness = [start, (*mouth, entering)]
            witness += _corridor_witness(lane, spots, entering, headings)
        scenario = _scenario(
            f"half_turn_goal_{kind}_w{width:.2f}_s{seed}",
            f"{kind} {width:.2f} m wide, the goal a half turn away"
            + (", starting inside" if in_corridor else ""),
            start, (*goal_xy, goal_heading), world, method, mode, duration)
        return scenario, witness

    scenario, witness = _accepted(build, rng, 50, f"half_turn_goal {kind}")
    return _finished(scenario, witness, float(rng.uniform(-math.pi, math.pi)), mirror)


FURNITURE = {
    # kind: (share, (length range), (width range)) [m]; columns: radius range.
    "column": (0.25, (0.1, 0.3), None),
    "chair": (0.25, (0.4, 0.5), (0.4, 0.5)),
    "table": (0.25, (0.8, 1.6), (0.6, 0.9)),
    "shelf": (0.25, (0.8, 2.0), (0.3, 0.45)),
}
"""The furniture of :func:`furniture`: how often each kind is drawn and its sizes."""


def _draw_furniture(rng, name: str):
    """One piece of furniture at the origin: a CylinderSpec or a BoxSpec."""
    kinds = list(FURNITURE)
    kind = kinds[rng.choice(len(kinds), p=[FURNITURE[k][0] for k in kinds])]
    _, first, second = FURNITURE[kind]
    if second is None:
        return CylinderSpec(name=f"{name}_{kind}", radius=float(rng.uniform(*first)))
    return BoxSpec(name=f"{name}_{kind}", length=float(rng.uniform(*first)),
                   width=float(rng.uniform(*second)), yaw=float(rng.uniform(-math.pi, math.pi)))


def _clutter(rng, world: WorldSpec, witness, count: int, region, prefix: str,
             near_share: float = 0.5, attempts: int = 60) -> WorldSpec:
    """``world`` with up to ``count`` pieces of furniture inside ``region``
    ((x0, y0), (x1, y1)), none within d_s + WITNESS_SLACK (and half a witness
    sample step) of the body anywhere along the witness, none overlapping
    another or the walls. A ``near_share`` of the draws is placed near the
    witness's way (tight spots), the rest anywhere in the region."""
    needed = _safety_distance() + WITNESS_SLACK + 0.5 * PATH_STEP
    samples = densify(witness)
    (x0, y0), (x1, y1) = region
    placed = WorldSpec(walls=list(world.walls), cylinders=list(world.cylinders),
                       boxes=list(world.boxes))
    scene = placed.planar_scene(0.0, moving=False)
    for _ in range(attempts * count):
        if len(placed.cylinders) + len(placed.boxes) - len(world.cylinders) - len(world.boxes) \
                >= count:
            break
        piece = _draw_furniture(rng, f"{prefix}_{len(placed.cylinders) + len(placed.boxes)}")
        if rng.random() < near_share:
            anchor = samples[rng.integers(len(samples)), :2]
            x, y = anchor + rng.uniform(-1.5, 1.5, 2)
        else:
            x, y = rng.uniform(x0, x1), rng.uniform(y0, y1)
        piece = dataclasses.replace(piece, x=float(x), y=float(y))
        single = WorldSpec(cylinders=[piece] if isinstance(piece, CylinderSpec) else [],
                           boxes=[piece] if isinstance(piece, BoxSpec) else [])
        outline = single.planar_scene(0.0).extent()
        if (outline[0] < (x0, y0)).any() or (outline[1] > (x1, y1)).any():
            continue
        if body_clearance(single.planar_scene(0.0), samples).min() < needed:
            continue
        if _touches(scene, single.planar_scene(0.0)):
            continue
        placed.cylinders += single.cylinders
        placed.boxes += single.boxes
        scene = placed.planar_scene(0.0, moving=False)
    return placed


def _touches(scene, piece, gap: float = 0.05) -> bool:
    """Does the one obstacle of the scene ``piece`` come within ``gap`` [m] of an
    obstacle of ``scene`` (exact: a column is a point body, a box a
    rectangular one, :func:`~fpm_drake.se2_feasibility.body_clearance`)?"""
    if len(piece.circles):
        x, y, r = piece.circles[0]
        return bool(body_clearance(scene, np.array([x, y, 0.0]), (0.0, 0.0)) - r < gap)
    x, y, yaw, hx, hy = piece.boxes[0]
    return bool(body_clearance(scene, np.array([x, y, yaw]), (hx, hy)) < gap)


def _room_walls(x0, y0, x1, y1, prefix="room") -> list:
    return walls_around(np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)]), prefix=prefix)


def _rotating_witness(points, headings) -> list:
    """Poses at ``points`` with ``headings``, turning while moving between them."""
    return [(float(p[0]), float(p[1]), float(h)) for p, h in zip(points, headings)]


def _room_witness(rng, length: float, width: float) -> list:
    """A witness across a ``length`` × ``width`` room from near its x = 0 end
    to near its far end through two random waypoints, at a random start
    heading, turning up to a quarter turn either way while moving to each next
    pose."""
    xs = [rng.uniform(1.0, 2.0), rng.uniform(0.3, 0.45) * length,
          rng.uniform(0.55, 0.7) * length, length - rng.uniform(1.0, 2.0)]
    points = [(x, rng.uniform(1.2, width - 1.2)) for x in xs]
    headings = np.cumsum([rng.uniform(-math.pi, math.pi)]
                         + list(rng.uniform(-math.pi / 2, math.pi / 2, 3)))
    return _rotating_witness(points, headings)


@_se2_family
def furniture(count: int = 50, seed: int = 0, length: float = 12.0, width: float = 9.0,
              mirror: bool = False, method: str = "capsule", mode: str = "kinematic",
              duration: float = 150.0):
    """A closed room ``length`` × ``width`` [m] furnished with ``count`` (30–80)
    pieces of random yaw: columns (r 0.1–0.3 m), chairs (0.4–0.5 m), tables
    (0.8–1.6 × 0.6–0.9 m) and shelves (0.8–2.0 × 0.3–0.45 m). The start is
    near one end, the goal near the other, both at any heading; the witness
    runs through two random waypoints, turning while it moves, and no piece
    comes within d_s + WITNESS_SLACK of the body along it — half of them are
    drawn near its way, so the way has tight spots. Fewer pieces where the
    room is full (the description says how many). ``mirror`` reflects the
    world (y → −y, :func:`mirrored`)."""
    check_se2_parameters("furniture", count=count, length=length, width=width, mirror=mirror)
    rng = _rng(seed)
    walls = _room_walls(0.0, 0.0, length, width)

    def build(rng):
        witness = _room_witness(rng, length, width)
        if not _keeps(WorldSpec(walls=walls), witness):
            return None
        world = _clutter(rng, WorldSpec(walls=walls), witness, int(count),
                         ((0.0, 0.0), (length, width)), "piece")
        placed = len(world.cylinders) + len(world.boxes)
        scenario = _scenario(f"furniture_n{int(count)}_s{seed}",
                             f"a {length:g} × {width:g} m room with {placed} pieces of "
                             "furniture", witness[0], witness[-1], world, method, mode,
                             duration)
        return scenario, witness

    scenario, witness = _accepted(build, rng, 50, "furniture")
    return _finished(scenario, witness, 0.0, mirror)


def _wall_with_doors(start, end, doors, thickness, prefix) -> list:
    """A straight wall from ``start`` to ``end`` with door gaps ``doors``:
    (centre distance from start, clear width) each."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    length = float(np.hypot(*(end - start)))
    unit = (end - start) / length
    cuts = sorted((c - 0.5 * w, c + 0.5 * w) for c, w in doors)
    pieces, at = [], 0.0
    for a, b in cuts + [(length, length)]:
        if a - at > 1e-6:
            pieces.append((at, a))
        at = b
    return [WallSpec(name=f"{prefix}_{i}", start=(start + a * unit).tolist(),
                     end=(start + b * unit).tolist(), thickness=thickness)
            for i, (a, b) in enumerate(pieces)]


@_se2_family
def multi_door_room(doors: int = 2, door_min: float = 1.1, door_max: float = 1.2,
                    clutter: int = 12, seed: int = 0, mirror: bool = False,
                    method: str = "capsule", mode: str = "kinematic",
                    duration: float = 150.0):
    """A room between an entrance hall and an exit hall, joined to them by
    ``doors`` (≥ 2) doors of clear width in [door_min, door_max] [m] — at
    least one in each of its two walls, the rest in either — with ``clutter``
    pieces of furniture inside (as :func:`furniture`'s). The robot starts in
    the entrance hall and its goal is in the exit hall, both at any heading;
    the witness takes a random door in, crosses the room turning while it
    moves, takes a random door out; no piece comes within d_s +
    WITNESS_SLACK of the body along it. The seed draws the room's size (6–8
    m square), the doors and the orientation of the whole world; ``mirror``
    reflects it (y → −y, :func:`mirrored`)."""
    check_se2_parameters("multi_door_room", doors=doors, door_min=door_min,
                         door_max=door_max, clutter=clutter, mirror=mirror)
    rng = _rng(seed)
    t = WALL_THICKNESS
    hall = 3.0
    room_x, height = rng.uniform(6.0, 8.0), rng.uniform(6.0, 8.0)
    entry_x, exit_x = hall, hall + t + room_x  # the walls' near faces
    total = exit_x + t + hall
    sides = [0, 1] + list(rng.integers(0, 2, int(doors) - 2))
    placed = {0: [], 1: []}
    for side in sides:
        for _ in range(200):
            w = float(rng.uniform(door_min, door_max))
            c = float(rng.uniform(0.9 + 0.5 * w, height - 0.9 - 0.5 * w))
            if all(abs(c - c2) > 0.5 * (w + w2) + 0.8 for c2, w2 in placed[side]):
                placed[side].append((c, w))
                break
    walls = _room_walls(0.0, 0.0, total, height, prefix="outer")
    for side, x in ((0, entry_x), (1, exit_x)):
        walls += _wall_with_doors((x + 0.5 * t, 0.0), (x + 0.5 * t, height), placed[side], t,
                                  prefix=f"wall_{side}")

    def build(rng):
        (c_in, _), (c_out, _) = (placed[s][rng.integers(len(placed[s]))] for s in (0, 1))
        start = (rng.uniform(0.9, hall - 0.9), rng.uniform(1.0, height - 1.0),
                 rng.uniform(-math.pi, math.pi))
        goal = (total - rng.uniform(0.9, hall - 0.9), rng.uniform(1.0, height - 1.0),
                rng.uniform(-math.pi, math.pi))
        door_in = _nearest_equivalent(0.5 * math.pi, start[2])
        door_out = _nearest_equivalent(0.5 * math.pi, door_in + rng.uniform(-2.0, 2.0))
        middle = (entry_x + t + 0.5 * room_x + rng.uniform(-1.0, 1.0),
                  rng.uniform(1.5, height - 1.5))
        mid_heading = door_in + rng.uniform(-math.pi / 2, math.pi / 2)
        witness = [start, (entry_x - 1.0, c_in, door_in), (entry_x + t + 1.0, c_in, door_in),
                   (*middle, mid_heading),
                   (exit_x - 1.0, c_out, door_out), (exit_x + t + 1.0, c_out, door_out),
                   (goal[0], goal[1], door_out + _wrap(goal[2] - door_out))]
        base = WorldSpec(walls=walls)
        if not _keeps(base, witness):
            return None
        world = _clutter(rng, base, witness, int(clutter),
                         ((entry_x + t, 0.0), (exit_x, height)), "clutter")
        n_doors = sum(len(v) for v in placed.values())
        scenario = _scenario(
            f"multi_door_room_n{int(doors)}_s{seed}",
            f"a {room_x:.1f} × {height:.1f} m room with {n_doors} doors and "
            f"{len(world.cylinders) + len(world.boxes)} pieces of clutter", start, goal, world,
            method, mode, duration)
        return scenario, witness

    scenario, witness = _accepted(build, rng, 50, "multi_door_room")
    return _finished(scenario, witness, float(rng.uniform(-math.pi, math.pi)), mirror)


BARN_CELL = 0.3
"""[m] a :func:`barn` world's cell: BARN's 0.15 m scaled ×2 for a body twice
the Jackal's width."""
BARN_GRID = (40, 24)
"""A :func:`barn` world's default columns × rows (12 × 7.2 m); a world of
another size names it."""


def _cellular_automaton(rng, shape, fill: float, smoothing: int) -> np.ndarray:
    """BARN's obstacle grid: cells filled at random with probability ``fill``,
    then ``smoothing`` rounds of its cellular automaton (a cell is filled next
    round where ≥ 5 of its 8 neighbours are, emptied where ≤ 1 is, and left as
    it is otherwise; outside the grid counts as empty)."""
    filled = rng.random(shape) < fill
    kernel = np.ones((3, 3), dtype=int)
    kernel[1, 1] = 0
    for _ in range(int(smoothing)):
        neighbours = convolve(filled.astype(int), kernel, mode="constant", cval=0)
        filled = (neighbours >= 5) | (filled & (neighbours > 1))
    return filled


def _row_boxes(filled: np.ndarray, cell: float, prefix: str) -> list:
    """The filled cells of a grid (rows along y, columns along x; cell (i, j)
    spans x ∈ [j·cell, (j+1)·cell], y ∈ [i·cell, (i+1)·cell]) as one box per
    horizontal run."""
    boxes = []
    for i, row in enumerate(filled):
        padded = np.concatenate(([False], row, [False]))
        edges = np.flatnonzero(padded[1:] != padded[:-1])
        for a, b in zip(edges[::2], edges[1::2]):
            boxes.append(BoxSpec(name=f"{prefix}_{len(boxes)}", x=0.5 * (a + b) * cell,
                                 y=(i + 0.5) * cell, length=(b - a) * cell, width=cell))
    return boxes


@_se2_family
def barn(fill: float = 0.25, smoothing: int = 3, columns: int = BARN_GRID[0],
         rows: int = BARN_GRID[1], seed: int = 0, mirror: bool = False,
         method: str = "capsule", mode: str = "kinematic", duration: float = 150.0):
    """A BARN-like world (the Benchmark Autonomous Robot Navigation worlds of
    Perille et al., 2020): a closed room of ``columns`` × ``rows`` cells of
    BARN_CELL [m] filled by BARN's cellular automaton (:func:`_cellular_automaton`,
    initial ``fill`` 0.1–0.4, ``smoothing`` rounds), scaled ×2 from BARN's
    0.15 m cells for a body twice the Jackal's width. The start is near one
    end, the goal near the other, both at any heading; the witness
    (:func:`_room_witness`) runs through two random waypoints, turning while it
    moves, and every cell within d_s + WITNESS_SLACK of the body along it is
    emptied (BARN keeps the worlds a path check passes; here the witness
    certifies one). ``mirror`` reflects the world (y → −y, :func:`mirrored`)."""
    check_se2_parameters("barn", fill=fill, smoothing=smoothing, columns=columns, rows=rows,
                         mirror=mirror)
    rng = _rng(seed)
    length, width = columns * BARN_CELL, rows * BARN_CELL
    walls = _room_walls(0.0, 0.0, length, width)
    step = 5.0 * PATH_STEP
    needed = _safety_distance() + WITNESS_SLACK + 0.5 * step

    def build(rng):
        witness = _room_witness(rng, length, width)
        if not _keeps(WorldSpec(walls=walls), witness):
            return None
        filled = _cellular_automaton(rng, (int(rows), int(columns)), fill, smoothing)
        cells = np.argwhere(filled)
        centres = (cells[:, ::-1] + 0.5) * BARN_CELL
        boxes = np.column_stack([centres, np.zeros(len(cells)),
                                 np.full((len(cells), 2), 0.5 * BARN_CELL)])
        scene = PlanarScene(boxes=boxes)
        near = (obstacle_clearances(scene, densify(witness, step)) < needed).any(axis=0)
        filled[tuple(cells[near].T)] = False
        world = WorldSpec(walls=walls, boxes=_row_boxes(filled, BARN_CELL, "cell"))
        size = "" if (columns, rows) == BARN_GRID else f"_g{int(columns)}x{int(rows)}"
        scenario = _scenario(f"barn_f{fill:.2f}_k{int(smoothing)}{size}_s{seed}",
                             f"a {length:g} × {width:g} m room of {int(filled.sum())} filled "
                             f"{BARN_CELL:g} m cells (BARN's automaton, fill {fill:g}, "
                             f"{int(smoothing)} rounds)", witness[0], witness[-1], world,
                             method, mode, duration)
        return scenario, witness

    scenario, witness = _accepted(build, rng, 50, "barn")
    return _finished(scenario, witness, 0.0, mirror)


FAMILIES = {
    "gap": gap,
    "four_column_gap": four_column_gap,
    "corridor": corridor,
    "junction": junction,
    "random_clutter": random_clutter,
    "moving_crossing": moving_crossing,
    "mixed_world": mixed_world,
    "doorway": doorway,
    "office_floor": office_floor,
    "dense_clutter": dense_clutter,
    "bend": bend,
    "door_then_turn": door_then_turn,
    "half_turn_goal": half_turn_goal,
    "furniture": furniture,
    "multi_door_room": multi_door_room,
    "barn": barn,
}


def _require_known(family: str, params) -> None:
    """Raises ScenarioError naming the parameters ``family`` does not take."""

    allowed = inspect.signature(FAMILIES[family]).parameters
    unknown = sorted(set(params) - set(allowed))
    if unknown:
        raise ScenarioError(f"{family}: unknown parameter(s) {', '.join(unknown)}; allowed: "
                            f"{', '.join(allowed)}")


def generate(family: str, **params) -> Scenario:
    """``FAMILIES[family](**params)``, with unknown parameters reported by name."""
    require_choice("family", family, tuple(FAMILIES))
    _require_known(family, params)
    return FAMILIES[family](**params)


def with_method(scenario: Scenario, method: str) -> Scenario:
    """The same scenario run with another method (other robots keep theirs)."""
    return dataclasses.replace(scenario, method=method).validate()
