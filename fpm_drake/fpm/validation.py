"""Input checks that name the parameter and the allowed range.

Every user-facing value passes through these helpers so that bad input fails
early with a message such as ``capsule.radius must be > 0 (got -0.1)``.
"""

from __future__ import annotations

import math

import numpy as np


class ParameterError(ValueError):
    """A parameter is outside its allowed range (a ``ValueError``)."""


def _format_range(low, high, low_inclusive, high_inclusive) -> str:
    parts = []
    if low is not None:
        parts.append(f"{'>=' if low_inclusive else '>'} {low:g}")
    if high is not None:
        parts.append(f"{'<=' if high_inclusive else '<'} {high:g}")
    return " and ".join(parts) if parts else "finite"


def require_finite(name: str, value) -> None:
    array = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(array)):
        raise ParameterError(f"{name} must be finite (got {value!r})")


def require_range(
    name: str,
    value,
    low: float | None = None,
    high: float | None = None,
    low_inclusive: bool = True,
    high_inclusive: bool = True,
) -> None:
    """Raises ParameterError unless ``low ≤ value ≤ high`` (bounds as flagged).

    NaN and infinities are always rejected.
    """
    allowed = _format_range(low, high, low_inclusive, high_inclusive)
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number {allowed} (got {value!r})") from None
    if isinstance(value, bool) or not math.isfinite(number):
        bounds = "" if low is None and high is None else f" {allowed}"
        raise ParameterError(f"{name} must be a finite number{bounds} (got {value!r})")
    too_low = low is not None and (number < low if low_inclusive else number <= low)
    too_high = high is not None and (number > high if high_inclusive else number >= high)
    if too_low or too_high:
        raise ParameterError(f"{name} must be {allowed} (got {value!r})")


def require_choice(name: str, value, choices) -> None:
    if value not in choices:
        raise ParameterError(
            f"{name} must be one of {', '.join(repr(c) for c in choices)} (got {value!r})"
        )


def require_integer(name: str, value, low: int | None = None, high: int | None = None) -> None:
    """Raises ParameterError unless ``value`` is an integer in [low, high]."""
    allowed = _format_range(low, high, True, True)
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ParameterError(f"{name} must be an integer {allowed} (got {value!r})")
    if (low is not None and value < low) or (high is not None and value > high):
        raise ParameterError(f"{name} must be an integer {allowed} (got {value!r})")
