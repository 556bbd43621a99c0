"""Wall time of the control steps, kept in the Context (a per-context cache
entry), never in a System: what the run metrics report as the cost of a
step (``controller_step_ms_*``, ``control_step_ms_*``)."""

import time

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import ValueProducer


class StepTiming:
    """Wall time of each update of one system in one context: ``durations``
    [s] and the simulated ``times`` [s] at which they were made."""

    def __init__(self):
        self.durations = []
        self.times = []

    def record(self, context, start: float) -> None:
        """Appends the update begun at wall time ``start`` (``time.perf_counter()``)."""
        self.durations.append(time.perf_counter() - start)
        self.times.append(context.get_time())


def declare_step_timing(system):
    """A cache entry of ``system`` that holds a :class:`StepTiming` per
    context. It depends on nothing, so once evaluated it stays valid; the
    updates append to it."""
    return system.DeclareCacheEntry(
        "step_timing", ValueProducer(allocate=lambda: AbstractValue.Make(StepTiming()),
                                     calc=lambda context, value: None),
        prerequisites_of_calc={system.nothing_ticket()})
