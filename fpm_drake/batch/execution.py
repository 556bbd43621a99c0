"""Running a suite: each task in a process pool or on a Dask cluster, finished
runs kept and skipped on a rerun, the result tables written atomically."""

import csv
import json
import logging
import multiprocessing
import re
import shutil
from dataclasses import dataclass, field
from pathlib import Path

from tqdm import tqdm

from fpm_drake.batch.aggregation import RESULT_COLUMNS, aggregate, gap_sweep, gap_sweep_markdown
from fpm_drake.batch.suite import RunTask, Suite, expand_suite
from fpm_drake.export import load_run, read_summary, scenario_hash, write_run
from fpm_drake.fpm.validation import shown
from fpm_drake.generators import (
    gap_opening,
    passed_through,
)
from fpm_drake.interrupt import Interrupted, children_ignore_interrupt
from fpm_drake.output import atomic
from fpm_drake.output.atomic import save_figure
from fpm_drake.output.run_folder import (
    MARKER,
    RUN,
    STAGING,
    SUITE,
    OwnedFolder,
    RunFolderError,
    check_target,
    is_complete_run,
)
from fpm_drake.plotting import gap_sweep_figure, pyplot
from fpm_drake.scenario import (
    ScenarioError,
)
from fpm_drake.simulation import simulate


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
    """Runs the tasks on a pool of ``workers`` processes. The workers ignore
    SIGINT (a Ctrl-C at the terminal reaches the whole process group): this
    process takes it and terminates the pool; the workers' half-done runs
    leave their folders as they were (a run is moved in from its staging
    folder only when complete)."""
    context = multiprocessing.get_context("spawn")
    with children_ignore_interrupt():
        pool = context.Pool(workers)
    try:
        for row in pool.imap_unordered(run_task, tasks):
            on_done(row)
    except BaseException:
        pool.terminate()
        raise
    else:
        pool.close()
    finally:
        pool.join()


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
        # A worker stopped while it wrote leaves its run's staging folder;
        # the suite's lock is held, so no one else writes in these folders.
        for task in todo:
            shutil.rmtree(Path(task.run_dir) / MARKER / STAGING, ignore_errors=True)
        finished = sum(is_complete_run(task.run_dir) for task in tasks)
        raise Interrupted(f"{finished} of {len(tasks)} runs are finished in {runs}; the "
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
