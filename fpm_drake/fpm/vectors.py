"""Lengths of planar vectors on arrays, the fast way.

``np.hypot`` guards against overflow and underflow of ``x² + y²``, which
distances in metres never come near, and it is not vectorised with the
pinned numpy; ``np.sqrt(x*x + y*y)`` is (SIMD), several times cheaper per
element (docs/design.md §6.9 has the measurement). The two agree within an
ulp.
"""

from __future__ import annotations

import numpy as np


def squared_norm(x, y):
    """x² + y², elementwise."""
    return x * x + y * y


def norm(x, y):
    """√(x² + y²), elementwise: ``np.hypot`` without its overflow guard."""
    return np.sqrt(x * x + y * y)
