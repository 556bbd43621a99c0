"""Batch evaluation: a suite of generated scenarios, run on a process pool or a
Dask cluster, with a results table, aggregates and the gap-width sweep.

A suite (YAML, loaded with ``yaml_load_typed`` into :class:`Suite`) lists
generator families with fixed and swept parameters, seeds and methods. Each
run is identified by ``<scenario name>__<method>`` and written to
``<out>/runs/<run id>/`` (trajectory.csv, trajectory.npz, scenario.yaml and
summary.json, written last). A rerun skips every run whose summary.json exists
(resumable); a run that raised is recorded as an "error" row and retried. Drake diagrams
do not pickle: workers receive each scenario as YAML text and build their own diagrams.

This module does not use ``from __future__ import annotations``: Drake's
YAML loader reads the dataclasses' field types at run time.
"""


import csv
import dataclasses
import inspect
import itertools
import json
import logging
import math
import multiprocessing
import re
import statistics
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed
from tqdm import tqdm

from fpm_drake.export import load_run, read_summary, scenario_hash, write_run
from fpm_drake.fpm.parameters import METHODS
from fpm_drake.fpm.validation import ParameterError, require_choice, shown
from fpm_drake.generators import (
    FAMILIES,
    gap_opening,
    generate,
    mirrored,
    passed_through,
    with_method,
)
from fpm_drake.interrupt import Interrupted, children_ignore_interrupt
from fpm_drake.metrics import wilson_interval
from fpm_drake.output import atomic
from fpm_drake.output.atomic import save_figure
from fpm_drake.output.run_folder import (
    RUN,
    SUITE,
    OwnedFolder,
    RunFolderError,
    check_target,
    is_complete_run,
)
from fpm_drake.plotting import gap_sweep_figure, pyplot
from fpm_drake.robot_model import body_half_depth
from fpm_drake.scenario import (
    SIMULATION_MODES,
    ScenarioError,
    folder_inside,
    load_scenario,
    load_typed,
    require_safe_name,
    resolve_builtin,
)
from fpm_drake.simulation import simulate

RESERVED_PARAMETERS = {"seed", "method", "mode"}
"""Generator arguments a suite sets itself (seeds, methods, mode)."""
TIMING_FIELDS = ("wall_time_s", "real_time_factor", "controller_step_ms_median",
                 "controller_step_ms_max", "control_step_ms_median", "control_step_ms_max")
"""Summary fields that measure this machine, not the run: they differ between
otherwise identical runs."""
RESULT_COLUMNS = ("run_id", "family", "method", "seed", "parameters", "mirrored", "outcome",
                  "success",
                  "passed_gap",
                  "collided", "stuck", "timeout", "time_to_goal_s", "sim_time_s",
                  "path_length_m", "min_clearance_m", "time_below_safety_distance_share",
                  "mean_abs_jerk", "mean_abs_angular_acceleration", "controller_step_ms_median",
                  "controller_step_ms_max", "control_step_ms_median", "control_step_ms_max",
                  "shortest_path_m", "barn_score", "wall_time_s", "error")


@dataclass
class SuiteEntry:
    """One generator family with its parameters."""

    # A generator family: gap, four_column_gap, corridor, random_clutter,
    # moving_crossing, mixed_world, ... (fpm_drake.generators.FAMILIES).
    family: str = "gap"
    # Fixed numeric parameters of the generator.
    params: dict[str, float] = field(default_factory=dict)
    # Numeric parameters swept: every combination of the lists is run.
    grid: dict[str, list[float]] = field(default_factory=dict)
    # Fixed text parameters (e.g. kind: walls).
    options: dict[str, str] = field(default_factory=dict)
    # The seeds to run (integers >= 0).
    seeds: list[int] = field(default_factory=lambda: [0])
    # Also run every world mirrored (y -> -y, fpm_drake.generators.mirrored;
    # its name gains _mirror): twins that measure the method's symmetry.
    mirror_twins: bool = False


@dataclass
class Suite:
    """A set of runs: the entries × their grids × seeds × methods."""

    # Identifier and the default output folder out/batch/<name>: 1-100
    # letters, digits and _ . + - (no separators, no '..').
    name: str = "suite"
    # Free text.
    description: str = ""
    # kinematic (fast, the default for sweeps) | plant.
    mode: str = "kinematic"
    # Which of capsule (Method II) and circle (Method I) to run.
    methods: list[str] = field(default_factory=lambda: ["capsule", "circle"])
    # The generator families.
    entries: list[SuiteEntry] = field(default_factory=list)


@dataclass
class RunTask:
    """One run to do (picklable: sent to pool and Dask workers; the scenario
    travels as the YAML text Drake writes, since Drake's structs in it, such as
    MultibodyPlantConfig, do not pickle)."""

    run_id: str
    family: str
    method: str
    seed: int
    parameters: dict
    scenario_yaml: str
    run_dir: str
    mirrored: bool = False

    def scenario(self):
        """The run's scenario, loaded from its YAML text."""
        return load_scenario(data=self.scenario_yaml)


def suite_path(name_or_path: str) -> Path:
    """A suite file: an existing path, or a built-in suite's name."""
    return resolve_builtin(str(name_or_path), "fpm_drake.suites", "suite")


def load_suite(name_or_path: str) -> Suite:
    """A suite from a YAML file or a built-in name (``fpm_drake/suites``)."""
    path = suite_path(name_or_path)
    suite = load_typed(Suite, path, kind="suite")
    try:
        check_suite(suite)
    except ParameterError as error:
        raise ScenarioError(f"{path}: {error}") from None
    return suite


MAX_RUNS = 10_000
"""The most runs a suite may expand to (about a day on a 2-core machine)."""


def check_suite(suite: Suite) -> None:
    """Raises ScenarioError unless the suite can be expanded: a safe name, a
    mode, methods, entries of known families with seeds, no reserved
    parameter, every required generator parameter given, at most MAX_RUNS
    runs."""
    require_safe_name("name", suite.name)
    require_choice("mode", suite.mode, SIMULATION_MODES)
    if not suite.methods:
        raise ScenarioError("methods must list at least one of capsule, circle")
    for method in suite.methods:
        require_choice("methods[]", method, METHODS)
    if not suite.entries:
        raise ScenarioError("entries is empty: a suite needs at least one generator family")
    for i, entry in enumerate(suite.entries):
        require_choice(f"entries[{i}].family", entry.family, tuple(FAMILIES))
        if not entry.seeds or any(isinstance(v, bool) or v < 0 for v in entry.seeds):
            raise ScenarioError(f"entries[{i}].seeds must list integers >= 0 (got "
                                f"{entry.seeds!r})")
        given = set(entry.params) | set(entry.grid) | set(entry.options)
        signature = inspect.signature(FAMILIES[entry.family]).parameters
        missing = sorted(name for name, parameter in signature.items()
                         if parameter.default is inspect.Parameter.empty
                         and name not in given | RESERVED_PARAMETERS)
        if missing:
            raise ScenarioError(f"entries[{i}] ({entry.family}) needs {', '.join(missing)} in "
                                f"params or grid")
        unknown = sorted(given - set(signature))
        if unknown:
            raise ScenarioError(f"entries[{i}] ({entry.family}): unknown parameter(s) "
                                f"{', '.join(unknown)}; allowed: {', '.join(signature)}")
        for key, values in entry.grid.items():
            if not values:
                raise ScenarioError(f"entries[{i}].grid.{key} is empty")
        for key, value in list(entry.params.items()) + [(k, v) for k, values in
                                                        entry.grid.items() for v in values]:
            if not math.isfinite(value):
                raise ScenarioError(f"entries[{i}] ({entry.family}).{key} must be a finite "
                                    f"number (got {shown(value)})")
        for group in ("params", "grid", "options"):
            for key in sorted(RESERVED_PARAMETERS & set(getattr(entry, group))):
                raise ScenarioError(f"entries[{i}].{group}.{key}: the suite sets this "
                                    f"(use the entry's seeds, the suite's methods or mode)")
    runs = suite_size(suite)
    if runs > MAX_RUNS:
        raise ScenarioError(f"the suite expands to {runs} runs (grids × seeds × methods); at "
                            f"most {MAX_RUNS} are accepted: split it into smaller suites")


def suite_size(suite: Suite) -> int:
    """The number of runs of a suite: per entry, the grid's points × seeds
    (twice that with mirror_twins), times the methods."""
    return len(suite.methods) * sum(
        math.prod(len(values) for values in entry.grid.values()) * len(entry.seeds)
        * (2 if entry.mirror_twins else 1) for entry in suite.entries)


def _typed(family: str, parameters: dict) -> dict:
    """YAML numbers as the generator expects them (ints where its default is an int)."""
    defaults = inspect.signature(FAMILIES[family]).parameters
    typed = {}
    for key, value in parameters.items():
        default = defaults[key].default if key in defaults else None
        if isinstance(default, bool):
            if str(value).lower() not in ("true", "false"):
                raise ScenarioError(f"{family}.{key} must be true or false (got {shown(value)})")
            typed[key] = str(value).lower() == "true"
        elif isinstance(default, int):
            if not float(value).is_integer():
                raise ScenarioError(f"{family}.{key} must be an integer (got {shown(value)})")
            typed[key] = int(value)
        else:
            typed[key] = value
    return typed


def expand_suite(suite: Suite, out_dir) -> list[RunTask]:
    """Every run of the suite, in a fixed order. Run folders are absolute paths:
    Dask workers on other machines need a file system shared with this one."""
    check_suite(suite)
    out_dir = Path(out_dir).resolve()
    tasks = []
    for i, entry in enumerate(suite.entries):
        keys = list(entry.grid)
        for values in itertools.product(*(entry.grid[k] for k in keys)):
            for seed in entry.seeds:
                parameters = _typed(entry.family, {**entry.params, **dict(zip(keys, values)),
                                                   **entry.options})
                try:
                    base = generate(entry.family, seed=int(seed), mode=suite.mode,
                                    **parameters)
                except (ParameterError, TypeError) as error:
                    raise ScenarioError(f"entries[{i}] ({entry.family}, seed {seed}, "
                                        f"{parameters}): {error}") from None
                twins = [(base, False)] + ([(mirrored(base), True)] if entry.mirror_twins
                                           else [])
                for world, is_mirror in twins:
                    for method in suite.methods:
                        run_id = f"{world.name}__{method}"
                        tasks.append(RunTask(run_id, entry.family, method, int(seed), parameters,
                                             yaml_dump_typed(with_method(world, method)),
                                             str(folder_inside(out_dir / "runs", run_id,
                                                               "run id")), is_mirror))
    ids = [t.run_id for t in tasks]
    if len(set(ids)) != len(ids):
        duplicated = sorted({i for i in ids if ids.count(i) > 1})
        raise ScenarioError(f"suite {suite.name}: runs repeat: {', '.join(duplicated[:5])}")
    return tasks


def _row(task: RunTask, summary: dict, trajectory: dict) -> dict:
    row = {"run_id": task.run_id, "family": task.family, "method": task.method,
           "seed": task.seed, "parameters": json.dumps(task.parameters, sort_keys=True),
           "mirrored": task.mirrored}
    opening = gap_opening(task.family, task.parameters)
    if opening is None or len(trajectory["x"]) < 2:
        row["passed_gap"] = None
    else:
        line_x, centre, half = opening
        if task.mirrored:  # the gap line x = const is its own mirror; its centre is not
            centre = -centre
        row["passed_gap"] = passed_through(trajectory["x"], trajectory["y"], line_x, half,
                                           centre)
    for column in RESULT_COLUMNS:
        if column not in row:
            row[column] = summary.get(column)
    return row


def run_task(task: RunTask) -> dict:
    """Runs one task (in whatever process) and writes its folder; returns its
    row. A run that raises becomes a row with outcome "error" and the message
    (and no complete run folder, so a rerun tries it again)."""
    try:
        result = simulate(task.scenario(), log_pmfs=False)
        with OwnedFolder(task.run_dir, RUN, protected=None, inside_others=True) as folder, \
                folder.staged() as staging:  # complete, or the run before as it was
            write_run(result, staging)
    except Exception as error:  # noqa: BLE001 — one failed run must not lose the suite
        row = _row(task, {"outcome": "error"}, {"x": [], "y": []})
        row["error"] = f"{type(error).__name__}: {error}"
        return row
    return _row(task, result.summary, result.trajectory)


def _finished_row(task: RunTask) -> dict | None:
    """The row of a run already done: its folder holds a complete run of the
    same scenario (hash of the scenario, method and mode included). Anything
    else — no folder, a run being written, a corrupt or truncated file,
    another scenario or mode — is run again."""
    if not is_complete_run(task.run_dir):
        return None
    try:
        if read_summary(task.run_dir).get("scenario_sha256") != scenario_hash(task.scenario()):
            return None
        run = load_run(task.run_dir)
    except (RunFolderError, ScenarioError):
        return None
    return _row(task, run.summary, run.trajectory)


def _execute_pool(tasks, workers: int, on_done):
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context)
    try:
        futures = {pool.submit(run_task, task): task for task in tasks}
        for future in as_completed(futures):
            on_done(future.result())
    except BaseException:
        # Ctrl-C (or any error): drop what has not started; the workers'
        # half-done runs leave their folders as they were (a run is moved in
        # from its staging folder only when complete).
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


SCHEDULER_TIMEOUT = 5.0
"""[s] how long to wait for a Dask scheduler to answer."""


def scheduler_address(text: str) -> str:
    """A Dask scheduler address ``tcp://host:port`` (``host:port`` accepted),
    or ScenarioError."""
    match = re.fullmatch(r"(?:(tcp|tls|inproc|ws|wss)://)?([A-Za-z0-9_.\-]+|\[[0-9a-fA-F:]+\])"
                         r":(\d{1,5})", text)
    if text == "local" or match is None or not 0 < int(match.group(3)) < 65536:
        raise ScenarioError(f"--scheduler must be 'local' or a scheduler address "
                            f"tcp://host:port (got {shown(text)})")
    return text if match.group(1) else f"tcp://{text}"


def _connect(scheduler: str):
    """A Dask client of the scheduler at ``scheduler``, or ScenarioError."""
    from dask.distributed import Client

    try:
        return Client(scheduler_address(scheduler), timeout=SCHEDULER_TIMEOUT)
    except (OSError, TimeoutError) as error:
        raise ScenarioError(f"--scheduler {scheduler}: no Dask scheduler answers there "
                            f"within {SCHEDULER_TIMEOUT:g} s ({error})") from None


def require_dask() -> None:
    """Raises ScenarioError (one line) unless Dask's distributed scheduler is
    installed."""
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        raise ScenarioError("--scheduler needs Dask's distributed scheduler, which is not "
                            "installed: pip install 'fpm_drake[cluster]' (or leave "
                            "--scheduler out for a local process pool)") from None


def _execute_dask(tasks, workers: int, scheduler: str, on_done):
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    # The workers start with Ctrl-C ignored: the whole process group gets it,
    # and this process, not each worker, stops the run (no worker tracebacks).
    with children_ignore_interrupt():
        if scheduler == "local":
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address=None,
                                   silence_logs=logging.CRITICAL)
            client = Client(cluster)
        else:
            client = _connect(scheduler)
    try:
        futures = client.map(run_task, tasks, pure=False)
        for future in as_completed(futures):
            on_done(future.result())
    except BaseException:
        # Stopping mid-run: what Dask logs while its workers are closed under
        # them is noise to the user (the runs left are simply not done).
        for name in ("distributed", "tornado", "asyncio"):
            logging.getLogger(name).setLevel(logging.CRITICAL + 1)
        client.cancel(futures)
        raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


@dataclass
class BatchResult:
    """Rows (one per run, in suite order), aggregates, and where they were written."""

    rows: list
    aggregates: list
    out_dir: Path
    skipped: int = 0
    executed: int = 0
    sweep: list = field(default_factory=list)


def run_suite(suite: Suite, out_dir, workers: int | None = None, scheduler: str | None = None,
              progress: bool = True, serial: bool = False, protected=()) -> BatchResult:
    """Runs (or resumes) a suite and writes results.csv, aggregates.csv and,
    for gap families, gap_sweep.md and gap_sweep.png.

    Args:
        suite: the suite.
        out_dir: its output folder: new, empty, or a suite folder the tool
            wrote (:func:`fpm_drake.output.run_folder.check_target`).
        workers: processes (default: one per core).
        scheduler: None for a local process pool; "local" for a Dask
            LocalCluster on loopback; or the address of a Dask scheduler.
        progress: show a progress bar.
        serial: run in this process, one after the other (for comparisons).
        protected: folders the output may neither be nor contain (the suite
            file's folder).
    """
    if workers is None:
        workers = multiprocessing.cpu_count()
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ScenarioError(f"workers must be an integer >= 1 (got {shown(workers)})")
    if scheduler is not None:
        require_dask()
        if scheduler != "local":
            _connect(scheduler).close()  # fails early, before any run or progress bar
    check_target(out_dir, SUITE, protected=protected)
    with OwnedFolder(out_dir, SUITE, protected=protected) as folder:
        return _run_suite(suite, folder, workers, scheduler, progress, serial)


def _run_suite(suite: Suite, folder: OwnedFolder, workers: int, scheduler, progress: bool,
               serial: bool) -> BatchResult:
    out = folder.folder
    tasks = expand_suite(suite, out)
    runs = out / "runs"
    folder.may_write("runs")
    runs.mkdir(exist_ok=True)
    folder.add("runs")
    rows = {}
    for task in tasks:
        finished = _finished_row(task)
        if finished is not None:
            rows[task.run_id] = finished
    todo = [t for t in tasks if t.run_id not in rows]
    bar = None
    if progress:
        bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), unit="run",
                   desc=f"suite {suite.name}")

    def on_done(row):
        rows[row["run_id"]] = row
        if bar is not None:
            bar.update(1)

    try:
        if todo:
            if serial:
                for task in todo:
                    on_done(run_task(task))
            elif scheduler is not None:
                _execute_dask(todo, workers, scheduler, on_done)
            else:
                _execute_pool(todo, workers, on_done)
    except KeyboardInterrupt:
        raise Interrupted(f"{len(rows)} of {len(tasks)} runs are finished in {runs}; the "
                          f"same command goes on from there") from None
    finally:
        if bar is not None:
            bar.close()
    ordered = [rows[t.run_id] for t in tasks]
    aggregates = aggregate(ordered)
    tables = [("results.csv", ordered, RESULT_COLUMNS),
              ("aggregates.csv", aggregates, list(aggregates[0]) if aggregates else [])]
    for name, table, columns in tables:
        write_rows(folder.may_write(name), table, columns)
        folder.add(name)
    sweep = gap_sweep(ordered)
    if sweep:
        atomic.write_text(folder.may_write("gap_sweep.md"), gap_sweep_markdown(sweep) + "\n")
        figure = gap_sweep_figure(sweep)
        save_figure(figure, folder.may_write("gap_sweep.png"), dpi=110)
        pyplot().close(figure)
        folder.add("gap_sweep.md", "gap_sweep.png")
    return BatchResult(ordered, aggregates, out, skipped=len(tasks) - len(todo),
                       executed=len(todo), sweep=sweep)


def write_rows(path: Path, rows, columns) -> None:
    """A CSV table, written atomically (a temporary file renamed into place)."""
    with atomic.atomic_file(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(columns), extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)


def read_rows(path) -> list[dict]:
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def finite_median(values):
    """The median of the finite values among ``values`` (numbers or CSV strings;
    None and "" skipped), or None if there are none."""
    values = [float(v) for v in values if v is not None and v != "" and math.isfinite(float(v))]
    return statistics.median(values) if values else None


def _flag(value) -> bool:
    return value is True or value == "True"


def aggregate(rows, by_parameters: bool = False) -> list[dict]:
    """Per family and method: rates with 95 % Wilson intervals, and medians.
    With ``by_parameters``, per family, parameters (the grid's point, e.g.
    ``junction {"angle": 1.5708, "width": 1.6}`` in the ``family`` column)
    and method."""
    groups = {}
    for row in rows:
        family = row["family"]
        if by_parameters:
            family = f"{family} {row['parameters']}"
        groups.setdefault((family, row["method"]), []).append(row)
    aggregates = []
    for (family, method), members in sorted(groups.items()):
        n = len(members)
        entry = {"family": family, "method": method, "runs": n,
                 "errors": sum(r["outcome"] == "error" for r in members)}
        for flag in ("success", "collided", "stuck", "timeout"):
            k = sum(_flag(r[flag]) for r in members)
            low, high = wilson_interval(k, n)
            entry[f"{flag}_rate"] = k / n
            entry[f"{flag}_ci_low"], entry[f"{flag}_ci_high"] = low, high
        successes = [r for r in members if _flag(r["success"])]
        entry["median_time_to_goal_s"] = finite_median(r["time_to_goal_s"] for r in successes)
        entry["median_path_length_m"] = finite_median(r["path_length_m"] for r in successes)
        entry["median_min_clearance_m"] = finite_median(r["min_clearance_m"] for r in members)
        entry["median_barn_score"] = finite_median(r["barn_score"] for r in members)
        entry["median_controller_step_ms"] = finite_median(r["controller_step_ms_median"]
                                                     for r in members)
        entry["median_control_step_ms"] = finite_median(r.get("control_step_ms_median")
                                                  for r in members)
        aggregates.append(entry)
    return aggregates


def aggregates_markdown(aggregates) -> str:
    lines = ["| family | method | runs | success (95 % CI) | collision (95 % CI) | stuck | "
             "timeout | median time to goal [s] | median path [m] | median min clearance [m] "
             "| median BARN score |",
             "|---|---|---:|---|---|---:|---:|---:|---:|---:|---:|"]

    def number(value, digits=2):
        return "–" if value is None else f"{float(value):.{digits}f}"

    for a in aggregates:
        lines.append(
            f"| {a['family']} | {a['method']} | {a['runs']} | "
            f"{a['success_rate']:.0%} ({a['success_ci_low']:.0%}–{a['success_ci_high']:.0%}) | "
            f"{a['collided_rate']:.0%} ({a['collided_ci_low']:.0%}–{a['collided_ci_high']:.0%}) "
            f"| {a['stuck_rate']:.0%} | {a['timeout_rate']:.0%} | "
            f"{number(a['median_time_to_goal_s'], 1)} | {number(a['median_path_length_m'])} | "
            f"{number(a['median_min_clearance_m'])} | {number(a['median_barn_score'])} |")
    return "\n".join(lines)


SWEEP_PARAMETER = {"gap": "width", "doorway": "width", "four_column_gap": "spacing"}
def gap_sweep(rows) -> list[dict]:
    """The narrowest gap each method passes through, per gap family (and kind).

    A width counts as passed when the robot's path crossed the gap line
    inside the opening (``passed_gap``; going round the obstacles does not
    count) without a collision. ``narrowest_passed`` is the smallest such
    width; ``passes_all_from`` the smallest from which every wider one in the
    sweep was passed too.
    """
    table = {}
    for row in rows:
        family = row["family"]
        if family not in SWEEP_PARAMETER:
            continue
        parameters = json.loads(row["parameters"])
        kind = parameters.get("kind", "wall" if family == "doorway" else "columns")
        if parameters.get("side_walls"):
            kind += " + side walls"
        angle = float(parameters.get("approach_angle", 0.0))
        if angle:
            kind += f", {math.degrees(angle):.0f}°"
        key = (family, kind, row["method"])
        table.setdefault(key, []).append((float(parameters[SWEEP_PARAMETER[family]]),
                                          _flag(row["passed_gap"]) and not _flag(
                                              row["collided"])))
    results = []
    for (family, kind, method), points in sorted(table.items()):
        widths = sorted({w for w, _ in points})
        passed = {w: all(ok for v, ok in points if v == w) for w in widths}
        narrowest = min((w for w in widths if passed[w]), default=None)
        from_all = None
        for w in reversed(widths):
            if not passed[w]:
                break
            from_all = w
        results.append({"family": family, "kind": kind, "method": method,
                        "widths_tried": len(widths), "narrowest_passed_m": narrowest,
                        "passes_all_from_m": from_all,
                        "body_limit_m": 2.0 * body_half_depth("none"),
                        "points": [(w, passed[w]) for w in widths]})
    return results


def gap_sweep_markdown(sweep) -> str:
    lines = ["| gap | method | widths tried | narrowest passed [m] | passes every width from [m] "
             "| body limit [m] |", "|---|---|---:|---:|---:|---:|"]
    for s in sweep:
        narrowest = "none" if s["narrowest_passed_m"] is None else f"{s['narrowest_passed_m']:.2f}"
        from_all = "none" if s["passes_all_from_m"] is None else f"{s['passes_all_from_m']:.2f}"
        lines.append(f"| {s['family']} ({s['kind']}) | {s['method']} | {s['widths_tried']} | "
                     f"{narrowest} | {from_all} | {s['body_limit_m']:.2f} |")
    return "\n".join(lines)


def comparable(summary_row: dict) -> dict:
    """A row without the fields that measure the machine (for equality tests)."""
    return {k: v for k, v in summary_row.items() if k not in TIMING_FIELDS}


def suite_with(suite: Suite, **changes) -> Suite:
    return dataclasses.replace(suite, **changes)
