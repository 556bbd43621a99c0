"""The pose planner's lattice graph: the states of a window of cells, their
moves with costs and clearances, as SciPy sparse matrices.

A window cell is *free* when the footprint keeps the graph's free clearance
there at every heading, over every turn and over the middle of every knight
step from it (:class:`~fpm_drake.fpm.se2.validity.FootprintFields`): d_s
less the slack plus half the longest step, so that any heading anywhere
between two free cells keeps d_s (the distance transform is 1-Lipschitz).
The heading does not matter there for validity, and the cell is one node
whose heading is left open — the robot turns as it likes while it crosses
it; the path fills the heading in — costed at its worst heading. Every
other cell — a *tight* one — has a node per heading bin that keeps the
graph's least clearance. In open space most cells are free, which keeps the
graph small; in a narrow passage all are tight and the heading is planned.

Moves (:class:`~fpm_drake.fpm.se2.state_space.MotionModel`): a step at one
heading between two tight states, between a tight state and a free cell (at
that state's heading), between two free cells; a turn by one bin at a tight
cell. Each move has a *level*: the least footprint clearance over it (both
ends, the middle of a knight step, the sweep of a turn); a move exists when
its level is at least the graph's least clearance. Its cost is its length
(or the turn's :meth:`~fpm_drake.fpm.se2.state_space.MotionModel.turn_cost`)
times the mean cost factor of its two ends. Each move is built once (from
the end where it goes along :data:`FORWARD`): Dijkstra and the walk take
the graph as undirected.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import sparse
from scipy.sparse.csgraph import connected_components

from fpm_drake.fpm.se2.route import step_priority
from fpm_drake.fpm.se2.state_space import (
    GRID_STEPS,
    KNIGHT_AXES,
    KNIGHT_STEPS,
    HeadingBins,
    Lattice,
    MotionModel,
)
from fpm_drake.fpm.se2.validity import FootprintFields

FORWARD = ((0, 1), (1, 1), (1, 0), (1, -1)) + KNIGHT_AXES
"""The steps (rows, columns) a move is built along (the others are their
reverses)."""


@dataclass(frozen=True)
class LatticeGraph:
    """The moves between a lattice's states.

    Attributes:
        lattice: the window's cells × heading bins.
        free: (n,) the window cells where the heading does not matter.
        node: ((K + 1)·n,) each state's node (−1: none): state ``k·n + c``
            is bin k at window cell c (tight cells), ``K·n + c`` the free
            cell c.
        states: (v,) each node's state (the inverse of ``node``).
        level: (v,) [m] each node's footprint clearance (its least over
            every heading for a free cell).
        half: (v, v) each move's cost once (CSR).
        move_level: (nnz,) [m] each move's level, aligned with ``half.data``.
        sigma: the world's chirality (tie-break ranks, :func:`move_ranks`).
    """

    lattice: Lattice
    free: np.ndarray
    node: np.ndarray
    states: np.ndarray
    level: np.ndarray
    half: sparse.csr_matrix
    move_level: np.ndarray
    sigma: int

    def restricted(self, least: float) -> sparse.csr_matrix:
        """``half`` with only the moves whose level is at least ``least``."""
        keep = self.move_level >= least
        if keep.all():
            return self.half
        rows = np.repeat(np.arange(len(self.states)), np.diff(self.half.indptr))
        counts = np.bincount(rows[keep], minlength=len(self.states))
        indptr = np.concatenate([[0], np.cumsum(counts)])
        return sparse.csr_matrix((self.half.data[keep], self.half.indices[keep], indptr),
                                 shape=self.half.shape)

    def joined(self, least: float, sources: np.ndarray, targets: np.ndarray) -> bool:
        """Whether the moves of level at least ``least`` join a node of
        ``sources`` to one of ``targets`` (SciPy's connected components)."""
        if len(sources) == 0 or len(targets) == 0:
            return False
        _, labels = connected_components(self.restricted(least), directed=False)
        return bool(np.isin(labels[sources], labels[targets]).any())


def bin_rank(bins: HeadingBins, k, sigma: int) -> np.ndarray:
    """Each bin's tie-break rank: nearer heading 0 first, then the ``sigma``
    side; the mirrored bin with −sigma has the same rank."""
    s = bins.signed(k)
    return 2 * np.abs(s) + np.where(sigma * s >= 0, 0, 1)


def free_cells(fields: FootprintFields, clearance: float) -> tuple[np.ndarray, np.ndarray]:
    """((n,) the window cells whose footprint keeps ``clearance`` at every
    heading, over every turn and over the middle of every knight step, (n,)
    [m] the least of those over each cell)."""
    least = np.minimum(fields.clearance.min(axis=0), fields.turning.min(axis=0))
    if fields.midpoints is not None:
        least = np.minimum(least, fields.midpoints.min(axis=(0, 1)))
    return least >= clearance, least


def lattice_graph(lattice: Lattice, fields: FootprintFields, factor: np.ndarray,
                  free_factor: np.ndarray, motion: MotionModel, reach: float, least: float,
                  free_clearance: float, sigma: int) -> LatticeGraph:
    """The :class:`LatticeGraph` of the moves of level at least ``least``
    over ``lattice`` with ``fields``: ``factor`` (K, n) the states' cost
    factors and ``free_factor`` (n,) the free cells' (≥ 1), ``reach`` [m] the
    footprint's (for the turn cost), ``free_clearance`` [m] what a free cell
    keeps, ``sigma`` the world's chirality."""
    bins, grid = lattice.bins, lattice.grid
    K, n = bins.count, len(lattice.cells)
    steps = motion.steps
    forward = [m for m, step in enumerate(steps) if step in FORWARD]
    lengths = motion.step_lengths(grid.resolution)
    turn = motion.turn_cost(bins, reach)
    neighbours = lattice.neighbours(steps)
    free, free_level = free_cells(fields, free_clearance)
    clearance = fields.clearance.ravel()
    flat_factor = factor.ravel()
    midpoints = (None if fields.midpoints is None
                 else fields.midpoints.reshape(len(KNIGHT_AXES), -1))

    # Nodes: the tight states keeping ``least``, then the free cells.
    tight_states = np.flatnonzero((fields.clearance >= least) & ~free[None, :])
    free_list = np.flatnonzero(free)
    states = np.concatenate([tight_states, K * n + free_list])
    node = np.full((K + 1) * n, -1, dtype=np.int64)
    node[states] = np.arange(len(states))
    level = np.concatenate([clearance[tight_states], free_level[free_list]])
    # As a state, a free cell reads its least clearance and its factor.
    state_level = np.concatenate([clearance, free_level])
    state_factor = np.concatenate([flat_factor, free_factor])

    # Tight rows: the forward steps (to a tight state or a free cell), the turn by +1.
    k, c = np.divmod(tight_states, n)
    base = k * n
    own_level, own_factor = clearance[tight_states], flat_factor[tight_states]
    slots = len(forward) + 1
    v = len(tight_states)
    targets = np.empty((v, slots), dtype=np.int64)
    weights = np.empty((v, slots))
    levels = np.empty((v, slots))
    for slot, m in enumerate(forward):
        other = neighbours[m][c]
        inside = other >= 0
        o = np.where(inside, other, 0)
        state = np.where(free[o], K * n + o, base + o)
        move = np.minimum(own_level, state_level[state])
        middle = _middle(midpoints, steps[m], base + c, base + o)
        if middle is not None:
            move = np.minimum(move, middle)
        targets[:, slot] = np.where(inside & (move >= least), node[state], -1)
        levels[:, slot] = move
        weights[:, slot] = (0.5 * lengths[m]) * (own_factor + state_factor[state])
    up = ((k + 1) % K) * n + c
    move = fields.turning.ravel()[tight_states]
    targets[:, -1] = np.where(move >= least, node[up], -1)
    levels[:, -1] = move
    weights[:, -1] = (0.5 * turn) * (own_factor + flat_factor[up])
    keep = targets >= 0
    kept = np.flatnonzero(keep)

    # Free rows: the forward steps to a free cell, or to each tight state of the cell.
    sources, ends, costs, moves = [], [], [], []
    for m in forward:
        other = neighbours[m][free_list]
        inside = other >= 0
        o = np.where(inside, other, 0)
        to_free = inside & free[o]
        sources.append(node[K * n + free_list[to_free]])
        ends.append(node[K * n + o[to_free]])
        costs.append((0.5 * lengths[m]) * (free_factor[free_list[to_free]]
                                           + free_factor[o[to_free]]))
        moves.append(np.minimum(free_level[free_list[to_free]], free_level[o[to_free]]))
        to_tight = inside & ~free[o]
        if not to_tight.any():
            continue
        cells, others = free_list[to_tight], o[to_tight]
        kk = np.arange(K)[:, None]
        state = kk * n + others[None, :]
        end = node[state]
        move = np.minimum(clearance[state], free_level[cells][None, :])
        middle = _middle(midpoints, steps[m], kk * n + cells[None, :], state)
        if middle is not None:
            move = np.minimum(move, middle)
        ok = (end >= 0) & (move >= least)
        sources.append(np.broadcast_to(node[K * n + cells][None, :], ok.shape)[ok])
        ends.append(end[ok])
        costs.append(((0.5 * lengths[m]) * (free_factor[cells][None, :]
                                            + flat_factor[state]))[ok])
        moves.append(move[ok])
    free_sources = np.concatenate(sources) if sources else np.zeros(0, dtype=np.int64)
    order = np.argsort(free_sources, kind="stable")
    free_counts = np.bincount(free_sources - v, minlength=len(free_list))

    def joined_up(tight_part, free_parts):
        rest = np.concatenate(free_parts)[order] if free_parts else np.zeros(0)
        return np.concatenate([tight_part.ravel()[kept], rest])

    indptr = np.concatenate([[0], np.cumsum(np.concatenate([keep.sum(axis=1), free_counts]))])
    half = sparse.csr_matrix((joined_up(weights, costs),
                              joined_up(targets, ends).astype(np.int32), indptr),
                             shape=(len(states), len(states)))
    move_level = joined_up(levels, moves)
    for array in (free, node, states, level, move_level):
        array.setflags(write=False)
    return LatticeGraph(lattice, free, node, states, level, half, move_level, sigma)


def _middle(midpoints, step, source, target):
    """The clearance at the middle of a knight ``step`` from ``source`` to
    ``target`` (states, broadcast), or None for a grid step: stored at the
    end from which the step goes along one of KNIGHT_AXES."""
    if midpoints is None:
        return None
    di, dj = step
    if (di, dj) in KNIGHT_AXES:
        return midpoints[KNIGHT_AXES.index((di, dj))][source]
    if (-di, -dj) in KNIGHT_AXES:
        return midpoints[KNIGHT_AXES.index((-di, -dj))][target]
    return None


def move_ranks(graph: LatticeGraph, node: int, ends: np.ndarray) -> np.ndarray:
    """The tie-break ranks of the moves from ``node`` to ``ends`` (smaller
    first): by the step (:func:`~fpm_drake.fpm.se2.route.step_priority`;
    a turn after every step, toward the chirality's side first), then by
    the bin entered (:func:`bin_rank`). The mirror of a move with the
    mirrored chirality has the same rank."""
    lattice = graph.lattice
    K, n = lattice.bins.count, len(lattice.cells)
    states = graph.states[np.concatenate([[node], ends])]
    k, c = np.divmod(states, n)
    rows, columns = lattice.rows_columns(c)
    di, dj = rows[1:] - rows[0], columns[1:] - columns[0]
    step_rank = _step_ranks(graph.sigma)[(di + 2) * 5 + dj + 2]
    turn = np.where((k[0] < K) & (k[1:] < K), (k[1:] - k[0]) % K, 0)
    turn_rank = np.where(turn == 0, 0, np.where((turn == 1) == (graph.sigma > 0), 1, 2))
    entered = np.where(k[1:] >= K, -1, bin_rank(lattice.bins, np.minimum(k[1:], K - 1),
                                                graph.sigma))
    return (step_rank * 3 + turn_rank) * (2 * K + 2) + entered + 1


def _step_ranks(sigma: int) -> np.ndarray:
    """(25,) the rank of each step (di, dj) in [−2, 2]², at (di + 2)·5 + dj + 2
    (16 for no step: a turn)."""
    steps = GRID_STEPS + KNIGHT_STEPS
    table = np.full(25, len(steps), dtype=np.int64)
    for (di, dj), rank in zip(steps, step_priority(steps, sigma)):
        table[(di + 2) * 5 + dj + 2] = rank
    table[12] = len(steps)
    return table


def walk(graph: LatticeGraph, half: sparse.csr_matrix, to_go: np.ndarray, start: int
         ) -> np.ndarray | None:
    """(m,) the nodes from ``start`` to a node of cost to go 0 over the moves
    of ``half`` (each stored once, :meth:`LatticeGraph.restricted`): each
    move to the neighbour of least cost plus cost to go, exact ties by
    :func:`move_ranks`; None if the start is not joined."""
    if not math.isfinite(to_go[start]):
        return None
    other = half.T.tocsr()
    matrices = ((half.indptr, half.indices, half.data),
                (other.indptr, other.indices, other.data))
    path = [start]
    node = start
    while to_go[node] > 0.0 and len(path) <= len(to_go):
        ends = np.concatenate([indices[indptr[node]:indptr[node + 1]]
                               for indptr, indices, _ in matrices])
        cost = np.concatenate([data[indptr[node]:indptr[node + 1]]
                               for indptr, _, data in matrices])
        value = cost + to_go[ends]
        best = value.min()
        if not math.isfinite(best):
            return None
        tied = np.flatnonzero(value == best)
        if len(tied) > 1:
            tied = tied[[int(np.argmin(move_ranks(graph, node, ends[tied])))]]
        node = int(ends[tied[0]])
        path.append(node)
    return np.array(path, dtype=np.int64)
