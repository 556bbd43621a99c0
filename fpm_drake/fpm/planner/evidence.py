"""The evidence of a sensed occupancy map: range-scan hits add to a cell,
beams passing through it take away, bounded either way."""

from __future__ import annotations

import numpy as np

from fpm_drake.fpm.backend import kernel
from fpm_drake.fpm.planner.grid import GridSpec

EVIDENCE_HIT = 3


EVIDENCE_MISS = 1


EVIDENCE_LIMIT = 12
"""The sensed map's per-cell evidence: +HIT where a beam ended, −MISS on the
cells a beam crossed, kept within ±LIMIT; a cell is occupied while its
evidence is positive. A static obstacle, hit in every scan, stays occupied; a
moving one is cleared after a few scans see through where it was."""


@kernel
def update_evidence(evidence: np.ndarray, grid: GridSpec, X_WR, ranges, directions_R,
                    max_range: float, movers=None, movable=None) -> np.ndarray:
    """The evidence grid after one range scan from pose ``X_WR``: the end cell
    of every valid beam that hit something (a range short of max_range by
    more than half a cell: a beam that returned nothing reads max_range)
    gains EVIDENCE_HIT; every cell a valid beam crossed before its end loses
    EVIDENCE_MISS. Invalid beams (NaN, negative) change nothing. Hits on
    ``movers`` — (centres (m, 2), reach (m,)), e.g. the tracked moving
    obstacles grown by a margin — mark nothing, and what the movers left
    before they were tracked is cleared: the map is of what stays. So do the
    beams ``movable`` flags (``RangeScan.hit_movable``: another robot), from
    the first scan that sees it, before any track of it exists."""
    ranges = np.asarray(ranges, dtype=float)
    valid = np.isfinite(ranges) & (ranges >= 0.0)
    ranges = np.where(valid, np.minimum(ranges, max_range), 0.0)
    x, y, theta = map(float, X_WR[:3])
    angles = theta + np.asarray(directions_R, dtype=float)
    u_x, u_y = np.cos(angles), np.sin(angles)
    step = grid.resolution
    samples = np.arange(0.5 * step, max_range, step)
    # Free space: points along each beam short of its end (by a cell).
    before = valid[:, None] & (samples[None, :] < ranges[:, None] - step)
    fx = x + u_x[:, None] * samples[None, :]
    fy = y + u_y[:, None] * samples[None, :]
    free = grid.flat_cells_xy(fx[before], fy[before])
    new = evidence.astype(np.int16, order="C", copy=True)  # (ravel below is a view)
    hit = valid & (ranges < max_range - 0.5 * step)
    if movable is not None:
        hit &= ~np.asarray(movable, dtype=bool)
    hx, hy = x + u_x[hit] * ranges[hit], y + u_y[hit] * ranges[hit]
    if movers is not None and len(movers[0]):
        centres, reach = np.asarray(movers[0], float), np.asarray(movers[1], float)
    else:
        centres, reach = np.zeros((0, 2)), np.zeros(0)
    if len(centres):
        on_mover = np.any(np.hypot(hx[:, None] - centres[None, :, 0],
                                   hy[:, None] - centres[None, :, 1]) <= reach[None], axis=1)
        hx, hy = hx[~on_mover], hy[~on_mover]
    occupied = grid.flat_cells_xy(hx, hy)
    # Only the cells the scan touched change (the others are within the
    # limits already). A cell indexed twice in ``a[index] -= 1`` changes once:
    # each free cell loses MISS once, each hit cell gains HIT once.
    hit_cells = np.zeros(grid.size, dtype=bool)
    hit_cells[occupied] = True
    free = free[~hit_cells[free]]
    flat = new.ravel()
    flat[free] -= EVIDENCE_MISS
    flat[occupied] += EVIDENCE_HIT
    for cells in (free, occupied):
        flat[cells] = np.minimum(np.maximum(flat[cells], -EVIDENCE_LIMIT), EVIDENCE_LIMIT)
    if len(centres):
        # What a mover left behind before it was known to move is cleared.
        xs, ys = grid.centres()
        for (cx, cy), r in zip(centres, reach):
            j0, j1 = np.searchsorted(xs, [cx - r, cx + r])
            i0, i1 = np.searchsorted(ys, [cy - r, cy + r])
            if j0 < j1 and i0 < i1:
                gx, gy = np.meshgrid(xs[j0:j1], ys[i0:i1])
                block = new[i0:i1, j0:j1]
                inside = np.hypot(gx - cx, gy - cy) <= r
                block[inside] = np.minimum(block[inside], 0)
    return new
