"""Trajectory export: ``trajectory.csv``, ``trajectory.npz``, ``summary.json`` and
``scenario.yaml`` (the scenario as run).

``trajectory.csv`` has a header row and one row per log sample, world frame:
``t, x, y, theta, vx, vy, omega`` (pose and twist), the actual wheel speeds
(``wheel_1`` … ``wheel_n``, the model's order), the clearance, the FPM commands
(``cmd_vx, cmd_vy`` robot frame, ``phi_out``, ``v_out``, ``cmd_omega``,
``phi_ori``, ``target_heading``, ``desired_heading``), the IK's saturation scale
and, if any, the moving obstacles' positions. Numbers are written with 17
significant digits, so the CSV reads back bit for bit. ``trajectory.npz`` holds
the same columns and, when logged, every PMF per control step (``pmf_t`` and ``(steps, N)`` arrays).
"""

from __future__ import annotations

import csv
import hashlib
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from fpm_drake.fpm.validation import shown
from fpm_drake.output import atomic
from fpm_drake.output.run_folder import RUN, OwnedFolder, RunFolderError
from fpm_drake.scenario import load_scenario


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


def scenario_yaml(scenario) -> str:
    """The scenario as Drake writes it (``yaml_dump_typed``)."""

    return yaml_dump_typed(scenario)


def scenario_hash(scenario, text: str | None = None) -> str:
    """SHA-256 of the scenario as Drake writes it (``text``, if made already):
    two runs with the same hash ran the same scenario (method and mode
    included)."""
    return hashlib.sha256((scenario_yaml(scenario) if text is None else text).encode()
                          ).hexdigest()


def write_run(result: RunResult, out_dir) -> Path:
    """Writes trajectory.csv, trajectory.npz, scenario.yaml and, last,
    summary.json into ``out_dir`` (created if needed), each file atomically.
    It writes into the folder as it is: a run folder is written through
    :func:`save_run` (or an :class:`~fpm_drake.output.run_folder.OwnedFolder`'s
    staging folder), which checks that the folder is the tool's to write."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    columns = list(result.trajectory)
    rows = np.column_stack([result.trajectory[c] for c in columns])
    with atomic.atomic_file(out / CSV_NAME, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        writer.writerows([[f"{value:.17g}" for value in row] for row in rows])
    with atomic.atomic_file(out / NPZ_NAME, "wb") as handle:
        np.savez_compressed(handle, **result.trajectory, **result.pmfs)
    if result.scenario is not None:
        atomic.write_text(out / SCENARIO_NAME, result.scenario_yaml
                          or scenario_yaml(result.scenario))
    atomic.write_text(out / SUMMARY_NAME, json.dumps(result.summary, indent=2) + "\n")
    return out


def save_run(result: RunResult, out_dir, protected=()) -> Path:
    """Writes a run into ``out_dir`` the way the command line does: the
    folder must be new, empty or a run folder the tool wrote
    (:func:`~fpm_drake.output.run_folder.check_target`; never the working
    directory, the home folder or a folder of ``protected``); it is locked,
    the run is staged inside it and replaces the files of the run before."""
    with OwnedFolder(out_dir, RUN, protected=protected) as folder, \
            folder.staged() as staging:
        write_run(result, staging)
    return Path(out_dir)


REQUIRED_SUMMARY_KEYS = ("scenario", "method", "mode", "outcome", "capsule")
"""The summary keys every reader needs."""


def read_summary(run_dir) -> dict:
    """summary.json of a run folder; RunFolderError if missing or not JSON.

    A summary written before runs recorded their ``backend`` (which
    implementation ran the FPM's kernels) reads with ``backend`` None: not
    known."""
    path = Path(run_dir) / SUMMARY_NAME
    try:
        summary = json.loads(path.read_text())
    except FileNotFoundError:
        raise RunFolderError(f"{path}: no such file (not a finished run)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise RunFolderError(f"{path}: not a readable summary ({error})") from None
    if not isinstance(summary, dict):
        raise RunFolderError(f"{path}: not a summary (a JSON object is expected)")
    missing = [key for key in REQUIRED_SUMMARY_KEYS if key not in summary]
    if missing:
        raise RunFolderError(f"{path}: not a summary of this library (no key "
                             f"{', '.join(missing)})")
    capsule = summary["capsule"]
    if not (isinstance(capsule, dict) and all(
            isinstance(capsule.get(k), (int, float)) and not isinstance(capsule.get(k), bool)
            for k in ("radius", "left", "right"))):
        raise RunFolderError(f"{path}: its capsule is not {{radius, left, right}} in metres "
                             f"(got {shown(capsule)})")
    summary.setdefault("backend", None)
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

        scenario = load_scenario(run / SCENARIO_NAME)
    return RunResult(summary, trajectory, pmfs, scenario)


def load_npz_trajectory(run_dir) -> dict:
    """The trajectory columns as stored in ``trajectory.npz``."""
    with np.load(Path(run_dir) / NPZ_NAME) as npz:
        return {k: npz[k] for k in npz.files}
