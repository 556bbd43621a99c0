"""Batch runner: a tiny suite end to end, resume, and pool / Dask = serial."""

import filecmp
import json
from pathlib import Path

import pytest

from fpm_drake.batch import (
    RESULT_COLUMNS,
    Suite,
    SuiteEntry,
    aggregate,
    comparable,
    expand_suite,
    gap_sweep,
    load_suite,
    read_rows,
    run_suite,
)
from fpm_drake.scenario import ScenarioError, builtin_names

TINY = Suite(name="tiny", mode="kinematic", methods=["capsule", "circle"], entries=[
    SuiteEntry(family="gap", grid={"width": [1.1, 1.9]}, params={"duration": 30.0}, seeds=[0]),
    SuiteEntry(family="moving_crossing", params={"count": 2, "duration": 30.0}, seeds=[1]),
])


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    return run_suite(TINY, out, progress=False, serial=True)


def test_tiny_suite_end_to_end(serial_run):
    rows = serial_run.rows
    assert len(rows) == 6 and serial_run.executed == 6
    assert [r["method"] for r in rows] == ["capsule", "circle"] * 3
    table = read_rows(serial_run.out_dir / "results.csv")
    assert [r["run_id"] for r in table] == [r["run_id"] for r in rows]
    assert list(table[0]) == list(RESULT_COLUMNS)
    for row in rows:
        run = serial_run.out_dir / "runs" / row["run_id"]
        summary = json.loads((run / "summary.json").read_text())
        assert summary["outcome"] == row["outcome"]
        assert (run / "trajectory.csv").is_file() and (run / "scenario.yaml").is_file()
    aggregates = read_rows(serial_run.out_dir / "aggregates.csv")
    assert {(a["family"], a["method"]) for a in aggregates} == {
        ("gap", "capsule"), ("gap", "circle"), ("moving_crossing", "capsule"),
        ("moving_crossing", "circle")}
    for a in serial_run.aggregates:
        assert 0.0 <= a["success_ci_low"] <= a["success_rate"] <= a["success_ci_high"] <= 1.0
    sweep = gap_sweep(rows)
    assert {s["method"] for s in sweep} == {"capsule", "circle"}


def test_aggregates_per_grid_point(serial_run):
    """``by_parameters`` splits a family's runs by their parameters: the two
    gap widths of the tiny suite become rows of their own, whose runs and
    successes add up to the family's."""
    per_family = {(a["family"], a["method"]): a for a in aggregate(serial_run.rows)}
    per_point = aggregate(serial_run.rows, by_parameters=True)
    gaps = [a for a in per_point if a["family"].startswith("gap ")]
    assert sorted({a["family"] for a in gaps}) == ['gap {"duration": 30.0, "width": 1.1}',
                                                   'gap {"duration": 30.0, "width": 1.9}']
    for method in ("capsule", "circle"):
        mine = [a for a in gaps if a["method"] == method]
        assert sum(a["runs"] for a in mine) == per_family[("gap", method)]["runs"]
        successes = sum(a["success_rate"] * a["runs"] for a in mine)
        assert successes == pytest.approx(per_family[("gap", method)]["success_rate"]
                                          * per_family[("gap", method)]["runs"])


def test_resume_skips_finished_runs(serial_run, tmp_path):
    import shutil

    out = tmp_path / "resume"
    shutil.copytree(serial_run.out_dir, out)
    first = sorted((out / "runs").iterdir())[0]
    shutil.rmtree(first)  # one run lost: only it is run again
    again = run_suite(TINY, out, progress=False, serial=True)
    assert again.executed == 1 and again.skipped == 5
    assert [comparable(r) for r in again.rows] == [comparable(r) for r in serial_run.rows]


@pytest.mark.slow
def test_process_pool_gives_the_serial_results(serial_run, tmp_path):
    pooled = run_suite(TINY, tmp_path / "pool", workers=2, progress=False)
    assert pooled.executed == 6
    assert [comparable(r) for r in pooled.rows] == [comparable(r) for r in serial_run.rows]
    # Bit for bit: every trajectory the pool wrote equals the serial one.
    for row in serial_run.rows:
        name = Path("runs") / row["run_id"] / "trajectory.csv"
        assert filecmp.cmp(serial_run.out_dir / name, pooled.out_dir / name, shallow=False)


@pytest.mark.slow
def test_dask_local_cluster_gives_the_serial_results(serial_run, tmp_path):
    pytest.importorskip("dask.distributed", reason="dask[distributed] not installed")
    clustered = run_suite(TINY, tmp_path / "dask", workers=2, scheduler="local", progress=False)
    assert clustered.executed == 6
    assert [comparable(r) for r in clustered.rows] == [comparable(r) for r in serial_run.rows]


def test_suite_files_are_checked(tmp_path):
    names = builtin_names("fpm_drake.suites")
    assert {"smoke", "paper", "gap_sweep", "random", "moving", "junctions"} <= set(names)
    for name in names:
        assert load_suite(name).entries
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nentries: [{family: gap, sedes: [1]}]\n")
    with pytest.raises(ScenarioError, match=r"unknown key 'entries\[0\].sedes'"):
        load_suite(bad)
    bad.write_text("name: bad\nentries: [{family: maze}]\n")
    with pytest.raises(ValueError, match="entries\\[0\\].family must be one of"):
        load_suite(bad)
    with pytest.raises(ScenarioError, match="built-in: .*smoke"):
        load_suite("no_such_suite")


def test_suite_mistakes_are_named(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nentries: [{family: gap, params: {width: 1.0, seed: 3}}]\n")
    with pytest.raises(ScenarioError, match=r"entries\[0\].params.seed: the suite sets this"):
        load_suite(bad)
    with pytest.raises(ScenarioError, match="neither a file nor a built-in suite"):
        load_suite(tmp_path / "typo" / "smoke.yaml")  # not silently the built-in smoke
    with pytest.raises(ScenarioError, match="workers must be an integer >= 1"):
        run_suite(TINY, tmp_path / "w", workers=0, progress=False)


def test_text_options_are_typed(tmp_path):

    for flag, walls in (("false", 0), ("true", 2)):
        suite = Suite(name="opt", entries=[SuiteEntry(
            family="gap", params={"width": 1.2}, options={"side_walls": flag})])
        task = expand_suite(suite, tmp_path)[0]
        assert task.parameters["side_walls"] is (flag == "true")
        assert len(task.scenario().world.walls) == walls


def test_a_failing_run_becomes_an_error_row(tmp_path, monkeypatch):
    import fpm_drake.batch.execution as execution

    def boom(*args, **kwargs):
        raise RuntimeError("solver exploded")

    monkeypatch.setattr(execution, "simulate", boom)
    result = run_suite(TINY, tmp_path, progress=False, serial=True)
    assert len(result.rows) == 6 and all(r["outcome"] == "error" for r in result.rows)
    assert "solver exploded" in result.rows[0]["error"]
    assert not any((tmp_path / "runs").glob("*/summary.json"))  # a rerun will retry them
