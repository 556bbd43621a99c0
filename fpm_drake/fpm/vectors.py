"""Lengths of planar vectors on arrays, the fast way.

``np.hypot`` guards against overflow and underflow of ``x² + y²``, which
distances in metres never come near; with the pinned numpy it costs about
27 ns per element on this project's machines, ``np.sqrt(x*x + y*y)`` about
4 ns (SIMD): measured 43 µs against 7 µs for 1600 elements, the size of a
swept-clearance call (docs/design.md §6.9). The two agree within an ulp.
"""

from __future__ import annotations

import numpy as np


def squared_norm(x, y):
    """x² + y², elementwise."""
    return x * x + y * y


def norm(x, y):
    """√(x² + y²), elementwise: ``np.hypot`` without its overflow guard."""
    return np.sqrt(x * x + y * y)
