"""Exact SE(2) clearance of the robot's true rectangular body, and a sound
feasibility check over an (x, y, θ) lattice.

The FPM plans with a capsule; the benchmark worlds of issue 30 are judged for
the body itself: the shipped chassis, a 0.4 × 1.0 m rectangle (x front, y
left), keeping the safety distance d_s from every obstacle. Everything here is
exact geometry on the :class:`~fpm_drake.fpm.planar_scene.PlanarScene`'s
circles and oriented rectangles, never a raster of them:

- :func:`body_clearance`: the signed distance from the rectangle at each of
  many poses to the nearest obstacle (rectangle–circle and rectangle–rectangle
  distances in closed form, penetration by the separating axes);
- :func:`path_clearance`: a certified lower bound of the clearance all along
  a pose path (linear in x, y and θ between its poses), from dense samples
  and the clearance's Lipschitz bound (no point of the body moves farther
  than |Δp| + ρ|Δθ|, ρ the body's half-diagonal);
- :func:`lattice_feasible`: whether a path keeping d_s joins a start and a
  goal pose, by connectivity of the lattice states whose exact clearance
  leaves room for the step to the next state. Sound (a "feasible" answer is a
  path that keeps d_s), not complete (a passage with less slack than half a
  lattice step is missed); for small worlds (unit tests, generators' checks).

Imports no Drake and nothing of the controllers: numpy and SciPy only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from fpm_drake.fpm.planar_scene import PlanarScene

BODY_HALF_EXTENTS = (0.2, 0.5)
"""[m] half the true body's extent along the robot's x (front) and y (left):
the shipped chassis, 0.4 × 1.0 m (``fpm_drake/models/wide_robot.urdf``;
``tests/test_se2_worlds.py`` checks it against the parsed model)."""
SAFETY_DISTANCE = 0.3
"""[m] the clearance the benchmark worlds are made feasible for (the
controller's default d_s)."""
PATH_STEP = 0.01
"""[m] the largest displacement of any body point between two samples of
:func:`path_clearance` (the certified bound is then at most half this below
the least sample)."""


def body_reach(half_extents=BODY_HALF_EXTENTS) -> float:
    """[m] the body's half-diagonal ρ: no point of it is farther from its centre."""
    return float(math.hypot(*half_extents))


def _rectangle_point_distance(px, py, hx, hy):
    """Distance from points (in the rectangle's frame) to |x| ≤ hx, |y| ≤ hy; 0 inside."""
    return np.hypot(np.maximum(np.abs(px) - hx, 0.0), np.maximum(np.abs(py) - hy, 0.0))


def _rectangle_circle(x, y, theta, hx, hy, circles):
    """Signed distances (..., n) from rectangles at poses (x, y, θ) (arrays of one
    shape) to circles (n, 3); negative where they overlap (inside the
    rectangle: minus the radius)."""
    c, s = np.cos(theta)[..., None], np.sin(theta)[..., None]
    dx, dy = circles[:, 0] - x[..., None], circles[:, 1] - y[..., None]
    return (_rectangle_point_distance(c * dx + s * dy, -s * dx + c * dy, hx, hy)
            - circles[:, 2])


def _rectangle_rectangle(x, y, theta, hx, hy, boxes):
    """Signed distances (..., m) from rectangles at poses (x, y, θ) (half extents
    hx, hy) to rectangles (m, 5) ``[x, y, yaw, half_x, half_y]``. Apart: the
    least distance of a corner of one to the other (exact for two disjoint
    convex polygons); overlapping: the separating-axis overlap, negated
    (the penetration depth)."""
    bx, by, byaw, bhx, bhy = (boxes[:, k] for k in range(5))
    x, y, theta = x[..., None], y[..., None], theta[..., None]
    dx, dy = bx - x, by - y
    ca, sa = np.cos(theta), np.sin(theta)
    cb, sb = np.cos(byaw), np.sin(byaw)
    phi = byaw - theta  # B's yaw relative to A
    cp, sp = np.abs(np.cos(phi)), np.abs(np.sin(phi))
    # Separating axes: A's x and y, B's x and y.
    a_x, a_y = ca * dx + sa * dy, -sa * dx + ca * dy  # B's centre in A's frame
    b_x, b_y = -(cb * dx + sb * dy), -(-sb * dx + cb * dy)  # A's centre in B's frame
    separation = np.maximum.reduce([
        np.abs(a_x) - hx - (bhx * cp + bhy * sp),
        np.abs(a_y) - hy - (bhx * sp + bhy * cp),
        np.abs(b_x) - bhx - (hx * cp + hy * sp),
        np.abs(b_y) - bhy - (hx * sp + hy * cp),
    ])
    cos_phi, sin_phi = np.cos(phi), np.sin(phi)
    nearest = np.full(np.broadcast(separation).shape, np.inf)
    for sx, sy in ((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)):
        # A's corner in B's frame: A's centre + R(-φ)(sx hx, sy hy).
        ux, uy = sx * hx, sy * hy
        corner_x = b_x + cos_phi * ux + sin_phi * uy
        corner_y = b_y - sin_phi * ux + cos_phi * uy
        nearest = np.minimum(nearest, _rectangle_point_distance(corner_x, corner_y, bhx, bhy))
        # B's corner in A's frame: B's centre + R(φ)(sx bhx, sy bhy).
        vx, vy = sx * bhx, sy * bhy
        corner_x = a_x + cos_phi * vx - sin_phi * vy
        corner_y = a_y + sin_phi * vx + cos_phi * vy
        nearest = np.minimum(nearest, _rectangle_point_distance(corner_x, corner_y, hx, hy))
    return np.where(separation < 0.0, separation, nearest)


def obstacle_clearances(scene: PlanarScene, poses, half_extents=BODY_HALF_EXTENTS
                        ) -> np.ndarray:
    """The signed clearance [m] of the rectangular body at each pose to each
    obstacle of ``scene``: (n, circles + boxes), the circles' columns first.

    ``poses`` is (n, 3) ``[x, y, θ]``; the body is the rectangle |x| ≤
    half_extents[0], |y| ≤ half_extents[1] of the robot frame. Exact: the
    Euclidean distance between the body and the obstacle where they are apart,
    ≤ 0 where they touch or overlap.
    """
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    hx, hy = map(float, half_extents)
    x, y, theta = poses[:, 0], poses[:, 1], poses[:, 2]
    parts = [np.empty((len(poses), 0))]
    if len(scene.circles):
        parts.append(_rectangle_circle(x, y, theta, hx, hy, scene.circles))
    if len(scene.boxes):
        parts.append(_rectangle_rectangle(x, y, theta, hx, hy, scene.boxes))
    return np.concatenate(parts, axis=1)


def body_clearance(scene: PlanarScene, poses, half_extents=BODY_HALF_EXTENTS) -> np.ndarray:
    """The signed clearance [m] of the rectangular body at each pose to the
    nearest obstacle of ``scene`` (:func:`obstacle_clearances`' least); inf
    with no obstacle. ``poses`` is (n, 3) or one pose; returns (n,) (a float
    for one pose).
    """
    poses = np.asarray(poses, dtype=float)
    single = poses.ndim == 1
    each = obstacle_clearances(scene, poses, half_extents)
    clearance = each.min(axis=1, initial=np.inf)
    return float(clearance[0]) if single else clearance


def angle_difference(a, b):
    """b − a wrapped to [−π, π) (the shortest turn from a to b)."""
    return np.remainder(np.asarray(b) - np.asarray(a) + math.pi, 2.0 * math.pi) - math.pi


def displacement(a, b, half_extents=BODY_HALF_EXTENTS, shortest_turn: bool = False):
    """The most any point of the body moves between poses a and b along the
    straight interpolation in (x, y, θ): |Δp| + ρ|Δθ| (an upper bound; exact
    for a pure translation). With ``shortest_turn`` Δθ is wrapped."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    turn = angle_difference(a[..., 2], b[..., 2]) if shortest_turn else b[..., 2] - a[..., 2]
    return (np.hypot(b[..., 0] - a[..., 0], b[..., 1] - a[..., 1])
            + body_reach(half_extents) * np.abs(turn))


def densify(poses, step: float = PATH_STEP, half_extents=BODY_HALF_EXTENTS,
            shortest_turn: bool = False) -> np.ndarray:
    """The pose path (n, 3) sampled so that no body point moves more than
    ``step`` [m] between two samples (:func:`displacement`), its poses kept.
    Headings are interpolated as given (unwrapped), or by the shortest turn
    with ``shortest_turn`` (as OMPL's SE(2) space does)."""
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    if len(poses) < 2:
        return poses.copy()
    a, b = poses[:-1], poses[1:]
    delta = b - a
    if shortest_turn:
        delta[:, 2] = angle_difference(a[:, 2], b[:, 2])
    counts = np.maximum(1, np.ceil(displacement(a, a + delta, half_extents) / step)).astype(int)
    segment = np.repeat(np.arange(len(a)), counts)
    fraction = (np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
                ) / counts[segment]
    dense = a[segment] + fraction[:, None] * delta[segment]
    return np.vstack([dense, poses[-1:]])


@dataclass
class PathClearance:
    """The clearance along a pose path.

    Attributes:
        least_sample: [m] the least clearance at the path's dense samples.
        certified: [m] a lower bound of the clearance at every point of the
            path (samples and what lies between them).
        samples: (k, 3) the dense samples.
        clearances: (k,) their clearances.
    """

    least_sample: float
    certified: float
    samples: np.ndarray
    clearances: np.ndarray


def path_clearance(scene: PlanarScene, poses, half_extents=BODY_HALF_EXTENTS,
                   step: float = PATH_STEP, shortest_turn: bool = False) -> PathClearance:
    """The body's clearance along the pose path (n, 3), linear between poses.

    Samples the path every ``step`` of body-point displacement (:func:`densify`)
    and takes their exact clearances c_k. The clearance changes by at most the
    displacement D between two poses, so between samples k and k+1 it is at
    least (c_k + c_(k+1) − D_k)/2: the least of these is ``certified``.
    """
    samples = densify(poses, step, half_extents, shortest_turn)
    clearances = body_clearance(scene, samples, half_extents)
    if len(samples) < 2:
        least = float(clearances.min())
        return PathClearance(least, least, samples, clearances)
    moved = displacement(samples[:-1], samples[1:], half_extents, shortest_turn)
    between = 0.5 * (clearances[:-1] + clearances[1:] - moved)
    return PathClearance(float(clearances.min()), float(between.min()), samples, clearances)


@dataclass
class LatticeResult:
    """The answer of :func:`lattice_feasible`.

    Attributes:
        feasible: a path keeping the clearance joins start and goal (sound).
        reason: why not, or "" when feasible.
        free_share: the share of lattice states free with the step's margin.
        resolution: [m] the lattice's position step.
        headings: the number of lattice headings over the full turn.
    """

    feasible: bool
    reason: str
    free_share: float
    resolution: float
    headings: int


def _lattice_clearance(scene: PlanarScene, xs, ys, thetas, half_extents, needed: float
                       ) -> np.ndarray:
    """The exact clearance (K, ny, nx) of the body at every lattice state,
    computed only where an obstacle can come within ``needed`` (inf elsewhere:
    at least ``needed``)."""
    hx, hy = half_extents
    reach = body_reach(half_extents) + needed
    field = np.full((len(thetas), len(ys), len(xs)), np.inf, dtype=np.float32)
    resolution = xs[1] - xs[0] if len(xs) > 1 else 1.0
    obstacles = [("circle", c, (c[0] - c[2], c[0] + c[2], c[1] - c[2], c[1] + c[2]))
                 for c in scene.circles]
    for b in scene.boxes:
        cos, sin = abs(math.cos(b[2])), abs(math.sin(b[2]))
        ex, ey = cos * b[3] + sin * b[4], sin * b[3] + cos * b[4]
        obstacles.append(("box", b, (b[0] - ex, b[0] + ex, b[1] - ey, b[1] + ey)))
    theta = np.asarray(thetas)[:, None, None]
    for kind, shape, (x0, x1, y0, y1) in obstacles:
        j0 = max(0, int(math.floor((x0 - reach - xs[0]) / resolution)))
        j1 = min(len(xs), int(math.ceil((x1 + reach - xs[0]) / resolution)) + 1)
        i0 = max(0, int(math.floor((y0 - reach - ys[0]) / resolution)))
        i1 = min(len(ys), int(math.ceil((y1 + reach - ys[0]) / resolution)) + 1)
        if j0 >= j1 or i0 >= i1:
            continue
        gx, gy = np.meshgrid(xs[j0:j1], ys[i0:i1])
        shape_k = np.broadcast_shapes(theta.shape, gx[None].shape)
        x, y = np.broadcast_to(gx[None], shape_k), np.broadcast_to(gy[None], shape_k)
        t = np.broadcast_to(theta, shape_k)
        if kind == "circle":
            c = _rectangle_circle(x, y, t, hx, hy, shape[None])[..., 0]
        else:
            c = _rectangle_rectangle(x, y, t, hx, hy, shape[None])[..., 0]
        window = field[:, i0:i1, j0:j1]
        np.minimum(window, c.astype(np.float32), out=window)
    return field


def lattice_feasible(scene: PlanarScene, start, goal, clearance: float = SAFETY_DISTANCE,
                     half_extents=BODY_HALF_EXTENTS, resolution: float = 0.04,
                     headings: int = 128, bounds=None, margin: float = 1.0) -> LatticeResult:
    """Whether the body can move from ``start`` to ``goal`` (poses x, y, θ)
    keeping ``clearance`` [m] from every obstacle, by a search over the lattice
    of positions ``resolution`` [m] apart and ``headings`` evenly spaced
    headings (0 among them).

    A lattice state is free when its exact clearance (:func:`body_clearance`)
    is at least ``clearance`` plus half the largest step to a neighbour
    (resolution, or ρ·2π/headings): then the straight move to a free
    neighbour keeps ``clearance`` all along. Free states are joined to their
    six neighbours (±x, ±y, ±θ, θ wrapping round); start and goal join the
    lattice through a nearby free state by a move checked with
    :func:`path_clearance`. Feasible when both land in one component.

    Sound, not complete: "feasible" means such a path exists; a passage whose
    slack is below the margin may be missed. ``bounds`` ((x0, y0), (x1, y1))
    limits the search (default: the obstacles, start and goal, plus
    ``margin`` [m]).
    """
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    step_turn = 2.0 * math.pi / headings
    needed = clearance + 0.5 * max(resolution, body_reach(half_extents) * step_turn)
    if bounds is None:
        points = np.vstack([scene.extent().reshape(-1, 2), start[None, :2], goal[None, :2]])
        low, high = points.min(axis=0) - margin, points.max(axis=0) + margin
    else:
        low, high = np.asarray(bounds[0], dtype=float), np.asarray(bounds[1], dtype=float)
    # The lattice holds the start's position, so that start and goal
    # positions on round coordinates (the generators') are lattice points.
    j_low = math.floor((low[0] - start[0]) / resolution)
    i_low = math.floor((low[1] - start[1]) / resolution)
    xs = start[0] + resolution * np.arange(j_low, math.ceil((high[0] - start[0]) / resolution)
                                           + 1)
    ys = start[1] + resolution * np.arange(i_low, math.ceil((high[1] - start[1]) / resolution)
                                           + 1)
    thetas = -math.pi + step_turn * np.arange(headings)
    field = _lattice_clearance(scene, xs, ys, thetas, half_extents, needed)
    free = field >= needed
    structure = ndimage.generate_binary_structure(3, 1)
    labels, count = ndimage.label(free, structure)
    # θ wraps round: a component on the last heading layer and one on the first
    # at the same position are one.
    parent = np.arange(count + 1)

    def root(label):
        while parent[label] != label:
            parent[label] = parent[parent[label]]
            label = parent[label]
        return label

    joined = free[0] & free[-1]
    for a, b in set(zip(labels[0][joined].tolist(), labels[-1][joined].tolist())):
        ra, rb = root(a), root(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    share = float(np.count_nonzero(free) / free.size)

    def attach(pose):
        """The component of a free lattice state the pose reaches, or None."""
        j = (pose[0] - xs[0]) / resolution
        i = (pose[1] - ys[0]) / resolution
        k = (pose[2] + math.pi) / step_turn
        candidates = []
        for jj in {math.floor(j), math.ceil(j)}:
            for ii in {math.floor(i), math.ceil(i)}:
                for kk in {math.floor(k), math.ceil(k)}:
                    kk %= headings
                    if 0 <= ii < len(ys) and 0 <= jj < len(xs) and free[kk, ii, jj]:
                        candidates.append((ii, jj, kk))
        for ii, jj, kk in candidates:
            state = np.array([xs[jj], ys[ii], pose[2] + angle_difference(pose[2], thetas[kk])])
            if path_clearance(scene, [pose, state], half_extents).certified >= clearance:
                return root(labels[kk, ii, jj])
        return None

    found = {}
    for where, pose in (("start", start), ("goal", goal)):
        found[where] = attach(pose)
        if found[where] is None:
            return LatticeResult(False, f"the {where} pose reaches no free lattice state",
                                 share, resolution, headings)
    if found["start"] != found["goal"]:
        return LatticeResult(False, "no lattice path joins start and goal", share, resolution,
                             headings)
    return LatticeResult(True, "", share, resolution, headings)
