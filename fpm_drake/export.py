"""Trajectory export: ``trajectory.csv``, ``trajectory.npz``, ``summary.json`` and
``scenario.yaml`` (the scenario as run).

``trajectory.csv`` has a header row and one row per log sample, world frame:
``t, x, y, theta, vx, vy, omega`` (pose and twist), the four actual wheel
speeds, the clearance, the FPM commands (``cmd_vx, cmd_vy`` robot frame,
``phi_out``, ``v_out``, ``cmd_omega``, ``phi_ori``, ``target_heading``,
``desired_heading``), the IK's saturation scale and, if any, the moving
obstacles' positions. Numbers are written with 17 significant digits, so the
CSV reads back bit for bit. ``trajectory.npz`` holds the same columns and,
when logged, every PMF per control step (``pmf_t`` and ``(steps, N)`` arrays).
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import json
import os
import shutil
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class RunResult:
    """A finished run.

    Attributes:
        summary: the content of ``summary.json``.
        trajectory: column name → array, sampled at the log period.
        pmfs: PMF channel → (steps, N) array, plus ``pmf_t`` (empty if not logged).
        scenario: the scenario as run (method and mode applied).
        scenario_yaml: ``scenario`` as Drake writes it (what ``scenario.yaml``
            holds and ``scenario_sha256`` hashes), if already made: for a world
            of 1000 columns writing it costs 0.7 s.
    """

    summary: dict
    trajectory: dict
    pmfs: dict = field(default_factory=dict)
    scenario: object = None
    scenario_yaml: str | None = None



CSV_NAME = "trajectory.csv"
NPZ_NAME = "trajectory.npz"
SUMMARY_NAME = "summary.json"
SCENARIO_NAME = "scenario.yaml"
"""The scenario as run, so that plots can be redrawn without re-simulating."""


class RunFolderError(OSError):
    """A run folder cannot be written or read (one line naming it)."""


def scenario_yaml(scenario) -> str:
    """The scenario as Drake writes it (``yaml_dump_typed``)."""
    from pydrake.common.yaml import yaml_dump_typed

    return yaml_dump_typed(scenario)


def scenario_hash(scenario, text: str | None = None) -> str:
    """SHA-256 of the scenario as Drake writes it (``text``, if made already):
    two runs with the same hash ran the same scenario (method and mode
    included)."""
    return hashlib.sha256((scenario_yaml(scenario) if text is None else text).encode()
                          ).hexdigest()


def check_writable(folder) -> Path:
    """Raises RunFolderError unless ``folder`` is (or can become) a writable
    folder: not a file, under no file, on a writable disk. Creates it."""
    folder = Path(folder)
    for ancestor in [folder, *folder.parents]:
        if ancestor.exists() and not ancestor.is_dir():
            raise RunFolderError(f"{folder}: {ancestor} is a file, not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = tempfile.NamedTemporaryFile(dir=folder, prefix=".write-test-", delete=True)
        probe.close()
    except OSError as error:
        raise RunFolderError(f"{folder}: cannot be written ({error.strerror or error})") from None
    return folder


def check_run_folder(folder) -> Path:
    """Raises RunFolderError unless a run can be written to ``folder``: a
    folder or nothing there (never a file, never under one), on a writable
    disk."""
    folder = Path(folder)
    for ancestor in [folder, *folder.parents]:
        if ancestor.exists() and not ancestor.is_dir():
            raise RunFolderError(f"{folder}: {ancestor} is a file, not a folder")
    try:
        check_writable(folder.parent)
    except RunFolderError as error:
        raise RunFolderError(f"{folder}: cannot be written there ({error})") from None
    return folder


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@contextlib.contextmanager
def folder_lock(folder):
    """Holds ``<folder>.lock`` (beside the folder) for the block: a second run
    into the same folder is refused while the first runs; a lock left by a
    process that no longer exists is taken over."""
    folder = Path(folder)
    lock = folder.parent / f".{folder.name}.lock"
    check_writable(folder.parent)
    for _ in range(2):
        try:
            descriptor = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            try:
                holder = int(lock.read_text().strip() or 0)
            except (OSError, ValueError):
                holder = 0
            if holder and holder != os.getpid() and _alive(holder):
                raise RunFolderError(f"{folder} is in use by process {holder} (its lock: {lock})"
                                     ) from None
            lock.unlink(missing_ok=True)  # stale
            continue
        with os.fdopen(descriptor, "w") as handle:
            handle.write(str(os.getpid()))
        break
    else:
        raise RunFolderError(f"{folder}: its lock {lock} cannot be taken")
    try:
        yield folder
    finally:
        lock.unlink(missing_ok=True)


@contextlib.contextmanager
def staged_folder(folder):
    """A temporary folder beside ``folder`` to write a run into; on success it
    replaces ``folder`` whole (old files do not survive a rerun), on an error
    or Ctrl-C it is removed and ``folder`` is left as it was: no half-written
    run ever sits where a finished one is expected."""
    folder = check_run_folder(folder)
    staging = Path(tempfile.mkdtemp(prefix=f".{folder.name}.partial-", dir=folder.parent))
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    old = None
    if folder.exists():
        old = folder.parent / f".{folder.name}.old-{os.getpid()}"
        shutil.rmtree(old, ignore_errors=True)
        os.replace(folder, old)
    os.replace(staging, folder)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def write_run(result: RunResult, out_dir) -> Path:
    """Writes trajectory.csv, trajectory.npz, scenario.yaml and, last,
    summary.json into ``out_dir`` (created if needed). Callers that replace a
    run write into a :func:`staged_folder`."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    columns = list(result.trajectory)
    rows = np.column_stack([result.trajectory[c] for c in columns])
    with open(out / CSV_NAME, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        writer.writerows([[f"{value:.17g}" for value in row] for row in rows])
    np.savez_compressed(out / NPZ_NAME, **result.trajectory, **result.pmfs)
    if result.scenario is not None:
        (out / SCENARIO_NAME).write_text(result.scenario_yaml
                                         or scenario_yaml(result.scenario))
    partial = out / (SUMMARY_NAME + ".partial")
    partial.write_text(json.dumps(result.summary, indent=2) + "\n")
    os.replace(partial, out / SUMMARY_NAME)
    return out


def read_summary(run_dir) -> dict:
    """summary.json of a run folder; RunFolderError if missing or not JSON."""
    path = Path(run_dir) / SUMMARY_NAME
    try:
        summary = json.loads(path.read_text())
    except FileNotFoundError:
        raise RunFolderError(f"{path}: no such file (not a finished run)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise RunFolderError(f"{path}: not a readable summary ({error})") from None
    if not isinstance(summary, dict):
        raise RunFolderError(f"{path}: not a summary (a JSON object is expected)")
    return summary


REQUIRED_COLUMNS = ("t", "x", "y", "theta")
"""The trajectory columns every reader needs."""


def load_run(run_dir) -> RunResult:
    """Reads a run back: the CSV's columns, the NPZ's PMFs, the summary. A
    missing, truncated or corrupt file is a RunFolderError naming it."""
    run = Path(run_dir)
    path = run / CSV_NAME
    try:
        with open(path, newline="") as handle:
            reader = csv.reader(handle)
            columns = next(reader)
            values = [[float(v) for v in row] for row in reader]
        if not values or any(len(row) != len(columns) for row in values):
            raise ValueError("rows missing or of the wrong length")
    except FileNotFoundError:
        raise RunFolderError(f"{path}: no such file") from None
    except (OSError, StopIteration, ValueError, UnicodeDecodeError) as error:
        raise RunFolderError(f"{path}: truncated or corrupt ({error or 'empty'})") from None
    missing = [name for name in REQUIRED_COLUMNS if name not in columns]
    if missing:
        raise RunFolderError(f"{path}: not a trajectory of this library (no column "
                             f"{', '.join(missing)})")
    data = np.array(values).reshape(-1, len(columns))
    trajectory = {name: data[:, i] for i, name in enumerate(columns)}
    pmfs = {}
    npz_path = run / NPZ_NAME
    if npz_path.exists():
        try:
            with np.load(npz_path) as npz:
                pmfs = {k: npz[k] for k in npz.files if k not in trajectory}
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as error:
            raise RunFolderError(f"{npz_path}: truncated or corrupt ({error})") from None
    summary = read_summary(run)
    scenario = None
    if (run / SCENARIO_NAME).exists():
        from fpm_drake.scenario import load_scenario

        scenario = load_scenario(run / SCENARIO_NAME)
    return RunResult(summary, trajectory, pmfs, scenario)


def load_npz_trajectory(run_dir) -> dict:
    """The trajectory columns as stored in ``trajectory.npz``."""
    with np.load(Path(run_dir) / NPZ_NAME) as npz:
        return {k: npz[k] for k in npz.files}
