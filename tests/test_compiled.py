"""The compiled kernels (``fpm_drake.fpm._core``, src/fpm_core/) give their
numpy reference's results bit for bit, and the backend switch is wired.

Each kernel is run on random cases, degenerate ones among them (no obstacles,
a hundred, obstacles touching or inside the capsule, coincident points, on the
axes, at the sensing range; inf, NaN and negative ranges; a circle capsule,
the smallest radius and asymmetric ones; odd grid sizes; the goal at the
robot; ties in defuzzification; every state of passage alignment), and the
twin's result must be identical to the reference's: the same types, every
float the same bits (NaN equals NaN), none of them had by falling back to the
reference. No tolerance is needed: numpy's float64 ufuncs call the C
library's functions on this platform, as the kernels do
(``test_numpy_uses_the_c_library`` names the function where a numpy differs),
and ``math.hypot``, which differs, is computed in Python for both.

``FPM_DRAKE_EQUALITY_CASES`` sets the number of cases per kernel (default
10 000, drawn with a fixed seed). A failure names the case:
``cases(kernel, count)[index]`` rebuilds it.
"""

import copy
import ctypes
import ctypes.util
import dataclasses
import functools
import inspect
import json
import math
import os
import struct
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from fpm_drake.fpm import (
    backend,
    guidance_step,
    kinematics,
    passage,
    planar_scene,
    rotational,
    safety,
    step,
    tracking,
    translational,
    wheel_step,
)
from fpm_drake.fpm import capsule as capsule_module
from fpm_drake.fpm.capsule import Capsule, capsule_signed_distance
from fpm_drake.fpm.directions import direction_grid
from fpm_drake.fpm.guidance_step import _turn_backs
from fpm_drake.fpm.heading_plan import HEADING_BINS
from fpm_drake.fpm.kinematics import TrackingLaw, forward_kinematics, wheel_jacobian
from fpm_drake.fpm.parameters import (
    FpmParams,
    GuidanceParams,
    OmniWheelParams,
    PassageParams,
    RotationalParams,
    SafetyParams,
    TrackingParams,
    TranslationalParams,
    WheelLayout,
)
from fpm_drake.fpm.passage import AlignmentState
from fpm_drake.fpm.planner import evidence, path_following
from fpm_drake.fpm.planner.grid import GridSpec, clearance_map
from fpm_drake.fpm.planner.path_following import Polyline
from fpm_drake.fpm.se2 import PosePath, footprint_for, route, validity
from fpm_drake.fpm.se2.state_space import axis_cells, cos_sin
from fpm_drake.fpm.step import ControllerMemory, observe_scene
from fpm_drake.fpm.tracking import Tracks

try:
    from fpm_drake.fpm import _compiled
except ImportError as error:
    _compiled, WHY_NOT = None, str(error)
else:
    WHY_NOT = ""

pytestmark = pytest.mark.fast  # but the closed-loop case below, also marked slow

needs_core = pytest.mark.skipif(
    _compiled is None,
    reason=f"the compiled core is not built ({WHY_NOT}): pip install -e . with a C++ compiler")

CASES = int(os.environ.get("FPM_DRAKE_EQUALITY_CASES", "10000"))


# --- identity --------------------------------------------------------------

def _bits(x: float) -> bytes:
    return b"nan" if math.isnan(x) else struct.pack("<d", x)


def assert_identical(expected, actual, where="result"):
    """The same types and values, every float the same bits (NaNs equal)."""
    assert type(actual) is type(expected), f"{where}: {type(actual)} != {type(expected)}"
    if dataclasses.is_dataclass(expected):
        for f in dataclasses.fields(expected):
            assert_identical(getattr(expected, f.name), getattr(actual, f.name),
                             f"{where}.{f.name}")
    elif isinstance(expected, np.ndarray):
        assert (actual.dtype, actual.shape) == (expected.dtype, expected.shape), where
        if expected.dtype.kind == "f":
            same = expected.view(np.uint64) == actual.view(np.uint64)
            same |= np.isnan(expected) & np.isnan(actual)
            bad = np.flatnonzero(~same)
            assert not len(bad), (f"{where}: {len(bad)} of {expected.size} differ, first at "
                                  f"{bad[0]}: {expected.flat[bad[0]]!r} != {actual.flat[bad[0]]!r}")
        else:
            assert np.array_equal(expected, actual), where
    elif isinstance(expected, float):
        assert _bits(actual) == _bits(expected), f"{where}: {actual!r} != {expected!r}"
    elif isinstance(expected, (tuple, list)):
        assert len(actual) == len(expected), where
        for i, (e, a) in enumerate(zip(expected, actual)):
            assert_identical(e, a, f"{where}[{i}]")
    else:
        assert actual == expected, f"{where}: {actual!r} != {expected!r}"


def outcome(function, *args):
    """The function's result, or the type and text of what it raised."""
    try:
        return function(*args)
    except Exception as error:  # noqa: BLE001 - compared, not swallowed
        return ("raised", type(error).__name__, str(error))


# --- random cases ----------------------------------------------------------
# One generator per kernel with a fixed seed; what varies per obstacle or per
# beam is drawn for the whole batch at once (numpy arrays, sliced per case).
# Parameter sets and capsules come from pools: building and validating an
# FpmParams costs more than the decision it is for.

SEED = 31


def _pick(rng, options, weights=None):
    """One of ``options`` (with ``weights``), for the pools."""
    p = None if weights is None else np.asarray(weights, float) / np.sum(weights)
    return options[int(rng.choice(len(options), p=p))]


def _picks(rng, options, size, weights=None) -> list:
    """``size`` draws from ``options`` (with ``weights``), as Python objects."""
    p = None if weights is None else np.asarray(weights, float) / np.sum(weights)
    return [options[i] for i in rng.choice(len(options), size=size, p=p)]


def random_capsule(rng) -> Capsule:
    kind = rng.integers(7)
    if kind == 0:
        return Capsule()  # the paper's
    if kind == 1:
        return Capsule.circle(float(_pick(rng, [0.3, 0.6, 0.05])))  # CL = CR = 0
    if kind == 2:
        return Capsule(0.25, 0.6, 0.1)  # asymmetric (an arm held out)
    if kind == 3:
        return Capsule(0.2, 0.0, float(rng.uniform(0.1, 0.8)))  # one-sided
    if kind == 4:
        # Ca = 0 is not a capsule (Capsule rejects it): the smallest radius instead.
        return Capsule(1e-9, float(_pick(rng, [0.0, 0.3])), float(_pick(rng, [0.0, 0.3])))
    return Capsule(float(rng.uniform(0.05, 0.5)), float(rng.uniform(0.0, 0.8)),
                   float(rng.uniform(0.0, 0.8)))


def random_params(rng) -> FpmParams:
    v_max = 0.5
    t = TranslationalParams(
        sensing_range=_pick(rng, [4.0, 2.0, 6.0]),
        safety_distance=_pick(rng, [0.3, 0.0, 0.1, 0.5], [4, 1, 1, 1]),
        epsilon=_pick(rng, [1.0, 0.5, 3.0]), eta=_pick(rng, [0.2, 0.0, 0.5]),
        v_max=v_max, v_min=_pick(rng, [0.0, 0.05], [3, 1]),
        hysteresis=_pick(rng, [0.1, 0.0, 0.5]),
        approach_radius=_pick(rng, [1.0, 0.0, 3.0]),
        approach_deceleration=_pick(rng, [0.5, 0.0, 2.0]),
        recede_speed=_pick(rng, [0.1, 0.0], [3, 1]),
        travel=_pick(rng, [0.5, 0.0, 0.05, 2.0, 10.0], [4, 2, 1, 1, 1]))
    r = RotationalParams(
        enabled=bool(rng.random() < 0.9), alpha=_pick(rng, [0.0, 1.0, 8.0]),
        window_half_width=_pick(rng, [math.radians(10.0), 0.0, 0.01, 0.5, math.pi / 2],
                                [4, 1, 1, 1, 1]),
        omega_max=1.0, omega_min=_pick(rng, [0.05, 0.0]), omega_gain=_pick(rng, [2.0, 0.5]),
        heading_deadband=_pick(rng, [0.005, 0.0, 0.2]), hysteresis=_pick(rng, [0.2, 0.0, 1.0]),
        goal_heading_radius=_pick(rng, [1.0, 0.3, 3.0]),
        front_back_symmetric=bool(rng.random() < 0.7),
        goal_snap_radius=_pick(rng, [0.3, 0.0, 1.0]))
    p = PassageParams(
        enabled=bool(rng.random() < 0.9), enter_gain=_pick(rng, [0.1, 0.01, 0.5]),
        margin=_pick(rng, [0.05, 0.0, 0.2]), exit_margin=_pick(rng, [0.05, 0.0, 0.2]),
        slack=_pick(rng, [0.1, 0.0]), min_travel=_pick(rng, [0.5, 0.0, 2.0]),
        num_headings=_pick(rng, [36, 40, 72]), horizon=_pick(rng, [2.5, 1.0, 5.0]))
    return FpmParams(
        capsule=random_capsule(rng),
        num_directions=_pick(rng, [360, 36, 90, 361, 720, 37], [6, 1, 1, 2, 1, 1]),
        translational=t, rotational=r, passage=p,
        control_period=_pick(rng, [0.05, 0.1]))


@functools.cache
def _pool(kind: str) -> tuple:
    rng = np.random.default_rng([SEED, 1000 + len(kind)])
    if kind == "params":
        return tuple(random_params(rng) for _ in range(400))
    return tuple(random_capsule(rng) for _ in range(200))


def pooled(rng, kind: str, size: int) -> list:
    """``size`` parameter sets (``kind`` "params") or capsules ("capsules")."""
    pool = _pool(kind)
    return [pool[i] for i in rng.integers(len(pool), size=size)]


def obstacle_sets(rng, n_directions, sensing_range, counts=None) -> list:
    """One (p_RQ (n, 2), radii (n,)) per case: circles and scan points,
    degenerate ones too (touching or inside the capsule, on the sensing
    range or a hair either side, a wall's returns in a row, on the grid's
    directions, on the axes with either zero, coincident, radius 0)."""
    size = len(n_directions)
    if counts is None:
        counts = np.array(_picks(rng, [0, 1, 2, 3, 6, 10, 20, 100], size,
                                 [2, 2, 2, 2, 3, 3, 2, 1]), dtype=np.int64)
    counts = np.asarray(counts, dtype=np.int64)
    ends = np.cumsum(counts)
    starts = ends - counts
    owner = np.repeat(np.arange(size), counts)
    total = int(ends[-1]) if size else 0
    a = np.broadcast_to(np.asarray(sensing_range, float), size)[owner]
    n = np.asarray(n_directions, dtype=np.int64)[owner]
    kind = rng.integers(5, size=size)[owner]
    u = rng.random(total)
    distance = np.select(
        [kind == 0, kind == 1, kind == 2],
        [1.5 * a * u,  # anywhere, some out of range
         1.2 * u,  # near: touching or inside the capsule
         a + rng.choice([0.0, 1e-12, -1e-12, 1e-3, -1e-3], total)],  # on the range
        0.3 + (a - 0.3) * u)
    bearing = rng.uniform(-np.pi, np.pi, total)
    snapped = rng.random(total) < 0.2  # on grid directions (the axes among them)
    low = (-n) // 2
    step = low + np.floor(rng.random(total) * (n // 2 - low))
    bearing = np.where(snapped, step * (2.0 * np.pi / n), bearing)
    p = np.column_stack([distance * np.cos(bearing), distance * np.sin(bearing)])
    wall = (rng.random(size) < 0.2)[owner]  # a wall: its scan returns in a row
    along = (np.arange(total) - starts[owner]) / np.maximum(counts[owner] - 1, 1)
    p[wall, 0] = rng.uniform(-2.0, 2.0, size)[owner][wall]
    p[wall, 1] = (4.0 * along - 2.0)[wall]
    zeroed = (rng.random(size) < 0.2)[owner] & (rng.random(total) < 0.3)
    axis = rng.integers(2, size=size)[owner]
    p[zeroed, axis[zeroed]] = np.array(_picks(rng, [0.0, -0.0], size))[owner][zeroed]
    coincident = ((rng.random(size) < 0.2) & (counts > 1))[owner] & (rng.random(total) < 0.4)
    chosen = (starts + np.floor(rng.random(size) * counts).astype(np.int64))[owner]
    p[coincident] = p[chosen[coincident]]
    radii = rng.uniform(0.0, 0.5, total)
    radii[rng.random(total) < np.array(_picks(rng, [0.0, 0.5, 1.0], size))[owner]] = 0.0
    return [(p[s:e], radii[s:e]) for s, e in zip(starts, ends)]


def goals(rng, n_directions) -> np.ndarray:
    """(cases, 2) goals in the robot frame: at the robot (μ_g = 0, every
    direction tied), within the snap or approach radius, half-way between two
    grid directions (a tie), on an axis, anywhere."""
    n = np.asarray(n_directions, dtype=np.int64)
    size = len(n)
    kind = rng.integers(7, size=size)
    normal = rng.normal(size=(size, 2))
    goal = normal * rng.uniform(0.5, 6.0, size)[:, None]
    near = normal * rng.uniform(0.01, 0.5, size)[:, None]
    between = (rng.integers(0, n) + 0.5) * (2.0 * np.pi / n) - np.pi
    tie = rng.uniform(1.0, 8.0, size)[:, None] * np.column_stack([np.cos(between),
                                                                   np.sin(between)])
    on_axis = np.column_stack([_picks(rng, [3.0, -3.0, 0.0], size),
                               _picks(rng, [0.0, 2.0, -0.0], size)])
    goal[kind == 1], goal[kind == 2], goal[kind == 3] = \
        near[kind == 1], tie[kind == 2], on_axis[kind == 3]
    goal[kind == 0] = 0.0
    return goal


def range_sets(rng, n_directions, sensing_range=4.0) -> list:
    """One range profile per case (N values): constant (symmetric PMFs), all
    +inf (nothing), NaN (blackout) or 0 (touching), close, anywhere; with
    +inf, NaN, −inf, negative and ±0 beams sprinkled in."""
    n = np.asarray(n_directions, dtype=np.int64)
    size, width = len(n), int(n.max())
    a = np.broadcast_to(np.asarray(sensing_range, float), size)[:, None]
    kind = rng.integers(7, size=size)[:, None]
    u = rng.random((size, width))
    ranges = np.select(
        [kind == 0, kind == 1, kind == 2],
        [rng.uniform(0.0, 5.0, size)[:, None],
         np.array(_picks(rng, [np.inf, np.nan, 0.0], size))[:, None],
         0.8 * u],
        0.2 + (1.5 * a - 0.2) * u)
    special = ((rng.random(size) < 0.6)[:, None]
               & (rng.random((size, width)) < rng.uniform(0.0, 0.6, size)[:, None]))
    values = np.array([np.inf, np.nan, -np.inf, -1.0, 0.0, -0.0])
    ranges[special] = values[rng.integers(len(values), size=int(special.sum()))]
    return [ranges[i, :n[i]] for i in range(size)]


def mirrored(p, radii):
    """The obstacles with their mirror images across the x-axis (a symmetric
    scene: ties between ±ψ)."""
    return np.vstack([p, p * [1.0, -1.0]]), np.concatenate([radii, radii])


def gap_obstacles(params, goal, turn, ahead, width_share, r, extra):
    """Two obstacles across a passage ahead that the narrow outline takes and
    the capsule at its heading may not, and the ``extra`` ones."""
    c = params.capsule
    width = (2.0 * c.radius + width_share * (2.0 * c.reach + 0.4 - 2.0 * c.radius)
             + 2.0 * params.translational.safety_distance)
    bearing = math.atan2(goal[1], goal[0]) + turn
    along = np.array([math.cos(bearing), math.sin(bearing)])
    across = np.array([-along[1], along[0]])
    p = np.array([ahead * along + (0.5 * width + r) * across,
                  ahead * along - (0.5 * width + r) * across])
    return np.vstack([p, extra[0]]), np.concatenate([[r, r], extra[1]])


def _n(params) -> np.ndarray:
    return np.array([p.num_directions for p in params])


def _sensing(params) -> np.ndarray:
    return np.array([p.translational.sensing_range for p in params])


def _translational_cases(rng, count):
    params = pooled(rng, "params", count)
    obstacles = obstacle_sets(rng, _n(params), _sensing(params))
    goal = goals(rng, _n(params))
    mirror = rng.random(count) < 0.2
    previous = _picks(rng, [None, math.nan, math.inf, "any"], count, [3, 1, 1, 5])
    anywhere = rng.uniform(-4.0, 4.0, count).tolist()
    narrow, for_ever = (rng.random(count) < 0.5).tolist(), (rng.random(count) < 0.2).tolist()
    out = []
    for i in range(count):
        (p, radii), g = obstacles[i], goal[i]
        if mirror[i]:
            p, radii = mirrored(p, radii)
            g = np.array([g[0], 0.0])
        out.append((params[i], p, radii, g, anywhere[i] if previous[i] == "any" else previous[i],
                    narrow[i], for_ever[i]))
    return out


def _obstacle_pmfs_cases(rng, count):
    n = np.array(_picks(rng, [360, 36, 361, 720], count))
    obstacles = obstacle_sets(rng, n, 4.0)
    capsules = pooled(rng, "capsules", 3 * count)
    k = rng.integers(1, 4, size=count)
    safety = _picks(rng, [0.3, 0.0, 0.1], count)
    sensing = _picks(rng, [4.0, 1.0], count)
    travel = _picks(rng, [math.inf, 0.0, 0.05, 0.5, 3.0], count)
    return [(direction_grid(int(n[i])), tuple(capsules[3 * i:3 * i + k[i]]), *obstacles[i],
             safety[i], sensing[i], travel[i]) for i in range(count)]


def _swept_clearance_cases(rng, count):
    obstacles = obstacle_sets(rng, np.full(count, 360), 4.0)
    capsules = pooled(rng, "capsules", count)
    sizes = rng.integers(1, 41, size=count)
    headings = rng.uniform(-4.0, 4.0, int(sizes.sum()))
    special = rng.random(len(headings)) < 0.1
    headings[special] = np.array(_picks(rng, [math.nan, math.pi, 0.0], int(special.sum())))
    ends = np.cumsum(sizes)
    direction = rng.uniform(-4.0, 4.0, count).tolist()
    travel = _picks(rng, [math.inf, 0.0, 0.3, 2.5], count)
    exact = _picks(rng, [math.inf, 0.31, 0.41, 0.0], count)
    return [(capsules[i], *obstacles[i], headings[ends[i] - sizes[i]:ends[i]], direction[i],
             travel[i], exact[i]) for i in range(count)]


def _align_cases(rng, count):
    params = pooled(rng, "params", count)
    goal = goals(rng, _n(params))
    gap = rng.random(count) < 0.6
    extra = obstacle_sets(rng, _n(params), _sensing(params),
                          np.where(gap, rng.integers(0, 6, size=count),
                                   _picks(rng, [0, 1, 2, 3, 6, 10, 20, 100], count,
                                          [2, 2, 2, 2, 3, 3, 2, 1])))
    turn, ahead = rng.uniform(-1.2, 1.2, count), rng.uniform(0.6, 3.0, count)
    width_share, r = rng.random(count), rng.uniform(0.0, 0.3, count)
    best = rng.uniform(0.0, 1.0, count)
    source = rng.integers(3, size=count)
    usual_kind = rng.random(count) < 0.5
    usual_any = rng.uniform(-math.pi, math.pi, count)
    aligning = (rng.random(count) < 0.5).tolist()
    side = _picks(rng, [0, 1, -1], count)
    narrow_direction = np.where(rng.random(count) < 0.5, math.nan,
                                rng.uniform(-math.pi, math.pi, count)).tolist()
    travelled = np.array(_picks(rng, [0.0, "any", 5.0], count), dtype=object)
    travelled[travelled == "any"] = rng.uniform(0.0, 1.0, int((travelled == "any").sum()))
    out = []
    for i in range(count):
        g = goal[i]
        if gap[i]:
            p, radii = gap_obstacles(params[i], g, turn[i], ahead[i], width_share[i],
                                     float(r[i]), extra[i])
        else:
            p, radii = extra[i]
        mu_goal = mu_narrow = None
        current_best = float(best[i])
        if source[i] == 1:  # as decide hands them on
            decision = translational.translational_decision.reference(params[i], p, radii, g,
                                                                     None, True)
            mu_goal, mu_narrow = decision.mu_goal, decision.mu_obstacle_narrow
            current_best = float(decision.mu_mix.max())
        elif source[i] == 2:  # any grades, with ties
            size = params[i].num_directions
            mu_goal = np.round(rng.uniform(0.0, 1.0, size), 1)
            mu_narrow = np.round(rng.uniform(0.0, 1.0, size), 1)
        usual = (rotational.desired_heading(g, 0.0, 1.0) if usual_kind[i]
                 else float(usual_any[i]))
        state = AlignmentState(aligning[i], side[i], narrow_direction[i], float(travelled[i]))
        out.append((params[i], p, radii, g, usual, current_best, state, mu_goal, mu_narrow))
    return out


def _rotational_cases(rng, count):
    params = pooled(rng, "params", count)
    n = _n(params)
    ranges = range_sets(rng, n, _sensing(params))
    goal = goals(rng, n)
    heading = rng.uniform(-4.0, 4.0, count).tolist()
    previous = _picks(rng, [None, math.nan, "any"], count, [3, 1, 6])
    previous_any = rng.uniform(-4.0, 4.0, count).tolist()
    aligned = np.where(rng.random(count) < 0.25, rng.uniform(-math.pi, math.pi, count),
                       math.nan).tolist()
    turning = _picks(rng, [0.0, 1.0, -1.0, 0.3], count)
    return [(params[i], ranges[i], goal[i], heading[i],
             previous_any[i] if previous[i] == "any" else previous[i],
             None if math.isnan(aligned[i]) else aligned[i], turning[i]) for i in range(count)]


def _grid_sizes(rng, count):
    return np.array(_picks(rng, [360, 36, 361], count))


def _sector_clearance_cases(rng, count):
    ranges = range_sets(rng, _grid_sizes(rng, count))
    capsules = pooled(rng, "capsules", count)
    direction = np.where(rng.random(count) < 0.7, rng.uniform(-4.0, 4.0, count),
                         np.array(_picks(rng, [100.0, -math.pi, math.pi], count))).tolist()
    half_width = _picks(rng, [math.pi / 3, 0.0, 0.01, 1.5, 3.0, 7.0], count)
    return [(capsules[i], ranges[i], direction[i], half_width[i]) for i in range(count)]


def _scan_returns_cases(rng, count):
    ranges = range_sets(rng, _grid_sizes(rng, count))
    capsules = pooled(rng, "capsules", count)
    return [(capsules[i], ranges[i]) for i in range(count)]


def _motion_allowed_cases(rng, count):
    ranges = range_sets(rng, _grid_sizes(rng, count))
    capsules = pooled(rng, "capsules", count)
    scale = _picks(rng, [1.0, 0.3, 0.1], count)
    stop = {value: SafetyParams(stop_clearance=value) for value in (0.05, 0.0, 0.2)}
    stop_clearance = _picks(rng, [0.05, 0.0, 0.2], count)
    rotation = np.select([rng.random(count) < 1 / 3, rng.random(count) < 0.5],
                         [0.0, rng.uniform(-0.3, 0.3, count)],
                         rng.uniform(-3.0, 3.0, count)).tolist()
    translation = (rng.uniform(-0.1, 0.1, (count, 2))
                   * np.array(_picks(rng, [0.0, 1.0, 0.1], count))[:, None]).tolist()
    with_returns = rng.random(count) < 0.5
    out = []
    for i in range(count):
        r = ranges[i] * scale[i]
        returns = safety.scan_returns.reference(capsules[i], r) if with_returns[i] else None
        out.append((capsules[i], r, stop[stop_clearance[i]], rotation[i], tuple(translation[i]),
                    returns))
    return out


@functools.cache
def _maps() -> tuple:
    """(GridSpec, clearance map) pairs: random occupied cells, none, a wall
    with a door; 5, 10 and 20 cm cells."""
    rng = np.random.default_rng([SEED, 2000])
    maps = []
    for index in range(24):
        resolution = (0.05, 0.1, 0.2)[index % 3]
        grid = GridSpec((float(rng.uniform(-6.0, -3.0)), float(rng.uniform(-6.0, -3.0))),
                        resolution, (int(10.0 / resolution), int(12.0 / resolution)))
        occupied = rng.random(grid.shape) < (0.0, 0.002, 0.01, 0.03)[index % 4]
        if index % 5 == 0:  # a wall across, with a door
            column = grid.shape[1] // 2
            occupied[:, column] = True
            occupied[grid.shape[0] // 2:grid.shape[0] // 2 + int(0.8 / resolution), column] = False
        maps.append((grid, clearance_map(occupied, resolution)))
    return tuple(maps)


def _carrot_cases(rng, count):
    maps = _maps()
    out = []
    for _ in range(count):
        points = np.cumsum(rng.normal(0.0, _pick(rng, [0.3, 0.05, 1.0]), (int(_pick(
            rng, [2, 3, 5, 12, 40, 1], [2, 2, 3, 3, 1, 1])), 2)), axis=0)
        if rng.random() < 0.3:  # repeated points: zero-length segments
            points = np.repeat(points, rng.integers(1, 3, len(points)), axis=0)
        if rng.random() < 0.1:  # along an axis, on whole cells
            points[:, 1] = 0.0
            points[:, 0] = np.round(points[:, 0], 1)
        kind = rng.integers(4)
        if kind == 0:  # on a path point
            position = points[rng.integers(len(points))].copy()
        elif kind == 1:  # beside the path
            position = points[rng.integers(len(points))] + rng.normal(0.0, 0.3, 2)
        elif kind == 2:  # far off
            position = rng.uniform(-8.0, 8.0, 2)
        else:  # past an end
            position = points[-1] + rng.normal(0.0, 0.05, 2)
        lookahead = _pick(rng, [1.5, 0.5, 3.0, 0.05, 0.0, -0.3], [4, 2, 1, 1, 1, 1])
        sighted = rng.random()
        grid, clearance = maps[rng.integers(len(maps))]
        if rng.random() < 0.3:  # round the wall's door: a sight that cuts the corner
            grid, clearance = maps[5 * rng.integers(5)]
            door = grid.point(grid.shape[0] // 2, grid.shape[1] // 2) + (0.0, 0.4)
            points = door + np.array([[-2.0, -1.5], [-0.4, 0.0], [0.4, 0.0], [2.0, 1.5]])
            points += rng.normal(0.0, 0.1, points.shape)
            position = points[0] + rng.uniform(0.0, 1.0) * (points[1] - points[0])
            sighted = 0.0
        if sighted < 0.7:
            args = (clearance, grid, _pick(rng, [0.3, 0.0, 0.6, 1.0]))
        elif sighted < 0.8:
            args = (None, grid, 0.3)  # a grid, no map: the grid's steps
        else:
            args = (None, None, 0.0)  # the path's own steps
        path = Polyline.of(points) if rng.random() < 0.8 else points
        out.append((path, position, lookahead, *args))
    return out


def _tracking_params(rng) -> list:
    return [TrackingParams(gate=_pick(rng, [0.5, 0.1, 1.0]), max_speed=_pick(rng, [3.0, 0.5]),
                           alpha=_pick(rng, [0.3, 1.0, 0.05]), beta=_pick(rng, [0.05, 1.0]),
                           forget_after=_pick(rng, [0.6, 0.05, 2.0])) for _ in range(20)]


def _update_tracks_cases(rng, count):
    pool = _tracking_params(rng)
    out = []
    for _ in range(count):
        n = int(_pick(rng, [0, 1, 3, 8, 15]))
        last_seen = 10.0 - rng.choice([0.0, 0.05, 0.1, 0.5, 1.0], n)
        tracks = Tracks(np.arange(n) * 2 + 3, rng.uniform(-5.0, 5.0, (n, 2)),
                        rng.normal(0.0, 0.5, (n, 2)) * (rng.random((n, 1)) < 0.7),
                        rng.uniform(0.0, 0.6, n), last_seen, rng.integers(1, 8, n),
                        2 * n + 3, rng.random(n) < 0.3,
                        _pick(rng, [None, 10.0, 9.95]))  # None: the latest last_seen
        t = tracks.stamp + _pick(rng, [0.05, 0.0, 0.1, 1.0, 5.0], [5, 1, 1, 1, 1])
        # Detections: of tracks (where coasted to, with noise), new ones, a
        # coincident pair, NaN.
        seen = tracks.position[rng.random(n) < 0.7] + (t - tracks.stamp) * 0.0
        m_new = int(_pick(rng, [0, 1, 3]))
        centres = np.vstack([seen + rng.normal(0.0, _pick(rng, [0.05, 0.3, 0.0]), seen.shape),
                             rng.uniform(-5.0, 5.0, (m_new, 2))])
        if len(centres) > 1 and rng.random() < 0.2:
            centres[1] = centres[0]
        if len(centres) and rng.random() < 0.05:
            centres[0, rng.integers(2)] = math.nan
        order = rng.permutation(len(centres))
        centres = centres[order]
        radii = rng.uniform(0.0, 0.6, len(centres))
        agent = None if rng.random() < 0.5 else rng.random(len(centres)) < 0.3
        out.append((tracks, centres, radii, t, pool[rng.integers(len(pool))], agent))
    return out


def _scenes(rng, count) -> list:
    """Planar scenes with 0-40 circles and 0-40 rectangles (both sides of the
    windowed casts' 20), some movable, some axis-aligned (rays parallel to a
    slab), and a pose: free, inside a shape, or on a rectangle's outline."""
    out = []
    for _ in range(count):
        n_c = int(_pick(rng, [0, 1, 4, 12, 25, 40], [2, 2, 3, 2, 1, 1]))
        n_b = int(_pick(rng, [0, 1, 3, 8, 22, 40], [2, 2, 3, 2, 1, 1]))
        circles = np.column_stack([rng.uniform(-6.0, 6.0, (n_c, 2)),
                                   rng.uniform(0.05, 0.8, n_c)])
        yaw = np.where(rng.random(n_b) < 0.3, _picks(rng, [0.0, math.pi / 2, -math.pi], n_b),
                       rng.uniform(-math.pi, math.pi, n_b))
        boxes = np.column_stack([rng.uniform(-6.0, 6.0, (n_b, 2)), yaw,
                                 rng.uniform(0.02, 2.0, (n_b, 2))])
        scene = planar_scene.PlanarScene(circles, boxes, rng.random(n_b) < 0.4)
        where = rng.random()
        X_WR = np.array([*rng.uniform(-4.0, 4.0, 2), rng.uniform(-7.0, 7.0)])
        if where < 0.1 and n_c:  # inside a circle
            X_WR[:2] = circles[0, :2] + 0.5 * circles[0, 2] * rng.uniform(-1.0, 1.0, 2)
        elif where < 0.2 and n_b:  # inside a rectangle, or on its outline
            box = boxes[0]
            local = box[3:] * (np.sign(rng.uniform(-1, 1, 2)) if rng.random() < 0.5
                               else rng.uniform(-1.0, 1.0, 2))
            c, s = math.cos(box[2]), math.sin(box[2])
            X_WR[:2] = box[:2] + [c * local[0] - s * local[1], s * local[0] + c * local[1]]
        elif where < 0.25:
            X_WR[2] = _pick(rng, [0.0, math.pi / 2, math.pi, -math.pi / 4])
        max_range = float(_pick(rng, [4.0, 1.0, 10.0, 0.3]))
        out.append((scene, X_WR, max_range))
    return out


def _range_scan_cases(rng, count):
    sizes = _grid_sizes(rng, count)
    return [(scene, X_WR, direction_grid(int(n)), max_range)
            for (scene, X_WR, max_range), n in zip(_scenes(rng, count), sizes)]


def _detect_obstacles_cases(rng, count):
    out = []
    for scene, X_WR, directions, max_range in _range_scan_cases(rng, count):
        scan = planar_scene.range_scan.reference(scene, X_WR, directions, max_range)
        if rng.random() < 0.2:  # dropped beams: NaN ranges, no hit there
            dropped = rng.random(len(scan.ranges)) < 0.3
            scan = planar_scene.RangeScan(np.where(dropped, math.nan, scan.ranges),
                                          scan.hit_box & ~dropped, scan.X_WR, 1.5)
        sensing_range = float(_pick(rng, [max_range, 4.0, 0.5]))
        out.append((scene, X_WR, sensing_range, scan, directions))
    return out


def _grid_cost_to_go_cases(rng, count):
    out = []
    for _ in range(count):
        rows, columns = (int(v) for v in rng.integers(1, 30, 2))
        kind = rng.random()
        if kind < 0.3:  # few distinct costs: many paths of equal length
            cost = rng.integers(1, 4, (rows, columns)).astype(float)
        elif kind < 0.4:  # uniform: ties everywhere
            cost = np.ones((rows, columns))
        else:
            cost = 1.0 + rng.random((rows, columns)) * float(_pick(rng, [0.5, 10.0, 100.0]))
        cost[rng.random((rows, columns)) < rng.random() * 0.6] = math.inf
        if rng.random() < 0.1:
            cost[rng.random((rows, columns)) < 0.1] = math.nan
        sources = rng.integers(0, rows * columns, int(rng.integers(0, 5)))
        resolution = float(_pick(rng, [0.1, 0.05, 0.237]))
        out.append((cost, resolution, sources))
    return out


def _random_pose_path(rng) -> tuple:
    """A pose path and its Polyline: moves of about a cell, some turns in
    place (no move), some moves back (a path out to turn and back), headings
    unwrapped; random admissible and leads-on tables over K bins."""
    n = int(_pick(rng, [1, 2, 3, 10, 40], [1, 1, 1, 3, 4]))
    steps = rng.normal(0.0, 0.07, (n, 2)) + rng.normal(0.0, 0.05, 2)
    steps[rng.random(n) < 0.15] = 0.0            # turns in place
    flip = np.cumsum(rng.random(n) < 0.05) % 2 == 1
    steps[flip] *= -1.0                           # the path turns back
    positions = np.cumsum(steps, axis=0) + rng.uniform(-5, 5, 2)
    headings = np.cumsum(rng.normal(0.0, 0.3, n)) + rng.uniform(-7, 7)
    K = int(_pick(rng, [48, 72, 24]))
    kind = rng.random()
    constrained = (np.zeros(n, bool) if kind < 0.2 else np.ones(n, bool) if kind < 0.4
                   else rng.random(n) < 0.5)
    admissible = rng.random((n, K)) < _pick(rng, [0.3, 0.8, 1.0])
    admissible[~constrained] = True
    leads_on = admissible & (rng.random((n, K)) < _pick(rng, [0.5, 1.0]))
    clearance = rng.uniform(0.0, 0.5, n)
    clearance[rng.random(n) < 0.1] = math.inf
    X_WR = np.column_stack([positions, headings])
    poses = PosePath(X_WR, np.zeros(n), clearance, constrained, admissible,
                     (np.arange(K) - K // 2) * (2.0 * math.pi / K), 0.2, False,
                     bool(rng.random() < 0.2), False, 0.0, 0, 0, leads_on)
    return poses, Polyline.of(positions)


def _follow_poses_cases(rng, count):
    out = []
    for _ in range(count):
        poses, path = _random_pose_path(rng)
        k = int(rng.integers(len(poses.X_WR)))
        position = poses.X_WR[k, :2] + rng.normal(0.0, _pick(rng, [0.0, 0.05, 0.5]), 2)
        theta = float(_pick(rng, [poses.X_WR[k, 2], rng.uniform(-7, 7),
                                  poses.X_WR[k, 2] + math.pi]))
        previous = float(_pick(rng, [0.0, path.along[k], rng.uniform(0, path.total_length)]))
        out.append((poses, path, position, theta, float(_pick(rng, [0.5, 1.5, 3.0])),
                    float(_pick(rng, [0.1, 0.05])), previous))
    return out


def _first_blocked_cases(rng, count):
    """The carrot's paths and maps (some cells on whole cells, repeated
    points, a door in a wall), the robot on, beside, far off or past the
    path; thresholds from none blocked to most."""
    maps = _maps()
    out = []
    for _ in range(count):
        points = np.cumsum(rng.normal(0.0, _pick(rng, [0.3, 0.05, 1.0]), (int(_pick(
            rng, [1, 2, 5, 12, 40], [1, 2, 3, 3, 2])), 2)), axis=0)
        points += rng.uniform(-2.0, 2.0, 2)
        if rng.random() < 0.3:  # repeated points: zero-length segments
            points = np.repeat(points, rng.integers(1, 3, len(points)), axis=0)
        if rng.random() < 0.2:  # on whole cells and half way between them
            points = np.round(points * 20.0) / 20.0
        kind = rng.integers(4)
        k = int(rng.integers(len(points)))
        position = (points[k].copy() if kind == 0 else points[k] + rng.normal(0.0, 0.3, 2)
                    if kind == 1 else rng.uniform(-8.0, 8.0, 2) if kind == 2
                    else points[-1] + rng.normal(0.0, 0.05, 2))
        grid, clearance = maps[rng.integers(len(maps))]
        out.append((Polyline.of(points), clearance, grid, position,
                    float(_pick(rng, [0.45, 0.1, 1.0, 3.0, 0.0]))))
    return out


def _centred_pose_clearance_cases(rng, count):
    """Grids of odd and even sizes; poses on and off them, many on cell
    centres and half way between (the lattice's own, where both nearest
    cells are read), turned by multiples of π/2 (exact), of π/8 or at
    random; the footprint of a random capsule, or a core of points on a
    half-cell lattice."""
    out = []
    for _ in range(count):
        rows, columns = (int(v) for v in rng.integers(1, 40, 2))
        clearance = rng.uniform(0.0, 2.0, (rows, columns))
        clearance[rng.random((rows, columns)) < 0.05] = math.inf
        if rng.random() < 0.05:
            clearance[rng.random((rows, columns)) < 0.05] = math.nan
        resolution = float(_pick(rng, [0.1, 0.05, 0.237]))
        grid = GridSpec((float(rng.uniform(-5, 5)), float(rng.uniform(-5, 5))), resolution,
                        (rows, columns))
        n = int(_pick(rng, [0, 1, 5, 40], [1, 3, 3, 3]))
        spread = 0.5 * np.array([columns, rows]) + 5.0
        positions = rng.uniform(-1.0, 1.0, (n, 2)) * spread
        lattice = rng.random(n) < 0.6
        positions[lattice] = np.round(positions[lattice] * 2.0) / 2.0
        kind = rng.random()
        angles = (rng.integers(-8, 9, n) * (math.pi / 2) if kind < 0.4
                  else rng.integers(-16, 17, n) * (math.pi / 8) if kind < 0.6
                  else rng.uniform(-7.0, 7.0, n))
        poses = np.column_stack([positions, angles])
        if rng.random() < 0.03 and n:
            poses[int(rng.integers(n))] = _pick(rng, [[math.nan, 0.0, 0.0], [1e300, -1e300, 1.0],
                                                      [0.0, math.inf, 0.0], [0.0, 0.0, math.nan]])
        footprint = footprint_for(random_capsule(rng), resolution)
        if rng.random() < 0.5:
            core = rng.integers(-6, 7, (int(rng.integers(1, 12)), 2)) * (0.5 * resolution)
            footprint = dataclasses.replace(footprint, core=core.astype(float))
        out.append((clearance, grid, poses, footprint))
    return out


def _wheel_step_cases(rng, count):
    """Eq. (23)'s matrix and random ones of 3, 4 and 6 wheels; twists within
    and beyond the wheels' limits, still, and a few not finite; wheels
    measured still while both last commands turned them (suspect once
    already, or not), measured at the threshold, NaN; failed wheels; the
    first period, no lag."""
    paper = wheel_jacobian(math.pi / 8, 0.38)
    out = []
    for _ in range(count):
        n = int(_pick(rng, [4, 3, 6], [6, 1, 1]))
        jacobian = (np.array(paper) if n == 4 and rng.random() < 0.5
                    else rng.uniform(-1.0, 1.0, (n, 3)))
        twist = rng.uniform(-1.0, 1.0, 3) * float(_pick(rng, [0.5, 2.0, 0.01]))
        kind = rng.random()
        if kind < 0.1:
            twist[:] = 0.0
        elif kind < 0.12:
            twist[int(rng.integers(3))] = _pick(rng, [math.nan, math.inf, -0.0])
        speeds = [rng.uniform(-1.2, 1.2, n) for _ in range(4)]  # measured, last, before, commands
        measured, last_measured, last_command, before = speeds
        suspects = np.zeros(n)
        if rng.random() < 0.5:
            w = int(rng.integers(n))
            measured[w] = _pick(rng, [0.0, 0.005, -0.0, 0.01, 0.5])
            last_command[w], before[w] = (float(_pick(rng, [0.5, -0.5, 0.04, 0.0]))
                                          for _ in range(2))
            suspects[w] = _pick(rng, [1.0, 0.0, 2.0])
        if rng.random() < 0.05:
            measured[int(rng.integers(n))] = math.nan
        if rng.random() < 0.2:
            measured[:] = 0.0
        failed = int(rng.integers(1, n + 1)) if rng.random() < 0.1 else 0
        response = wheel_step.STOPPED if failed and rng.random() < 0.9 else 0
        out.append((jacobian, float(_pick(rng, [1.0, 0.5, 2.0])),
                    float(_pick(rng, [0.05, 0.1])), float(_pick(rng, [0.05, 0.0, 0.2])),
                    float(_pick(rng, [3.0, 0.0, 0.05, 0.1], [6, 1, 1, 1])), failed, response,
                    suspects, last_measured, last_command, before, measured, twist,
                    bool(rng.random() < 0.005)))
    return out


def _poses_blocked_cases(rng, count):
    """The pose paths of follow_poses on the carrot's maps, the robot's
    place before, on, between and past the poses (NaN too); the clearance
    the path keeps from none to most of its poses'; a random capsule's
    footprint or a random core."""
    maps = _maps()
    out = []
    for _ in range(count):
        poses, path = _random_pose_path(rng)
        poses = dataclasses.replace(poses, kept_clearance=float(_pick(rng, [0.0, 0.1, 0.2, 0.4])))
        kind = rng.random()
        progress = (float(rng.choice(path.along)) if kind < 0.3
                    else math.nan if kind < 0.33
                    else float(rng.uniform(-0.5, path.total_length + 0.5)))
        grid, clearance = maps[rng.integers(len(maps))]
        footprint = footprint_for(random_capsule(rng), grid.resolution)
        if rng.random() < 0.3:
            core = rng.integers(-6, 7, (int(rng.integers(1, 12)), 2)) * (0.5 * grid.resolution)
            footprint = dataclasses.replace(footprint, core=core.astype(float))
        out.append((poses, path, clearance, grid, progress, footprint))
    return out


@functools.cache
def _step_pool() -> tuple:
    """(params, wheels) for the control step's cases: the decision pool's
    parameters with the governor on (as set, tight, off) and the guidance's
    plan margin (default, none), on eq. (23)'s layouts and a three-wheel one."""
    rng = np.random.default_rng([SEED, 3000])
    angles = np.array([0.0, 2.0 * math.pi / 3, 4.0 * math.pi / 3])
    radial = np.column_stack([np.cos(angles), np.sin(angles)])
    governors = [SafetyParams(), SafetyParams(stop_clearance=0.1, slow_clearance=0.6,
                                              sector_half_width=0.3, stale_timeout=0.08,
                                              min_valid_fraction=0.8),
                 SafetyParams(enabled=False)]
    layouts = [OmniWheelParams(), OmniWheelParams(gradient_angle=0.6, half_diagonal=0.3,
                                                  max_wheel_speed=0.4),
               WheelLayout(rows=tuple(map(tuple, kinematics.wheel_rows(
                   0.3 * radial, radial, np.full(3, math.pi / 2)))),
                   wheel_radius=0.05, max_wheel_speed=0.8)]
    out = []
    for params in _pool("params")[:200]:
        params = copy.copy(params)
        params.safety = _pick(rng, governors, [3, 1, 1])
        params.guidance = _pick(rng, [GuidanceParams(), GuidanceParams(plan_clearance_margin=-1.0)],
                                [4, 1])
        params.tracking = TrackingParams(enabled=True)
        out.append((params, _pick(rng, layouts, [4, 1, 1])))
    return tuple(out)


def _standing_tracks(rng, scene) -> Tracks:
    """Tracks of a scene's circles, standing (or creeping below the moving
    speed), some not yet confirmed: none of them live."""
    circles = scene.circles[:int(rng.integers(0, len(scene.circles) + 1))]
    k = len(circles)
    return Tracks(np.arange(k), circles[:, :2].copy(), rng.uniform(-0.01, 0.01, (k, 2)),
                  circles[:, 2].copy(), np.zeros(k), rng.integers(1, 6, k), k,
                  np.zeros(k, dtype=bool))


def _draw(rng, options, weights=None):
    """One of ``options`` (with ``weights``), by one uniform draw: :func:`_pick`
    for a generator that draws many (rng.choice costs ~25 µs a call)."""
    weights = [1] * len(options) if weights is None else weights
    left = rng.random() * sum(weights)
    for option, weight in zip(options, weights):
        left -= weight
        if left < 0.0:
            return option
    return options[-1]


def _control_step_cases(rng, count):
    """Whole control steps: random scenes seen from random poses and speeds,
    goals near and far; the memory of a robot under way (held directions,
    turns, passage alignment on or off with its entry point, suspect and
    failed wheels, a governor stop held for a while); stale and blacked-out
    scans; a planned heading (NaN, +inf among them) with random admissible
    bins, the pose path's clearance; no tracks, none, or standing ones."""
    pool = _step_pool()
    scenes = _scenes(rng, 300)
    # What the sensors see (the costly part) from a fifth as many places as
    # there are cases; the robot's speed, goal, time and wheels vary per case.
    sights = []
    for _ in range(max(1, count // 5)):
        params, wheels = pool[int(rng.integers(len(pool)))]
        scene, X_WR, _ = scenes[int(rng.integers(len(scenes)))]
        sights.append((params, wheels, scene, X_WR,
                       observe_scene(params, scene, X_WR, X_WR)))
    out = []
    for _ in range(count):
        params, wheels, scene, X_WR, sight = sights[int(rng.integers(len(sights)))]
        n, w = params.num_directions, wheels.num_wheels
        speed = rng.normal(0.0, 0.3, 3) * float(_draw(rng, [1.0, 0.0]))
        robot_state = np.concatenate([X_WR, speed])
        goal = np.array([*(X_WR[:2] + rng.normal(0.0, _draw(rng, [3.0, 0.5, 0.05]), 2)),
                         rng.uniform(-4.0, 4.0)])
        if rng.random() < 0.03:
            goal[:2] = X_WR[:2]  # at the goal
        t = float(_draw(rng, [3.0, 0.0, 0.05, 12.0]))
        seen = dataclasses.replace(
            sight, time=t, robot_state=robot_state, goal=goal,
            scan=dataclasses.replace(sight.scan, stamp=t),
            measured_wheel_speeds=rng.uniform(-1.0, 1.0, w) * (rng.random(w) < 0.8))
        scan = seen.scan
        kind = rng.random()
        if kind < 0.05:  # stale
            scan = dataclasses.replace(scan, stamp=t - float(_draw(rng, [0.3, 1.0, 0.1])))
        elif kind < 0.1:  # blacked out, partly or wholly
            ranges = scan.ranges.copy()
            ranges[rng.random(n) < _draw(rng, [0.6, 1.0, 0.3])] = math.nan
            scan = dataclasses.replace(scan, ranges=ranges)
        faulty = kind < 0.1
        planned = {}
        if rng.random() < 0.4:
            planned = dict(planned_heading=float(_draw(rng, [rng.uniform(-4, 4), math.nan,
                                                             math.inf], [78, 1, 1])),
                           admissible_headings=(rng.random(HEADING_BINS) < _draw(
                               rng, [0.5, 1.0, 0.1])).astype(float),
                           planned_clearance=float(_draw(rng, [rng.uniform(0.0, 0.5), math.nan,
                                                               0.2])))
        elif rng.random() < 0.2:
            planned = dict(planned_clearance=float(rng.uniform(0.0, 0.5)))
        tracks = (None if faulty and rng.random() < 0.9 else
                  _draw(rng, [None, Tracks(), _standing_tracks(rng, scene)]))
        observation = dataclasses.replace(seen, scan=scan, tracks=tracks, **planned)
        memory = ControllerMemory.initial(n, keep_pmfs=bool(rng.random() < 0.3), num_wheels=w)
        held = {}
        if rng.random() < 0.8:
            theta = float(X_WR[2])
            held["translational_command"] = np.array(
                [*rng.normal(0.0, 0.3, 2), 0.0, 0.5, _draw(rng, [rng.uniform(-4, 4), math.nan])])
            held["rotational_command"] = np.array(
                [rng.normal(0.0, 0.5), 0.0, _draw(rng, [rng.uniform(-4, 4), math.nan]),
                 theta])
            aligning = float(rng.random() < 0.3)
            held["alignment"] = np.array(
                [aligning, _draw(rng, [1.0, -1.0, 0.0]) if aligning else 0.0,
                 _draw(rng, [rng.uniform(-4, 4), math.nan]), math.nan,
                 *(X_WR[:2] + rng.normal(0.0, 0.5, 2))])
            held["last_command"] = rng.uniform(-1.0, 1.0, w)
            held["command_before_last"] = rng.uniform(-1.0, 1.0, w)
            held["last_measured"] = rng.uniform(-1.0, 1.0, w)
            held["suspect_counts"] = (rng.random(w) < 0.1).astype(float)
            # Stopped for a while, or up to the step before a jam's slide.
            before_jam = round(step.JAM_TIME / params.control_period) - 2.0
            held["stopped_steps"] = np.array([float(_draw(rng, [0.0, 5.0, before_jam],
                                                          [8, 1, 1]))])
            if rng.random() < 0.05:
                held["actuator_status"] = np.array([float(rng.integers(1, w + 1)), 0.0])
        memory = dataclasses.replace(memory, **held)
        out.append((params, wheels, memory, observation,
                    float(_draw(rng, [0.05, 0.0, 0.2]))))
    return out


def _tracking_force_cases(rng, count):
    """The drive's law for 3, 4 and 6 wheels (eq. 23's inverse or random rows),
    the base anywhere in the plant's state; velocities that leave the force
    or the torque within or beyond their limits, still, signed zeros, NaN; a
    few laws whose indices fall outside the state (the reference's error),
    an infinite heading (math.cos raises), NumPy floats in the law."""
    paper = forward_kinematics(np.eye(4), wheel_jacobian(math.pi / 8, 0.38)).T
    out = []
    for _ in range(count):
        n = int(_draw(rng, [4, 3, 6], [6, 1, 1]))
        forward = (paper if n == 4 and rng.random() < 0.5
                   else rng.uniform(-2.0, 2.0, (3, n)))
        extra = int(_draw(rng, [0, 3, 6], [6, 1, 1]))  # other joints before the base
        nq = nv = 3 + n + extra
        base = int(rng.integers(0, extra + 1))
        wheels = tuple((3 + extra + i, nq + 3 + extra + i) for i in range(n))
        indices = dict(theta_index=base + 2, velocity_index=nq + base, force_index=base)
        if rng.random() < 0.005:
            indices[str(_draw(rng, list(indices)))] = nq + nv + 1
        numbers = dict(mass=rng.uniform(5.0, 50.0), inertia=rng.uniform(0.5, 5.0),
                       time_constant=float(_draw(rng, [0.05, 0.1, 0.02])),
                       max_force=float(_draw(rng, [60.0, 5.0, 1e9])),
                       max_torque=float(_draw(rng, [10.0, 1.0, 1e9])),
                       wheel_gain=rng.uniform(1e-3, 0.1),
                       wheel_radius=float(_draw(rng, [0.05, 0.1])))
        if rng.random() < 0.1:
            numbers = {k: np.float64(v) for k, v in numbers.items()}
        law = TrackingLaw(forward=tuple(map(tuple, forward.tolist())), wheel_indices=wheels,
                          num_velocities=nv, **indices, **numbers)
        state = rng.normal(0.0, 1.0, nq + nv) * float(_draw(rng, [1.0, 20.0, 1e-3]))
        state[base + 2] = rng.uniform(-10.0, 10.0)
        motors = rng.uniform(-1.5, 1.5, n) * float(_draw(rng, [1.0, 0.1]))
        kind = rng.random()
        if kind < 0.1:
            state[:] = 0.0
            motors[:] = _draw(rng, [0.0, -0.0])
        elif kind < 0.13:
            state[int(rng.integers(len(state)))] = _draw(rng, [math.nan, -0.0, math.inf])
        elif kind < 0.15:
            motors[int(rng.integers(n))] = _draw(rng, [math.nan, -0.0, math.inf])
        elif kind < 0.153:
            state[base + 2] = _draw(rng, [math.inf, -math.inf])
        out.append((law, state, motors))
    return out


def _base_force(args, result):
    """(f_x, f_y, τ) of a result that has them where the law put them."""
    law = args[0]
    if not isinstance(result, np.ndarray) or len(result) != law.num_velocities:
        return None
    return result[law.force_index:law.force_index + 3].tolist()


def _force_limited(args, result):
    force = _base_force(args, result)
    return (force is not None and args[0].max_force < 1e9
            and math.isclose(math.hypot(*force[:2]), args[0].max_force))


def _torque_limited(args, result):
    force = _base_force(args, result)
    return force is not None and abs(force[2]) == args[0].max_torque


def _update_evidence_cases(rng, count):
    """Grids of 5-120 cells a side at four resolutions, the robot in them or
    outside; 37-360 beams on the grid of directions or anywhere; ranges
    within, at and beyond the maximum, NaN, negative, infinite; movable hits;
    an evidence grid already at its limits; a few with movers (the reference
    alone runs those) or of another dtype."""
    out = []
    for _ in range(count):
        resolution = float(_draw(rng, [0.05, 0.1, 0.025, 0.07]))
        shape = (int(rng.integers(5, 121)), int(rng.integers(5, 121)))
        grid = GridSpec((float(rng.uniform(-3, 3)), float(rng.uniform(-3, 3))), resolution,
                        shape)
        evidence_grid = rng.integers(-12, 13, shape).astype(np.int16)
        if rng.random() < 0.003:
            evidence_grid = evidence_grid.astype(np.int64)
        n = int(_draw(rng, [360, 90, 180, 37]))
        directions = direction_grid(n) if rng.random() < 0.7 else rng.uniform(-4.0, 4.0, n)
        max_range = float(_draw(rng, [4.0, 2.0, 1.03, 0.3]))
        ranges = rng.uniform(0.0, 1.2 * max_range, n)
        for value, share in ((max_range, 0.2), (math.nan, 0.05), (-1.0, 0.02),
                             (math.inf, 0.02), (-0.0, 0.01)):
            ranges[rng.random(n) < share] = value
        extent = np.array(grid.origin) + resolution * np.array(shape[::-1])
        X_WR = np.array([*(rng.uniform(grid.origin, extent) if rng.random() < 0.8
                           else rng.uniform(-4.0, 7.0, 2)), rng.uniform(-7, 7)])
        movable = (rng.random(n) < 0.1) if rng.random() < 0.5 else None
        movers = None
        if rng.random() < 0.003:
            movers = (X_WR[None, :2] + rng.normal(0.0, 1.0, (2, 2)), np.full(2, 0.3))
        elif rng.random() < 0.1:
            movers = (np.zeros((0, 2)), np.zeros(0))
        out.append((evidence_grid, grid, X_WR, ranges, directions, max_range, movers, movable))
    return out


def _evidence_changed(args, result):
    return isinstance(result, np.ndarray) and not np.array_equal(result, args[0])


def _evidence_at_limit(args, result):
    return isinstance(result, np.ndarray) and bool(
        np.any((np.abs(result) == 12) & (result != args[0])))


def _half_way(args, result):
    # Some point lies half way between two cells: both are read.
    clearance, grid, poses, footprint = args
    cos, sin = cos_sin(poses[:, 2])
    u = poses[:, None, :2] + validity.rotated(footprint.core, cos, sin) / grid.resolution
    return any(np.any(low != high) for low, high in (axis_cells(u[..., 1], grid.shape[0]),
                                                     axis_cells(u[..., 0], grid.shape[1])))


def cases(kernel: str, count: int) -> list[tuple]:
    """``count`` random argument tuples for ``kernel`` (the same every run)."""
    rng = np.random.default_rng([SEED, KERNELS.index(kernel)])
    return CASE_MAKERS[kernel](rng, count)


REFERENCES = {
    "translational_decision": translational.translational_decision,
    "obstacle_pmfs": translational.obstacle_pmfs,
    "swept_clearance": capsule_module.swept_clearance,
    "align": passage.align,
    "rotational_decision": rotational.rotational_decision,
    "sector_clearance": safety.sector_clearance,
    "scan_returns": safety.scan_returns,
    "motion_allowed": safety.motion_allowed,
    "carrot": path_following.carrot,
    "update_tracks": tracking.update_tracks,
    "range_scan": planar_scene.range_scan,
    "detect_obstacles": planar_scene.detect_obstacles,
    "grid_cost_to_go": route.grid_cost_to_go,
    "follow_poses": guidance_step.follow_poses,
    "centred_pose_clearance": validity.centred_pose_clearance,
    "first_blocked": guidance_step.first_blocked,
    "wheel_step": wheel_step.wheel_step,
    "poses_blocked": guidance_step.poses_blocked,
    "control_step": step.control_step,
    "tracking_force": kinematics.tracking_force,
    "update_evidence": evidence.update_evidence,
}
KERNELS = list(REFERENCES)
CASE_MAKERS = {
    "translational_decision": _translational_cases,
    "obstacle_pmfs": _obstacle_pmfs_cases,
    "swept_clearance": _swept_clearance_cases,
    "align": _align_cases,
    "rotational_decision": _rotational_cases,
    "sector_clearance": _sector_clearance_cases,
    "scan_returns": _scan_returns_cases,
    "motion_allowed": _motion_allowed_cases,
    "carrot": _carrot_cases,
    "update_tracks": _update_tracks_cases,
    "range_scan": _range_scan_cases,
    "detect_obstacles": _detect_obstacles_cases,
    "grid_cost_to_go": _grid_cost_to_go_cases,
    "follow_poses": _follow_poses_cases,
    "centred_pose_clearance": _centred_pose_clearance_cases,
    "first_blocked": _first_blocked_cases,
    "wheel_step": _wheel_step_cases,
    "poses_blocked": _poses_blocked_cases,
    "control_step": _control_step_cases,
    "tracking_force": _tracking_force_cases,
    "update_evidence": _update_evidence_cases,
}


def _ties(args, result):
    return np.count_nonzero(result.mu_mix >= result.mu_mix.max() - 1e-12) > 1


def _receded(args, result):
    return result.v_out == args[0].translational.recede_speed > 0.0 \
        and not result.mu_obstacle.any()


def _approached(args, result):
    goal = args[3]
    return (0.0 < math.hypot(goal[0], goal[1]) <= args[0].translational.approach_radius
            and result.phi_out == math.atan2(goal[1], goal[0]))


def _at_the_goal(args, result):
    return args[3][0] == 0.0 and args[3][1] == 0.0


def _no_obstacles(args, result):
    return len(args[1]) == 0


def _touching(args, result):
    return bool((capsule_signed_distance(args[0].capsule, args[1]) - args[2] <= 0.0).any())


def _target(args, result):
    return result.target_R is not None


def _entered(args, result):
    return result.state.aligning and not args[6].aligning


def _blind(args, result):
    return bool(np.isnan(args[1]).all())


def _inside(args, result):
    return bool((capsule_signed_distance(args[0], args[1]) - args[2] < 0.0).any())


def _held_back(args, result):
    # The line of sight (the map) chose another carrot than the lookahead's
    # (where carrot puts it without a map: Polyline.at's arithmetic).
    path, position, lookahead, clearance = args[:4]
    if clearance is None:
        return False
    line = path if isinstance(path, Polyline) else Polyline.of(path)
    if len(line.points) == 1:
        return False
    s_here = line.nearest(np.array([float(position[0]), float(position[1])]))[1]
    return line.point_at(min(s_here + lookahead, line.total_length)) != tuple(result.point)


def _zero_length(args, result):
    points = args[0].points if isinstance(args[0], Polyline) else args[0]
    return bool((np.diff(points, axis=0) == 0.0).all(axis=1).any())


def _matched(args, result):
    # A track detected again: its hits counted up.
    before = dict(zip(args[0].ids.tolist(), args[0].hits.tolist()))
    return any(before.get(i, h) < h for i, h in zip(result.ids.tolist(), result.hits.tolist()))


BRANCHES = {
    # kernel: {what: (predicate of (args, reference result), least share of the cases)}
    "update_evidence": {"changed": (_evidence_changed, 0.7),
                        "clamped at the limit": (_evidence_at_limit, 0.5)},
    "tracking_force": {"force limited": (_force_limited, 0.1),
                       "torque limited": (_torque_limited, 0.05),
                       "raised": (lambda a, r: isinstance(r, tuple), 0.002)},
    "translational_decision": {"ties": (_ties, 0.05), "recede": (_receded, 0.0005),
                               "final approach": (_approached, 0.02),
                               "goal at the robot": (_at_the_goal, 0.05),
                               "no obstacles": (_no_obstacles, 0.05),
                               "touching or inside": (_touching, 0.1)},
    "obstacle_pmfs": {"no obstacles": (lambda a, r: len(a[2]) == 0, 0.05)},
    "swept_clearance": {"inside": (_inside, 0.1)},
    "align": {"a target": (_target, 0.03), "entered": (_entered, 0.01)},
    "rotational_decision": {"blackout": (_blind, 0.01)},
    "sector_clearance": {"cannot see": (lambda a, r: r is None, 0.05)},
    "motion_allowed": {"held": (lambda a, r: r is False, 0.02)},
    "carrot": {"sighted": (lambda a, r: a[3] is not None, 0.5),
               "held back by the map": (_held_back, 0.05),
               "at the end": (lambda a, r: r.remaining == 0.0, 0.02),
               "a zero-length segment": (_zero_length, 0.1)},
    "range_scan": {"a rectangle hit": (lambda a, r: bool(r.hit_box.any()), 0.3),
                   "a movable one hit": (lambda a, r: bool(r.hit_movable.any()), 0.1),
                   "inside a shape": (lambda a, r: bool((r.ranges == 0.0).all()), 0.05),
                   "windowed": (lambda a, r: len(a[0].circles) >= 20
                                or len(a[0].boxes) >= 20, 0.1)},
    "detect_obstacles": {"circles": (lambda a, r: r.num_circles > 0, 0.3),
                         "scan points": (lambda a, r: len(r.radii) > r.num_circles, 0.3),
                         "dropped beams": (lambda a, r: bool(np.isnan(a[3].ranges).any()),
                                           0.1)},
    "grid_cost_to_go": {
        "reached": (lambda a, r: bool(np.isfinite(r).sum() > 1), 0.3),
        "cut off": (lambda a, r: bool(np.isinf(r[np.isfinite(a[0].ravel())]).any()), 0.2),
        "equal costs": (lambda a, r: bool(len(np.unique(a[0][np.isfinite(a[0])])) <= 3), 0.3),
        "several sources": (lambda a, r: len(a[2]) > 1, 0.3)},
    "follow_poses": {
        "free heading": (lambda a, r: math.isnan(r.heading), 0.2),
        "held": (lambda a, r: r.held, 0.1),
        "held for a turn": (lambda a, r: r.held and not _turn_backs(a[1], 0, len(a[1].length))
                            .size, 0.01),
        "some bins refused": (lambda a, r: not r.admissible.all(), 0.2),
        "a turn back": (lambda a, r: len(_turn_backs(a[1], 0, len(a[1].length))) > 0, 0.2),
        "a turn in place": (lambda a, r: bool((a[1].length == 0.0).any()), 0.2)},
    "first_blocked": {
        "blocked": (lambda a, r: r is not None, 0.2),
        "clear": (lambda a, r: r is None, 0.2),
        "one point": (lambda a, r: len(a[0].points) == 1, 0.05),
        "past the last segment": (lambda a, r: a[0].nearest(a[3])[0] == len(a[0].segment) - 1,
                                  0.1),
        "longer than the check": (lambda a, r: a[0].total_length - a[0].nearest(a[3])[1]
                                  > guidance_step.BLOCKED_CHECK_DISTANCE, 0.15)},
    "centred_pose_clearance": {
        "half way between cells": (_half_way, 0.2),
        "off the grid": (lambda a, r: bool((r == -a[3].radius).any()), 0.2),
        "no pose": (lambda a, r: len(r) == 0, 0.05)},
    "control_step": {
        "aligning": (lambda a, r: r.alignment[0] == 1.0, 0.02),
        "stopped by the governor": (
            lambda a, r: r.translational_safety[0] == safety.STOPPED_OBSTACLE, 0.05),
        "slowed": (lambda a, r: r.translational_safety[0] == safety.SLOWED, 0.01),
        "a sensor fault": (lambda a, r: r.translational_safety[0] in (
            safety.STOPPED_STALE, safety.STOPPED_BLACKOUT), 0.03),
        "rotation held": (lambda a, r: r.rotational_safety[0] == safety.ROTATION_HELD, 0.01),
        "a planned heading": (lambda a, r: a[3].planned_heading is not None
                              and math.isfinite(a[3].planned_heading), 0.1),
        "saturated": (lambda a, r: r.saturation_scale[0] > 1.0, 0.05),
        "a wheel found seized": (lambda a, r: r.actuator_status[1] == wheel_step.STOPPED, 0.001),
        "standing tracks": (lambda a, r: a[3].tracks is not None and len(a[3].tracks) > 0, 0.1),
        "PMFs kept": (lambda a, r: r.translational_mu_mix is not None, 0.2)},
    "poses_blocked": {"blocked": (lambda a, r: r is True, 0.1),
                      "clear": (lambda a, r: r is False, 0.2)},
    "wheel_step": {"a wheel found seized": (lambda a, r: r.failed_wheel != a[5], 0.02),
                   "suspect": (lambda a, r: bool(r.suspect_counts.any()), 0.1),
                   "saturated": (lambda a, r: r.scale > 1.0, 0.15),
                   "stopped": (lambda a, r: r.response == wheel_step.STOPPED, 0.1)},
    "update_tracks": {"matched": (_matched, 0.3),
                      "forgotten": (lambda a, r: not set(a[0].ids) <= set(r.ids), 0.1),
                      "new tracks": (lambda a, r: r.next_id > a[0].next_id, 0.3),
                      "static": (lambda a, r: r.next_id == a[0].next_id and len(r) == len(a[0])
                                 and len(r) > 0, 0.05)},
}


@needs_core
@pytest.mark.parametrize("kernel", KERNELS)
def test_the_compiled_kernel_equals_its_reference(kernel, monkeypatch):
    reference, twin = REFERENCES[kernel].reference, getattr(_compiled, kernel)
    branches = BRANCHES.get(kernel, {})
    reached = dict.fromkeys(branches, 0)
    # The twin runs the reference where its inputs leave the kernel's domain:
    # count those, so that equality is not had by falling back.
    fallbacks = []
    monkeypatch.setattr(REFERENCES[kernel], "reference",
                        lambda *args: fallbacks.append(1) or reference(*args))
    with np.errstate(all="ignore"):
        for index, args in enumerate(cases(kernel, CASES)):
            expected = outcome(reference, *args)
            try:
                assert_identical(expected, outcome(twin, *args))
            except AssertionError as error:
                raise AssertionError(f"{kernel}, cases({kernel!r}, {CASES})[{index}]: "
                                     f"{error}") from None
            for what, (predicate, _) in branches.items():
                reached[what] += bool(predicate(args, expected))
    # The cases exercise what they claim to (counted on the reference).
    short = {what: count for what, count in reached.items()
             if count < branches[what][1] * CASES}
    assert not short, f"{kernel}: too few cases reach {short} of {CASES}"
    assert len(fallbacks) <= 0.01 * CASES, f"{kernel}: {len(fallbacks)} fell back to numpy"


@needs_core
def test_non_finite_obstacles_fall_back_to_the_reference():
    params = FpmParams()
    p = np.array([[1.0, 0.2], [math.nan, 1.0], [2.0, math.inf]])
    radii = np.array([0.1, 0.2, 0.0])
    goal = np.array([3.0, 0.5])
    for args in [(params, p, radii, goal), (params, p, radii, goal, 0.1, True, True)]:
        with np.errstate(all="ignore"):
            assert_identical(outcome(translational.translational_decision.reference, *args),
                             outcome(_compiled.translational_decision, *args))
    # Sizes that do not pair up, and a grid size out of range: the reference's error.
    assert_identical(outcome(translational.obstacle_pmfs.reference, direction_grid(36),
                             (Capsule(),), np.zeros(3), np.zeros(1), 0.3, 4.0),
                     outcome(_compiled.obstacle_pmfs, direction_grid(36), (Capsule(),),
                             np.zeros(3), np.zeros(1), 0.3, 4.0))
    bad = dataclasses.replace(params)
    bad.num_directions = 10
    assert_identical(outcome(rotational.rotational_decision.reference, bad, np.ones(10), goal,
                             0.0),
                     outcome(_compiled.rotational_decision, bad, np.ones(10), goal, 0.0))


@needs_core
def test_each_twin_has_its_references_signature():
    for name, dispatched in REFERENCES.items():
        reference, twin = dispatched.reference, getattr(_compiled, name)
        expected = [(p.name, p.kind, p.default)
                    for p in inspect.signature(reference).parameters.values()]
        actual = [(p.name, p.kind, p.default)
                  for p in inspect.signature(twin).parameters.values()]
        assert actual == expected, name


@needs_core
def test_the_cores_constants_are_the_references():
    from fpm_drake.fpm import _core, directions

    assert _core.TIE_TOLERANCE == translational.TIE_TOLERANCE
    assert _core.ARC_EDGE_TOLERANCE == translational.ARC_EDGE_TOLERANCE
    assert _core.HYSTERESIS_WINDOW == translational.HYSTERESIS_WINDOW
    assert _core.RECEDE_DIRECTIONS == translational.RECEDE_DIRECTIONS
    assert _core.RECEDE_TOLERANCE == translational.RECEDE_TOLERANCE
    assert _core.NARROW_HYSTERESIS == passage.NARROW_HYSTERESIS
    assert _core.RANGE_UNKNOWN == rotational.RANGE_UNKNOWN
    assert (_core.MIN_DIRECTIONS, _core.MAX_DIRECTIONS) == (directions.MIN_DIRECTIONS,
                                                            directions.MAX_DIRECTIONS)
    assert (_core.SEIZED_SPEED, _core.SEIZED_TURNING, _core.STOPPED) == (
        wheel_step.SEIZED_SPEED, wheel_step.SEIZED_TURNING, wheel_step.STOPPED)
    assert (_core.PLAN_CLEARANCE_FLOOR, _core.JAM_TIME) == (step.PLAN_CLEARANCE_FLOOR,
                                                            step.JAM_TIME)
    assert _core.HEADING_BINS == HEADING_BINS
    assert _core.EVIDENCE == (evidence.EVIDENCE_HIT, evidence.EVIDENCE_MISS,
                              evidence.EVIDENCE_LIMIT)
    assert _core.STATUS_CODES == (safety.OK, safety.SLOWED, safety.STOPPED_OBSTACLE,
                                  safety.STOPPED_STALE, safety.STOPPED_BLACKOUT,
                                  safety.ROTATION_HELD)


def test_numpy_uses_the_c_library():
    # Bit-for-bit equality rests on this: numpy's float64 arctan2, arcsin,
    # arccos, sin, cos and hypot return what the C library's functions (which
    # the kernels call) return. A numpy with its own SIMD versions of these
    # (SVML on AVX-512 machines) would differ in the last bit here and there.
    libm = ctypes.CDLL(ctypes.util.find_library("m"))
    rng = np.random.default_rng(7)
    x, y, u = rng.normal(size=(3, 2000)) * [[3.0], [3.0], [0.3]]
    u = np.clip(u, -1.0, 1.0)
    for name, numpy_function, args in [("atan2", np.arctan2, (y, x)), ("hypot", np.hypot, (y, x)),
                                       ("asin", np.arcsin, (u,)), ("acos", np.arccos, (u,)),
                                       ("sin", np.sin, (x,)), ("cos", np.cos, (x,))]:
        c_function = getattr(libm, name)
        c_function.restype = ctypes.c_double
        c_function.argtypes = [ctypes.c_double] * len(args)
        expected = np.array([c_function(*map(float, values)) for values in zip(*args)])
        assert_identical(expected, numpy_function(*args), name)


@needs_core
def test_the_dispatch_runs_the_backend_chosen():
    if backend.backend() != "compiled":
        pytest.skip(f"this process runs {backend.describe()}")
    dispatched = translational.translational_decision
    assert dispatched is not dispatched.reference
    params = FpmParams()
    p, radii = np.array([[1.5, 0.1], [2.0, -0.6]]), np.array([0.2, 0.0])
    # The same name runs the twin: identical to the reference, through every caller.
    assert_identical(translational.translational_decision.reference(params, p, radii, [3.0, 0.0]),
                     translational.translational_decision(params, p, radii, [3.0, 0.0]))


RUN_A_DECISION = """
import sys
import numpy as np
from fpm_drake.fpm import backend, translational
from fpm_drake.fpm.decision import decide
from fpm_drake.fpm.parameters import FpmParams
from fpm_drake.fpm.planar_scene import DetectedObstacles
obstacles = DetectedObstacles(p_RQ=np.array([[1.5, 0.2]]), radii=np.array([0.2]), num_circles=1)
for _ in range(3):
    decide(FpmParams(), obstacles, np.full(360, 4.0), np.array([3.0, 0.0]), 0.0)
print(backend.backend(),
      translational.translational_decision is translational.translational_decision.reference,
      sys.modules.get("fpm_drake.fpm._core") is not None)
"""


def _backend_in_subprocess(env_value, block_core=False, code=RUN_A_DECISION):
    code = ("import sys\n"
            + ("sys.modules['fpm_drake.fpm._core'] = None\n" if block_core else "")
            + code)
    env = {k: v for k, v in os.environ.items() if k != backend.VARIABLE}
    if env_value is not None:
        env[backend.VARIABLE] = env_value
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)


def test_numpy_chosen_runs_the_numpy_reference():
    # The decorated names are the references and the core is never loaded.
    run = _backend_in_subprocess("numpy")
    assert run.stdout.split() == ["numpy", "True", "False"] and run.stderr == "", run.stderr
    version = _backend_in_subprocess("numpy", code="from fpm_drake.cli import main\n"
                                                   "main(['--version'])\n")
    assert "backend: numpy (FPM_DRAKE_BACKEND=numpy)" in version.stdout, version.stderr


@needs_core
def test_compiled_chosen_runs_the_twins():
    run = _backend_in_subprocess("compiled")
    assert run.stdout.split() == ["compiled", "False", "True"] and run.stderr == "", run.stderr
    unset = _backend_in_subprocess(None)
    assert unset.stdout.split() == ["compiled", "False", "True"], unset.stderr
    version = _backend_in_subprocess(None, code="from fpm_drake.cli import main\n"
                                                "main(['--version'])\n")
    assert "backend: compiled (_core." in version.stdout, version.stderr


def test_a_backend_not_known_is_an_error():
    wrong = _backend_in_subprocess("fortran")
    assert wrong.returncode != 0 and "FPM_DRAKE_BACKEND must be one of" in wrong.stderr
    # On the command line: one line, status 2.
    cli = _backend_in_subprocess("fortran", code="from fpm_drake.__main__ import main\n"
                                                 "sys.exit(main(['--version']))\n")
    assert cli.returncode == 2 and cli.stderr.startswith("fpm-drake: error: FPM_DRAKE_BACKEND")
    assert len(cli.stderr.splitlines()) == 1, cli.stderr


def test_without_the_core_it_runs_numpy_and_says_so_once():
    # Three decisions, one line.
    run = _backend_in_subprocess(None, block_core=True)
    assert run.stdout.split() == ["numpy", "True", "False"], run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "running the numpy reference" in lines[0], run.stderr
    # Asked for explicitly, a missing core is an error, not a quiet fallback.
    insisted = _backend_in_subprocess("compiled", block_core=True)
    assert insisted.returncode != 0 and "FPM_DRAKE_BACKEND=compiled" in insisted.stderr


def test_using_switches_the_backend_of_the_process():
    with backend.using("numpy"):
        assert backend.backend() == "numpy"
    with pytest.raises(ValueError):
        with backend.using("fortran"):
            pass


def test_summaries_record_the_backend_and_old_ones_still_read(tmp_path):
    from fpm_drake.export import SUMMARY_NAME, read_summary
    from fpm_drake.generators import generate
    from fpm_drake.simulation import simulate

    scenario = generate("doorway", seed=0)
    scenario.simulation.duration = 0.5
    assert simulate(scenario, log_pmfs=False).summary["backend"] == backend.backend()
    old = {"scenario": "old", "method": "capsule", "mode": "kinematic", "outcome": "timeout",
           "capsule": {"radius": 0.2, "left": 0.3, "right": 0.3}}
    (tmp_path / SUMMARY_NAME).write_text(json.dumps(old))
    assert read_summary(tmp_path) == {**old, "backend": None}


@needs_core
@pytest.mark.slow
def test_a_closed_loop_run_is_the_same_on_both_backends():
    # benchmarks/backend_equality.py runs fifteen scenarios so, each backend
    # in its own process; here one short run, both in this process.
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    try:
        from backend_equality import run
    finally:
        sys.path.pop(0)
    from fpm_drake.generators import generate

    scenario = generate("office_floor", seed=1)
    runs = {}
    for name in ("numpy", "compiled"):
        with backend.using(name):
            runs[name] = run(scenario, duration=3.0)
    assert (runs["numpy"]["backend"], runs["compiled"]["backend"]) == ("numpy", "compiled")
    assert runs["numpy"]["hash"] == runs["compiled"]["hash"]


@needs_core
def test_follow_poses_takes_a_nan_gap_first_as_argmin_does():
    """Finite inputs whose projection overflows (a position near 1e308)
    make a NaN gap; np.argmin picks the first NaN, and so does the twin."""
    X_WR = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [20.0, 10.0, 0.0]])
    K = 72
    poses = PosePath(X_WR, np.zeros(3), np.ones(3), np.ones(3, bool), np.ones((3, K), bool),
                     (np.arange(K) - K // 2) * (2.0 * math.pi / K), 0.2, False, False, False,
                     0.0, 0, 0, np.ones((3, K), bool))
    path = Polyline.of(X_WR[:, :2])
    with np.errstate(all="ignore"):
        for position in ([1e308, -1e308], [-1e308, 1e308]):
            args = (poses, path, np.array(position), 0.0, 100.0, 0.1, 0.0)
            assert_identical(outcome(guidance_step.follow_poses.reference, *args),
                             outcome(_compiled.follow_poses, *args))


def _drive_law(**changes) -> TrackingLaw:
    forward = forward_kinematics(np.eye(4), wheel_jacobian(math.pi / 8, 0.38)).T
    law = dict(forward=tuple(map(tuple, forward.tolist())), theta_index=2, velocity_index=7,
               force_index=0, wheel_indices=tuple((3 + i, 10 + i) for i in range(4)),
               num_velocities=7, mass=20.0, inertia=2.0, time_constant=0.05, max_force=60.0,
               max_torque=10.0, wheel_gain=0.01, wheel_radius=0.05)
    return TrackingLaw(**{**law, **changes})


@needs_core
def test_the_drive_law_hands_back_what_it_does_not_take():
    rng = np.random.default_rng(5)
    state, motors = rng.normal(0.0, 1.0, 14), rng.uniform(-1.0, 1.0, 4)
    forward = _drive_law().forward
    odd_laws = [
        # An index near 2**63 (a sum of it would overflow in C++).
        _drive_law(force_index=2 ** 63 - 2), _drive_law(velocity_index=2 ** 63 - 2),
        # A limit that is not positive, with no force to limit: Python divides by 0.
        _drive_law(max_force=-1.0),
        # Entries numpy would compute in float32, that Python cannot multiply,
        # ints that Python divides exactly.
        _drive_law(forward=tuple(tuple(np.float32(v) for v in row) for row in forward)),
        _drive_law(forward=(("1",) * 4, *forward[1:])),
        _drive_law(inertia=2 ** 54 + 1, time_constant=3),
    ]
    for law in odd_laws:
        # Moving, and standing still (no force: the zero norm).
        for x, speeds in ((state, motors), (np.zeros(14), np.zeros(4))):
            assert_identical(outcome(kinematics.tracking_force.reference, law, x, speeds),
                             outcome(_compiled.tracking_force, law, x, speeds))
    # A state that is not numbers: the reference's error.
    assert_identical(outcome(kinematics.tracking_force.reference, _drive_law(), ["a"] * 14,
                             motors),
                     outcome(_compiled.tracking_force, _drive_law(), ["a"] * 14, motors))
    # An int limit of 0 (Python's −0 is +0), a float subclass with its own
    # arithmetic, a force longer than any plant's state.
    class Odd(float):
        def __mul__(self, other):
            return float(self) * other + 1.0
        __rmul__ = __mul__

    for law in (_drive_law(max_torque=0), _drive_law(mass=Odd(20.0)),
                _drive_law(num_velocities=2 ** 40)):
        assert_identical(outcome(kinematics.tracking_force.reference, law, state, motors),
                         outcome(_compiled.tracking_force, law, state, motors))
    # A law of another type may change after a call: it is not kept.
    duck = types.SimpleNamespace(**vars(_drive_law()))
    _compiled.tracking_force(duck, state, motors)
    duck.mass = 40.0
    assert_identical(kinematics.tracking_force.reference(duck, state, motors),
                     _compiled.tracking_force(duck, state, motors))
    # Rows held in lists can change after a call: the twin does not keep them.
    law = _drive_law(forward=[list(row) for row in forward])
    _compiled.tracking_force(law, state, motors)
    law.forward[0][0] = 5.0
    assert_identical(kinematics.tracking_force.reference(law, state, motors),
                     _compiled.tracking_force(law, state, motors))


@needs_core
def test_the_evidence_update_hands_back_what_it_does_not_take():
    grid, evidence_grid = GridSpec((0.0, 0.0), 0.1, (1, 40)), np.zeros((1, 40), np.int16)
    X_WR = [0.0, 0.0, 0.0]
    odd = [
        # So many samples a beam that the count would overflow, or the
        # reference's beams × samples arrays not fit.
        (evidence_grid, grid, X_WR, [2.0], [0.0], 2e18),
        (np.zeros((1, 4), np.int16), GridSpec((0.0, 0.0), 1e-20, (1, 4)), X_WR, [0.5], [0.0],
         1.0),
        # float32 scalars keep some of the reference's arithmetic in float32.
        (evidence_grid, grid, X_WR, [2.45000001], [0.0], np.float32(2.5)),
        (evidence_grid, GridSpec((0.0, 0.0), np.float32(0.1), (1, 40)), X_WR, [2.45000001],
         [0.0], 2.5),
        # Flags that do not broadcast, a shape of floats, ranges that are not numbers.
        (evidence_grid, grid, X_WR, [2.0, 1.0], [0.0, 1.0], 3.0, None, np.ones((2, 1), bool)),
        (evidence_grid, GridSpec((0.0, 0.0), 0.1, (1.0, 40.0)), X_WR, [2.0], [0.0], 3.0),
        (evidence_grid, grid, X_WR, ["a"], [0.0], 3.0),
    ]
    for args in odd:
        assert_identical(outcome(evidence.update_evidence.reference, *args),
                         outcome(_compiled.update_evidence, *args))


@needs_core
def test_the_whole_step_hands_back_what_it_does_not_take():
    """Inputs the whole step's twin leaves to the reference give the
    reference's answer or error: admissible bins not HEADING_BINS long (the
    reference indexes 72 bins whatever their number), a heading so large
    that its bin overflows, an actuator status or a side no C++ long holds
    or of the wrong size, some PMFs kept but not all."""
    base = next(a for a in cases("control_step", 400)
                if a[3].tracks is None and a[2].translational_mu_mix is None)
    params, wheels, memory, observation, tau = base
    bins = dict(planned_heading=0.3, planned_clearance=None)
    variants = [
        (memory, dataclasses.replace(observation, admissible_headings=np.arange(144) % 2.0,
                                     **bins)),
        (memory, dataclasses.replace(observation, admissible_headings=np.ones(10), **bins)),
        (memory, dataclasses.replace(observation, admissible_headings=np.ones((2, 72)),
                                     **bins)),
        (dataclasses.replace(memory, alignment=np.array([1.0, 1e300, 0.0, 0.0, 0.0, 0.0])),
         observation),
        (memory, dataclasses.replace(observation, robot_state=np.array(
            [0.0, 0.0, 1.7e308, 0.0, 0.0, 0.0]), admissible_headings=np.ones(72), **bins)),
        (dataclasses.replace(memory, actuator_status=np.array([1e30, 0.0])), observation),
        (dataclasses.replace(memory, actuator_status=np.array([0.0, 0.0, 0.0])), observation),
        (dataclasses.replace(memory, rotational_h=np.ones(params.num_directions)),
         observation),
    ]
    reference = step.control_step.reference
    with np.errstate(all="ignore"):
        for held, seen in variants:
            assert_identical(outcome(reference, params, wheels, held, seen, tau),
                             outcome(_compiled.control_step, params, wheels, held, seen, tau))
