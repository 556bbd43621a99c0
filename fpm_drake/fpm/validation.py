"""Input checks that name the parameter and the allowed range.

Every user-facing value passes through these helpers so that bad input fails
early with a message such as ``capsule.radius must be > 0 (got -0.1)``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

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
        raise ParameterError(f"{name} must be finite (got {shown(value)})")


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
        raise ParameterError(f"{name} must be a number {allowed} (got {shown(value)})") from None
    if isinstance(value, bool) or not math.isfinite(number):
        bounds = "" if low is None and high is None else f" {allowed}"
        raise ParameterError(f"{name} must be a finite number{bounds} (got {shown(value)})")
    too_low = low is not None and (number < low if low_inclusive else number <= low)
    too_high = high is not None and (number > high if high_inclusive else number >= high)
    if too_low or too_high:
        raise ParameterError(f"{name} must be {allowed} (got {shown(value)})")


def require_choice(name: str, value, choices) -> None:
    if value not in choices:
        raise ParameterError(
            f"{name} must be one of {', '.join(repr(c) for c in choices)} (got {shown(value)})"
        )


BOUNDS = "bounds"
"""The dataclass field metadata key of a field's :class:`Bounds`."""


def _number(value) -> str:
    if isinstance(value, str):
        return f"`{value}`"
    if value == math.pi:
        return "π"
    if value == math.pi / 2:
        return "π/2"
    return f"{value:g}"


def shown(value, limit: int = 60) -> str:
    """``repr(value)`` for a message, cut to about ``limit`` characters (a
    message stays one readable line whatever the input holds)."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[:limit - 5]} ...{text[-1]}"


OWN_END = object()
"""For :meth:`Bounds.check`: the range end as the Bounds give it."""


@dataclass(frozen=True)
class Bounds:
    """The values a field accepts: a range (its ends numbers, or the names of
    other fields: a sibling's name, or a path from the scenario's top such as
    ``controller.control_period``), an integer range, or a set of choices.
    The one source of both the check (:func:`check_fields`) and the schema's
    "allowed" column (:mod:`fpm_drake.schema`)."""

    low: float | str | None = None
    high: float | str | None = None
    low_inclusive: bool = True
    high_inclusive: bool = True
    integer: bool = False
    choices: tuple | None = None

    def text(self) -> str:
        """The allowed values in words, e.g. ``> 0 and <= 50``."""
        if self.choices is not None:
            if self.choices == (True, False):
                return "true or false"
            return " or ".join(str(c) for c in self.choices)
        parts = []
        if self.low is not None:
            parts.append(f"{'>=' if self.low_inclusive else '>'} {_number(self.low)}")
        if self.high is not None:
            parts.append(f"{'<=' if self.high_inclusive else '<'} {_number(self.high)}")
        text = " and ".join(parts) if parts else "finite"
        return f"integer {text}" if self.integer else text

    def check(self, name: str, value, low=OWN_END, high=OWN_END) -> None:
        """Raises ParameterError unless ``value`` is allowed, with the range's
        ends resolved to ``low`` and ``high`` (numbers, or None: unbounded;
        left out: the ends as given, which must then be numbers or None)."""
        low = self._own(self.low) if low is OWN_END else low
        high = self._own(self.high) if high is OWN_END else high
        if self.choices is not None:
            if self.choices == (True, False):
                if not isinstance(value, bool):
                    raise ParameterError(f"{name} must be true or false (got {shown(value)})")
                return
            if isinstance(value, bool):
                choices = ", ".join(repr(c) for c in self.choices)
                raise ParameterError(f"{name} must be one of {choices} (got {shown(value)})")
            require_choice(name, value, self.choices)
            return
        if self.integer:
            resolved = dataclasses.replace(self, low=low, high=high)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or (
                    low is not None and value < low) or (high is not None and value > high):
                raise ParameterError(f"{name} must be an {resolved.text()} (got {shown(value)})")
            return
        require_range(name, value, low, high, self.low_inclusive, self.high_inclusive)


    @staticmethod
    def _own(end):
        if isinstance(end, str):
            raise TypeError(f"the range end {end!r} names a field: resolve it (check_fields)")
        return end


def bounded(default=dataclasses.MISSING, *, default_factory=dataclasses.MISSING,
            **bounds) -> dataclasses.Field:
    """A dataclass field with its :class:`Bounds` (the keyword arguments)."""
    return dataclasses.field(default=default, default_factory=default_factory,
                             metadata={BOUNDS: Bounds(**bounds)})


def flag(default: bool) -> dataclasses.Field:
    """A true/false dataclass field."""
    return bounded(default, choices=(True, False))


def field_bounds(cls) -> dict:
    """Field name → :class:`Bounds` of a dataclass (fields without none left out)."""
    return {f.name: f.metadata[BOUNDS] for f in dataclasses.fields(cls) if BOUNDS in f.metadata}


def _resolve(end, obj, root):
    """A range end: a number, a sibling field's value, a path from ``root``
    (None where there is no root to read it from), or None."""
    if not isinstance(end, str):
        return end
    if "." not in end:
        return getattr(obj, end)
    if root is None:
        return None
    value = root
    for part in end.split("."):
        value = getattr(value, part)
    return value


def check_fields(obj, prefix: str = "", root=None) -> None:
    """Checks every field of the dataclass ``obj`` that has :class:`Bounds`
    (``prefix`` names it in messages; ``root``, the whole scenario, resolves
    ends given as paths). Raises ParameterError naming the first bad field."""
    for name, bounds in field_bounds(type(obj)).items():
        where = f"{prefix}.{name}" if prefix else name
        bounds.check(where, getattr(obj, name), _resolve(bounds.low, obj, root),
                     _resolve(bounds.high, obj, root))
