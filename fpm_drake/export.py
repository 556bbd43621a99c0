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

import csv
import json
import os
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
    """

    summary: dict
    trajectory: dict
    pmfs: dict = field(default_factory=dict)
    scenario: object = None



CSV_NAME = "trajectory.csv"
NPZ_NAME = "trajectory.npz"
SUMMARY_NAME = "summary.json"
SCENARIO_NAME = "scenario.yaml"
"""The scenario as run, so that plots can be redrawn without re-simulating."""


def write_run(result: RunResult, out_dir) -> Path:
    """Writes trajectory.csv, trajectory.npz, scenario.yaml and, last and
    atomically, summary.json into ``out_dir`` (created if needed): a run folder
    with a summary.json is complete (batch resume relies on it)."""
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
        from pydrake.common.yaml import yaml_dump_typed

        (out / SCENARIO_NAME).write_text(yaml_dump_typed(result.scenario))
    partial = out / (SUMMARY_NAME + ".partial")
    partial.write_text(json.dumps(result.summary, indent=2) + "\n")
    os.replace(partial, out / SUMMARY_NAME)
    return out


def load_run(run_dir) -> RunResult:
    """Reads a run back: the CSV's columns, the NPZ's PMFs, the summary."""
    run = Path(run_dir)
    with open(run / CSV_NAME, newline="") as handle:
        reader = csv.reader(handle)
        columns = next(reader)
        data = np.array([[float(v) for v in row] for row in reader]).reshape(-1, len(columns))
    trajectory = {name: data[:, i] for i, name in enumerate(columns)}
    pmfs = {}
    npz_path = run / NPZ_NAME
    if npz_path.exists():
        with np.load(npz_path) as npz:
            pmfs = {k: npz[k] for k in npz.files if k not in trajectory}
    summary = json.loads((run / SUMMARY_NAME).read_text())
    scenario = None
    if (run / SCENARIO_NAME).exists():
        from fpm_drake.scenario import load_scenario

        scenario = load_scenario(run / SCENARIO_NAME)
    return RunResult(summary, trajectory, pmfs, scenario)


def load_npz_trajectory(run_dir) -> dict:
    """The trajectory columns as stored in ``trajectory.npz``."""
    with np.load(Path(run_dir) / NPZ_NAME) as npz:
        return {k: npz[k] for k in npz.files}
