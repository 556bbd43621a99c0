"""The pose planner's result: the lattice path made into poses for a follower.

The lattice path is a list of nodes: tight states (a cell and a heading bin)
and free cells (heading open, :mod:`.graph`). Through a run of free cells the
heading goes linearly from the one it entered with to the one the next tight
state (or the goal) asks for — any heading keeps the clearance there. The
robot's own pose comes first, the goal pose last. The poses are then
shortened where an omnidirectional base can go straight: from each pose to
the farthest later one whose straight interpolation (position and heading
together, sampled every half cell and every half cell of arc of the
footprint's farthest point) keeps on the map the clearance the lattice path
keeps over what it skips (at most d_s plus the comfort margin, at least the
path's own least). Last, they are resampled every cell and every heading bin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fpm_drake.fpm.planner import GridSpec
from fpm_drake.fpm.se2.state_space import HeadingBins, Lattice, axis_cells, world
from fpm_drake.fpm.se2.validity import Footprint, centred_pose_clearance, footprint_fields


@dataclass(frozen=True)
class PosePath:
    """A planned path of robot poses X_WR = (x, y, θ) in the world frame W.

    Attributes:
        X_WR: (n, 3) [m, m, rad] the poses; the first is the robot's own,
            the headings unwrapped along the path (at most a heading bin
            apart, positions at most a cell apart along x and along y).
        arc_length: (n,) [m] the path length of the positions up to each pose.
        clearance: (n,) [m] the footprint's map clearance at each pose.
        constrained: (n,) True where not every heading bin is admissible
            there: the follower must track the heading there.
        admissible: (n, K) the heading bins that keep ``kept_clearance`` at
            each position.
        bin_headings: (K,) [rad] the heading of each bin.
        kept_clearance: [m] the clearance every pose but a snapped start
            keeps: d_s less the grid slack, or less when ``relaxed``.
        relaxed: no path keeps d_s; this one keeps the largest clearance
            that any path in the searched corridor can keep.
        start_snapped: the robot's own pose does not keep the clearance; the
            path leaves from the nearest state that does (its second pose).
        goal_snapped: the goal pose does not keep the clearance; the path
            ends at the nearest state that does.
        cost: the lattice cost of the path [m-equivalent].
        nodes: the number of nodes of the lattice graph that found it.
        attempt: the corridor that found it (0 the first; len(corridors):
            every cell joined to the start).
        leads_on: (n, K) the admissible bins from which the rest of the path
            can be followed (:func:`reachable_bins`).
    """

    X_WR: np.ndarray
    arc_length: np.ndarray
    clearance: np.ndarray
    constrained: np.ndarray
    admissible: np.ndarray
    bin_headings: np.ndarray
    kept_clearance: float
    relaxed: bool
    start_snapped: bool
    goal_snapped: bool
    cost: float
    nodes: int
    attempt: int
    leads_on: np.ndarray

    @property
    def p_WR(self) -> np.ndarray:
        """(n, 2) [m] the positions."""
        return self.X_WR[:, :2]

    @property
    def length(self) -> float:
        """[m] the path length of the positions."""
        return float(self.arc_length[-1])


def signed_remainder(angle: float) -> float:
    """``angle`` wrapped to [−π, π] by the IEEE remainder: exactly odd (the
    mirror of an angle wraps to the negated result)."""
    return math.remainder(angle, 2.0 * math.pi)


def node_headings(bins_of_nodes: np.ndarray, bins: HeadingBins, start_theta: float,
                  goal_theta: float | None, sigma: int) -> tuple[np.ndarray, np.ndarray]:
    """(index, θ): the poses of a lattice path's nodes as (node index,
    unwrapped heading) pairs. ``bins_of_nodes`` (m,) is each node's bin (−1
    for a free cell). A tight node keeps its bin's heading, unwrapped from
    the previous pose the shorter way (a half turn toward ``sigma``); through
    a run of free cells the heading goes linearly from the one it entered
    with to the next tight node's (the goal's at the end; unchanged for a
    position goal), a single free cell standing twice (a turn in place)."""
    K = bins.count
    indices, thetas = [], []
    previous_theta = float(start_theta)
    previous_bin = None
    m = len(bins_of_nodes)
    i = 0
    while i < m:
        k = int(bins_of_nodes[i])
        if k >= 0:
            if previous_bin is None:
                delta = signed_remainder(float(bins.signed(k)) * bins.step - previous_theta)
                if abs(delta) == math.pi:
                    delta = sigma * math.pi
                theta = previous_theta + delta
            else:
                steps = (k - previous_bin + K // 2) % K - K // 2
                if steps == -(K // 2):
                    steps = sigma * (K // 2)
                theta = previous_theta + steps * bins.step
            indices.append(i)
            thetas.append(theta)
            previous_theta, previous_bin = theta, k
            i += 1
            continue
        j = i
        while j + 1 < m and bins_of_nodes[j + 1] < 0:
            j += 1
        if j + 1 < m:
            target_bin = int(bins_of_nodes[j + 1])
            delta = signed_remainder(float(bins.signed(target_bin)) * bins.step - previous_theta)
        elif goal_theta is not None:
            target_bin = None
            delta = signed_remainder(float(goal_theta) - previous_theta)
        else:
            target_bin, delta = None, 0.0
        if abs(delta) == math.pi:
            delta = sigma * math.pi
        run = j - i + 1
        if run == 1:
            indices += [i, i]
            thetas += [previous_theta, previous_theta + delta]
        else:
            fractions = np.arange(run) / (run - 1)
            indices += list(range(i, j + 1))
            thetas += list(previous_theta + fractions * delta)
        # The heading reached is the next tight node's bin.
        previous_theta, previous_bin = previous_theta + delta, target_bin
        i = j + 1
    return np.array(indices, dtype=np.int64), np.array(thetas)


def interpolated(a: np.ndarray, b: np.ndarray, resolution: float, reach: float,
                 bin_step: float) -> np.ndarray:
    """Poses (centred cell units, heading) from ``a`` to ``b`` straight, both
    included: at most half a cell apart, at most half a cell of arc for the
    footprint's farthest point, and among them every pose that
    :func:`resampled` puts between the two (bins ``bin_step`` apart)."""
    coarse = _segments(a, b, bin_step)
    fine = max(1, int(math.ceil(max(2.0 * math.hypot(b[0] - a[0], b[1] - a[1]),
                                    2.0 * abs(b[2] - a[2]) * reach / resolution))))
    count = coarse * int(math.ceil(fine / coarse))
    t = np.arange(count + 1)[:, None] / count
    return a[None, :] + t * (b - a)[None, :]


def shortcut(clearance: np.ndarray, grid: GridSpec, footprint: Footprint, poses: np.ndarray,
             floors: np.ndarray, comfort: float, least: float, bin_step: float) -> np.ndarray:
    """The poses (centred cell units, heading) kept where the straight moves
    between them keep at least the clearance of the path over what they skip
    (``floors``: each pose's own; at most ``comfort``, at least ``least``).
    From each kept pose the farthest such later one is searched for among
    candidates twice as far each time, then by bisection; a move from a pose
    to the next is the lattice's own and is kept."""
    reach = footprint.core_reach
    n = len(poses)

    def straight(i: int, j: int) -> bool:
        floor = max(min(comfort, float(np.min(floors[i:j + 1]))), least)
        between = interpolated(poses[i], poses[j], grid.resolution, reach, bin_step)[1:-1]
        if len(between) == 0:
            return True
        return bool(np.all(centred_pose_clearance(clearance, grid, between, footprint) >= floor))

    kept = [0]
    i = 0
    while i < n - 1:
        good, step = i + 1, 1
        bad = None
        while good + step < n:
            if straight(i, good + step):
                good += step
                step *= 2
            else:
                bad = good + step
                break
        if bad is None and good < n - 1:
            bad = n
        if bad is not None:
            low, high = good, bad
            while high - low > 1:
                middle = (low + high) // 2
                if straight(i, middle):
                    low = middle
                else:
                    high = middle
            good = low
        kept.append(good)
        i = good
    return poses[kept]


def _segments(a: np.ndarray, b: np.ndarray, bin_step: float) -> int:
    """How many pieces :func:`resampled` cuts the move from ``a`` to ``b`` into."""
    return max(1, int(math.ceil(max(abs(b[0] - a[0]), abs(b[1] - a[1]),
                                    abs(b[2] - a[2]) / bin_step) - 1e-9)))


def resampled(poses: np.ndarray, bin_step: float) -> np.ndarray:
    """The poses with poses between them at most a cell apart along x and
    along y and a heading bin apart (straight, position and heading
    together): a lattice move gains no pose between its ends."""
    pieces = [poses[:1]]
    for a, b in zip(poses[:-1], poses[1:]):
        count = _segments(a, b, bin_step)
        t = np.arange(1, count + 1)[:, None] / count
        pieces.append(a[None, :] + t * (b - a)[None, :])
    return np.vstack(pieces)


def admissible_bins(clearance: np.ndarray, grid: GridSpec, footprint: Footprint,
                    bins: HeadingBins, poses: np.ndarray, least: float) -> np.ndarray:
    """(n, K) the bins that keep ``least`` at each pose's position: the
    footprint's fields (:func:`~fpm_drake.fpm.se2.validity.footprint_fields`)
    at its nearest cells (all of them where it lies half way)."""
    rows = axis_cells(poses[:, 1], grid.shape[0])
    columns = axis_cells(poses[:, 0], grid.shape[1])
    flats = [np.clip(r, 0, grid.shape[0] - 1) * grid.shape[1] + np.clip(c, 0, grid.shape[1] - 1)
             for r in rows for c in columns]
    inside = np.ones(len(poses), dtype=bool)
    for r in rows:
        inside &= (r >= 0) & (r < grid.shape[0])
    for c in columns:
        inside &= (c >= 0) & (c < grid.shape[1])
    mask = np.zeros(grid.size, dtype=bool)
    for flat in flats:
        mask[flat] = True
    lattice = Lattice.of(grid, bins, mask.reshape(grid.shape))
    fields = footprint_fields(clearance, lattice, footprint, least + 1.0, knights=False)
    result = np.repeat(inside[:, None], bins.count, axis=1)
    for flat in flats:
        result &= (fields.clearance[:, lattice.local[flat]] >= least).T
    return result


def reachable_bins(admissible: np.ndarray, headings: np.ndarray, bins: HeadingBins,
                   goal_free: bool) -> np.ndarray:
    """(n, K) the bins of ``admissible`` (n, K) from which the rest of the
    path can be followed: at each pose, turning in place through admissible
    bins only, then to the next pose within a bin, and so on to the last
    pose at its own heading (any admissible heading with ``goal_free``).
    The path's own heading bins (``headings`` (n,) [rad]) always are.

    A heading that fits where the robot is may lead nowhere: in a corridor
    too narrow for a turn, facing the wrong way along it fits at every pose,
    and the half turn the goal needs fits only beyond the corridor's end.
    Found backwards from the last pose over the circular runs of admissible
    bins at each pose (:func:`_runs`)."""
    n, count = admissible.shape
    own = np.zeros((n, count), dtype=bool)
    for i, heading in enumerate(headings):
        own[i, bins.nearest(heading)] = True
    runs = _runs(admissible)
    result = np.zeros((n, count), dtype=bool)
    present = np.zeros(count // 2 + 2, dtype=bool)
    k = np.arange(count)
    before, after = (k - 1) % count, (k + 1) % count

    def meeting(i: int, target: np.ndarray) -> np.ndarray:
        present[:] = False
        present[runs[i][target]] = True
        present[0] = False  # not admissible
        return present[runs[i]]

    result[-1] = admissible[-1] if goal_free else meeting(n - 1, own[-1])
    result[-1] |= own[-1]
    for i in range(n - 2, -1, -1):
        reach = result[i + 1]
        result[i] = meeting(i, reach | reach[before] | reach[after]) | own[i]
    return result


def _runs(rows: np.ndarray) -> np.ndarray:
    """(n, K) for each row of ``rows`` (n, K) the label (1, 2, …) of the
    circular run of True bins each bin belongs to; 0 for False."""
    n, count = rows.shape
    shift = np.argmin(rows, axis=1)  # a False bin (0 for a row all True): no run wraps
    index = (np.arange(count)[None, :] + shift[:, None]) % count
    rolled = np.take_along_axis(rows, index, axis=1)
    starts = rolled & ~np.concatenate([np.zeros((n, 1), dtype=bool), rolled[:, :-1]], axis=1)
    labels = np.cumsum(starts, axis=1) * rolled
    result = np.empty_like(labels)
    np.put_along_axis(result, index, labels, axis=1)
    return result


def frozen(*arrays):
    """The arrays made read-only (returned as a tuple)."""
    for array in arrays:
        array.setflags(write=False)
    return arrays


def to_world(grid: GridSpec, poses_U: np.ndarray) -> np.ndarray:
    """Poses in centred cell units (n, 3) as world poses X_WR (n, 3)."""
    return np.column_stack([world(grid, poses_U[:, :2]), poses_U[:, 2]])
