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
- ``mixed_world``: the safety campaign's worlds.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from fpm_drake.fpm.parameters import METHOD_I_CIRCLE_RADIUS, ControllerParams
from fpm_drake.fpm.planner import shortest_path
from fpm_drake.fpm.validation import require_choice, require_range, shown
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
