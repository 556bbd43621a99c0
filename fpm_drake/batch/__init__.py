"""Suites of many runs: what a suite is, running it, and what its results say.

- :mod:`.suite` — the suite file (dataclasses loaded with ``yaml_load_typed``) and its
  expansion into run tasks;
- :mod:`.execution` — running the tasks (a process pool or Dask), resuming, the result
  files;
- :mod:`.aggregation` — success rates with Wilson intervals, medians, the gap sweep.
"""

from fpm_drake.batch.aggregation import (
    RESULT_COLUMNS,
    SWEEP_PARAMETER,
    TIMING_FIELDS,
    aggregate,
    aggregates_markdown,
    comparable,
    finite_median,
    gap_sweep,
    gap_sweep_markdown,
)
from fpm_drake.batch.execution import (
    SCHEDULER_TIMEOUT,
    BatchResult,
    read_rows,
    require_dask,
    run_suite,
    run_task,
    scheduler_address,
    write_rows,
)
from fpm_drake.batch.suite import (
    MAX_RUNS,
    RESERVED_PARAMETERS,
    RunTask,
    Suite,
    SuiteEntry,
    check_suite,
    expand_suite,
    load_suite,
    suite_path,
    suite_size,
    suite_with,
)

__all__ = [
    'BatchResult', 'MAX_RUNS', 'RESERVED_PARAMETERS', 'RESULT_COLUMNS', 'RunTask',
    'SCHEDULER_TIMEOUT', 'SWEEP_PARAMETER', 'Suite', 'SuiteEntry', 'TIMING_FIELDS',
    'aggregate', 'aggregates_markdown', 'check_suite', 'comparable', 'expand_suite',
    'finite_median', 'gap_sweep', 'gap_sweep_markdown', 'load_suite', 'read_rows',
    'require_dask', 'run_suite', 'run_task', 'scheduler_address', 'suite_path', 'suite_size',
    'suite_with', 'write_rows',
]
