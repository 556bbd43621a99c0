"""Inputs refused up front, in this process: each is one line naming the key
or file and what is allowed, exit status 2, before anything is simulated or
written; and the schema reference shows every range the loader enforces."""

import dataclasses
import json
import os
import sys

import pytest

from fpm_drake import cli
from fpm_drake.fpm.validation import field_bounds
from fpm_drake.scenario import MAX_OBSTACLES, PLANT_CONFIG_BOUNDS

BASE = "goal: {x: 3.0, y: 0.0}\nsimulation: {mode: kinematic, duration: 2.0}\n"
PLANT = "goal: {x: 3.0, y: 0.0}\nsimulation: {mode: plant, duration: 2.0}\n"




@pytest.fixture
def work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def many_cylinders(count: int) -> str:
    rows = "".join(f"  - {{x: {10 + 0.3 * i:.1f}, y: 5.0, radius: 0.1}}\n"
                   for i in range(count))
    return "name: t\n" + BASE + "world:\n  cylinders:\n" + rows


# (what, scenario YAML, what the one line must name)
CASES = [
    ("a list as a key", "name: t\n? [a, b]\n: 1\n" + BASE, ["key", "line 2"]),
    ("penetration allowance 0", "name: t\n" + PLANT + "plant_config: {penetration_allowance: 0}\n",
     ["plant_config.penetration_allowance", "> 0"]),
    ("unknown contact surface", "name: t\n" + PLANT +
     "plant_config: {contact_surface_representation: foo}\n",
     ["plant_config.contact_surface_representation", "'polygon'"]),
    ("stiction tolerance NaN", "name: t\n" + PLANT + "plant_config: {stiction_tolerance: .nan}\n",
     ["plant_config.stiction_tolerance", "nan"]),
    ("negative SAP threshold", "name: t\n" + PLANT +
     "plant_config: {sap_near_rigid_threshold: -1}\n",
     ["plant_config.sap_near_rigid_threshold", ">= 0"]),
    ("control period 1e-4", "name: t\n" + BASE + "controller: {control_period: 1.0e-4}\n",
     ["controller.control_period", "0.001"]),
    ("a heading the robot can never turn to", "name: t\n" + BASE +
     "robot: {start: {x: 0, y: 0, theta: 1.0e17}}\n", ["robot.start.theta", "100"]),
    ("kinematic step longer than the control period", "name: t\n" + BASE +
     "controller: {control_period: 0.005}\n",
     ["simulation.kinematic_time_step", "default", "0.005"]),
    ("too many obstacles", many_cylinders(MAX_OBSTACLES + 1), [str(MAX_OBSTACLES), "obstacles"]),
    ("a huge value is shown cut", "name: [" + ", ".join(["x"] * 3000) + "]\n" + BASE,
     ["name", "..."]),
]


@pytest.mark.fast
@pytest.mark.parametrize("what, text, needles", CASES, ids=[c[0] for c in CASES])
def test_bad_scenarios_are_refused_before_the_run(work, refuse, what, text, needles):
    (work / "s.yaml").write_text(text)
    refuse("simulate", "s.yaml", "--out", "run", "--no-html", needles=needles)
    assert sorted(p.name for p in work.iterdir()) == ["s.yaml"]


@pytest.mark.fast
def test_decide_refuses_a_start_inside_an_obstacle(work, refuse):
    (work / "s.yaml").write_text("name: t\n" + BASE +
                                 "world: {cylinders: [{x: 0, y: 0, radius: 0.5}]}\n")
    refuse("decide", "s.yaml", needles=["robot.start", "world.cylinders[0]"])


@pytest.mark.fast
@pytest.mark.parametrize("argv, needle", [
    (["simulate", "--out", ""], "--out is empty"),
    (["simulate", "--html", " "], "--html is empty"),
    (["diagram", "paper_gap_method_2", "--out", ""], "--out ''"),
])
def test_empty_paths_are_refused(work, refuse, argv, needle):
    refuse(*argv, needles=[needle])
    assert list(work.iterdir()) == []


SUITE = """name: s
mode: kinematic
entries:
  - family: {family}
    {params}
    seeds: [0]
"""


@pytest.mark.fast
@pytest.mark.parametrize("family, params, needles", [
    ("moving_crossing", "params: {count: 2.5}", ["count", "integer", "2.5"]),
    ("gap", "grid: {width: [%s], duration: [%s]}" % (  # noqa: UP031 (YAML braces)
        ", ".join(str(1 + i / 1000) for i in range(300)),
        ", ".join(str(2 + i / 100) for i in range(300))), ["180000 runs", "10000"]),
    ("gap", "params: {width: 1.5, duration: .inf}", ["duration"]),
])
def test_bad_suites_are_refused_before_any_run(work, refuse, family, params, needles):
    (work / "s.yaml").write_text(SUITE.format(family=family, params=params))
    refuse("batch", "s.yaml", "--out", "o", needles=needles)
    assert sorted(p.name for p in work.iterdir()) == ["s.yaml"]


@pytest.mark.fast
def test_a_scheduler_without_dask_is_one_line(work, refuse, monkeypatch):
    for module in ("dask", "distributed", "dask.distributed"):
        monkeypatch.setitem(sys.modules, module, None)
    (work / "s.yaml").write_text(SUITE.format(family="gap", params="params: {width: 1.5}"))
    refuse("batch", "s.yaml", "--scheduler", "local", "--out", "o",
           needles=["--scheduler", "fpm_drake[cluster]"])
    assert sorted(p.name for p in work.iterdir()) == ["s.yaml"]


def test_plot_refuses_a_summary_without_its_keys(work, refuse):
    (work / "s.yaml").write_text("name: t\n" + BASE)
    assert cli.main(["simulate", "s.yaml", "--out", "run", "--no-html"]) == 0
    for broken in ({}, {"scenario": "t", "method": "capsule", "mode": "kinematic",
                        "outcome": "timeout", "capsule": {"radius": "wide"}}):
        (work / "run" / "summary.json").write_text(json.dumps(broken))
        refuse("plot", "run", needles=["summary.json"])
    assert not list((work / "run").glob("*.png"))


@pytest.mark.fast
def test_the_schema_reference_shows_every_range():
    from fpm_drake import schema
    from fpm_drake.scenario import Scenario

    text = schema.render_reference()
    seen, todo = set(), [Scenario]
    while todo:
        kind = todo.pop()
        if kind in seen or not dataclasses.is_dataclass(kind):
            continue
        seen.add(kind)
        for name, bounds in field_bounds(kind).items():
            assert f"`{name}`" in text and bounds.text() in text, (kind.__name__, name)
        todo.extend(schema._inner(f.type) for f in dataclasses.fields(kind))
    for name, bounds in PLANT_CONFIG_BOUNDS.items():
        assert f"`{name}`" in text and bounds.text() in text, name
    plant_time_step = next(line for line in text.splitlines()
                           if line.startswith("| `time_step` |"))
    assert "| 0.01 |" in plant_time_step, plant_time_step  # MultibodyPlantConfig's own


@pytest.mark.fast
def test_too_many_workers_are_refused(work, refuse):
    (work / "s.yaml").write_text(SUITE.format(family="gap", params="params: {width: 1.5}"))
    refuse("batch", "s.yaml", "--workers", "100000", "--out", "o",
           needles=["--workers", "per core"])
    assert sorted(p.name for p in work.iterdir()) == ["s.yaml"]


def test_a_failing_graphviz_is_one_line_and_leaves_no_stale_picture(work, refuse,
                                                                     monkeypatch):
    fake = work / "bin"
    fake.mkdir()
    (fake / "dot").write_text("#!/bin/sh\necho 'syntax error in line 1' >&2\nexit 1\n")
    (fake / "dot").chmod(0o755)
    monkeypatch.setenv("PATH", f"{fake}:{os.environ['PATH']}")
    refuse("diagram", "paper_gap_method_2", "--out", "d/loop",
           needles=["dot failed", "syntax error", "loop.dot is written"])
    assert sorted(p.name for p in (work / "d").iterdir()) == ["loop.dot"]
