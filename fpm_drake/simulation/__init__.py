"""The closed loop: building it from a scenario, watching a run, and its results.

- :mod:`.builder` — the Diagram (world, sensors, controllers, guidance, loggers) from a
  scenario (:func:`make_closed_loop`);
- :mod:`.monitor` — the Simulator monitor that ends a run (goal, contact, stuck);
- :mod:`.results` — running it and collecting the trajectory, the metrics and the
  summary (:func:`simulate`).
"""

from fpm_drake.simulation.builder import (
    GUIDANCE_CHANNELS,
    LOG_CHANNELS,
    PMF_CHANNELS,
    ClosedLoop,
    log_columns,
    make_closed_loop,
    navigation_config,
    scenario_for,
)
from fpm_drake.simulation.monitor import (
    CONTACT_SPEED_THRESHOLD,
    EXACT_CLEARANCE,
    HEADING_PROGRESS_WEIGHT,
    OUTCOMES,
    RunMonitor,
    closing_speed_bound,
    scenario_controls_heading,
)
from fpm_drake.simulation.results import (
    goal_errors,
    path_length,
    run_closed_loop,
    simulate,
    updates_at_control_steps,
)

__all__ = [
    'CONTACT_SPEED_THRESHOLD', 'ClosedLoop', 'EXACT_CLEARANCE', 'GUIDANCE_CHANNELS',
    'HEADING_PROGRESS_WEIGHT', 'LOG_CHANNELS', 'OUTCOMES', 'PMF_CHANNELS', 'RunMonitor',
    'closing_speed_bound', 'goal_errors', 'log_columns', 'make_closed_loop',
    'navigation_config', 'path_length', 'run_closed_loop', 'scenario_controls_heading',
    'scenario_for', 'simulate', 'updates_at_control_steps',
]
