"""Bad input and interrupted runs, as a user meets them on the command line:
every expected failure is one line naming the key or file, exit status 2
(130 for Ctrl-C), no traceback, nothing written outside the output folder,
earlier results intact; and a fuzz test of the scenario loader."""

import contextlib
import copy
import io
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fpm_drake.__main__ import main
from fpm_drake.fpm.validation import ParameterError
from fpm_drake.scenario import builtin_scenarios, load_scenario, scenario_path
from fpm_drake.world import check_free_space

BASE = "goal: {x: 3.0, y: 0.0}\nsimulation: {mode: kinematic, duration: 2.0}\n"


def cli(*args, cwd=None):
    """``fpm-drake *args`` in this process, in ``cwd``, its output captured (a
    subprocess each would import Drake again: 2 s a call)."""
    out, err = io.StringIO(), io.StringIO()
    previous = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main([str(a) for a in args])
            except SystemExit as exit:  # argparse
                code = exit.code
    finally:
        os.chdir(previous)
    return subprocess.CompletedProcess(args, code, out.getvalue(), err.getvalue())


def files_under(folder: Path) -> set:
    return {p for p in folder.rglob("*")}


def assert_one_line_error(result, *needles):
    assert result.returncode == 2, (result.returncode, result.stderr)
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("fpm-drake: error:"), result.stderr
    assert "Traceback" not in result.stderr
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])


# (what, scenario YAML, what the one line must name)
SCENARIO_CASES = [
    ("relative name", "name: ../../x\n" + BASE, ["name"]),
    ("absolute name", "name: /abs/x\n" + BASE, ["name"]),
    ("dot-dot name", "name: ..\n" + BASE, ["name"]),
    ("too long a name", f"name: {'n' * 300}\n" + BASE, ["name", "100"]),
    ("far goal", "name: t\ngoal: {x: 1.0e308, y: 0.0}\n", ["goal.x", "10000"]),
    ("repeated key", "name: t\n" + BASE + "goal: {x: 4.0, y: 0.0}\n", ["goal", "twice"]),
    ("repeated inner key", "name: t\ngoal: {x: 3, x: 4, y: 0}\n", ["'x'", "twice"]),
    ("duplicate obstacle names", "name: t\n" + BASE + "world: {cylinders: [{name: c, x: 2, "
     "y: 2, radius: 0.2}, {name: c, x: 2, y: -2, radius: 0.2}]}\n", ["world", "c"]),
    ("plant step too long", "name: t\ngoal: {x: 3, y: 0}\nplant_config: {time_step: 1.0}\n",
     ["plant_config.time_step", "0.05"]),
    ("control period beyond the duration", "name: t\ngoal: {x: 3, y: 0}\n"
     "simulation: {duration: 0.01}\n", ["simulation.duration", "0.05"]),
    ("capsule beyond the sensing range", "name: t\n" + BASE + "robot: {capsule: {radius: 3, "
     "left: 2, right: 2}}\n", ["robot.capsule", "sensing_range"]),
    ("too many directions", "name: t\n" + BASE + "controller: {num_directions: 1000000}\n",
     ["num_directions", "3600"]),
    ("other robot inside an obstacle", "name: t\n" + BASE + "world: {cylinders: [{x: 6, y: 0, "
     "radius: 0.4}]}\nother_robots: [{start: {x: 6, y: 0}, goal: {x: 0, y: 3}}]\n",
     ["other_robots[0].start", "world.cylinders[0]"]),
    ("other robot on the start pose", "name: t\n" + BASE + "other_robots: [{start: {x: 0.2, "
     "y: 0}, goal: {x: 5, y: 5}}]\n", ["robot.start", "other_robots[0].start"]),
    ("patrol waypoint inside an obstacle", "name: t\n" + BASE + "world: {boxes: [{x: 5, y: 5, "
     "length: 1, width: 1}]}\npatrol: [[5.0, 5.0, 0.0]]\n", ["patrol[0]", "world.boxes[0]"]),
    ("unknown guidance mode", "name: t\n" + BASE + "controller: {guidance: {mode: magic}}\n",
     ["guidance.mode"]),
    ("a log period that would never end", "name: t\ngoal: {x: 3, y: 0}\n"
     "simulation: {mode: kinematic, duration: 2.0, log_period: 1.0e-9}\n",
     ["simulation.log_period", "0.001"]),
    ("a sensing range no memory holds", "name: t\n" + BASE + "controller: {translational: "
     "{sensing_range: 1.0e9}}\n", ["sensing_range", "50"]),
]


@pytest.mark.parametrize("what, text, needles", SCENARIO_CASES,
                         ids=[c[0] for c in SCENARIO_CASES])
def test_bad_scenarios_are_one_line_and_write_nothing(tmp_path, monkeypatch, refuse, what,
                                                      text, needles):
    (tmp_path / "s.yaml").write_text(text)
    root = tmp_path / "root"
    root.mkdir()
    before = files_under(tmp_path)
    monkeypatch.chdir(root)  # the command line in this process (a subprocess each: 45 s)
    refuse("simulate", tmp_path / "s.yaml", "--no-html", needles=needles)
    assert files_under(tmp_path) == before  # nothing written, inside or outside


def test_scientific_numbers_are_numbers():
    assert load_scenario(data="name: t\ngoal: {x: 3e0, y: 1e-3}\n").goal.y == 0.001


def test_a_scenario_path_that_is_a_folder_or_not_text(tmp_path):
    assert_one_line_error(cli("simulate", tmp_path), str(tmp_path), "not a file")
    binary = tmp_path / "b.yaml"
    binary.write_bytes(bytes(range(256)) * 4)
    assert_one_line_error(cli("simulate", binary), str(binary))


def test_outputs_are_checked_before_the_run(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text("name: good\n" + BASE)
    a_file = tmp_path / "file"
    a_file.write_text("x")
    for out in (a_file, a_file / "below"):
        assert_one_line_error(cli("simulate", good, "--out", out, "--no-html"), str(a_file))
    # A disk nobody can write to, not even root.
    assert_one_line_error(cli("simulate", good, "--out", "/proc/fpm_drake_run"),
                          "/proc/fpm_drake_run")
    assert_one_line_error(cli("simulate", good, "--out", tmp_path / "run", "--html",
                              "/proc/fpm_drake.html"), "/proc")
    assert_one_line_error(cli("simulate", good, "--out", tmp_path / "run", "--html",
                              tmp_path / "run" / "trajectory.csv"), "--html")
    assert_one_line_error(cli("simulate", good, "--out", tmp_path / "run", "--html",
                              tmp_path / "run" / "sub" / "r.html"), "--html")
    assert not (tmp_path / "run").exists()


def test_a_rerun_replaces_the_whole_folder(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text("name: good\n" + BASE)
    out = tmp_path / "run"
    assert cli("simulate", good, "--out", out).returncode == 0
    assert (out / "replay.html").is_file()
    result = cli("simulate", good, "--out", out, "--no-html")
    assert result.returncode == 0
    assert not (out / "replay.html").exists()  # no stale replay from the first run
    assert "Meshcat listening" not in result.stderr + result.stdout  # quiet without --meshcat
    assert f"wrote {out / 'summary.json'}" in result.stdout


def hold_lock(folder: Path):
    """A process that holds ``folder``'s lock (as a run writing there does)."""
    holder = subprocess.Popen(
        [sys.executable, "-c", "import fcntl, os, sys, time; "
         f"d = os.open({str(folder / '.fpm-drake' / 'lock')!r}, os.O_RDWR | os.O_CREAT); "
         "fcntl.flock(d, fcntl.LOCK_EX); os.pwrite(d, str(os.getpid()).encode(), 0); "
         "print('held', flush=True); time.sleep(60)"], stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline().strip() == "held"
    return holder


def test_a_folder_in_use_is_refused_and_left_alone(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text("name: good\n" + BASE)
    out = tmp_path / "run"
    assert cli("simulate", good, "--out", out, "--no-html").returncode == 0
    before = (out / "summary.json").read_text()
    holder = hold_lock(out)
    try:
        assert_one_line_error(cli("simulate", good, "--out", out, "--no-html"), "in use",
                              str(holder.pid))
    finally:
        holder.kill()
        holder.wait()
    assert (out / "summary.json").read_text() == before
    # The kernel drops a lock with the process that held it.
    assert cli("simulate", good, "--out", out, "--no-html").returncode == 0


def test_plot_refuses_broken_runs_in_one_line(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text("name: good\n" + BASE)
    out = tmp_path / "run"
    assert cli("simulate", good, "--out", out, "--no-html").returncode == 0
    assert_one_line_error(cli("plot", out, "--time", "nan"), "--time")
    assert cli("plot", out).returncode == 0
    figures = {p: p.read_bytes() for p in out.glob("*.png")}
    assert_one_line_error(cli("plot", out, "--time", "1e9"), "--time", "[0, 2]")
    assert_one_line_error(cli("plot", out, "--every", "1e-9"), "--every", "0.05")
    assert_one_line_error(cli("plot", out, "--compare", tmp_path / "nope"), "nope")
    assert figures and {p: p.read_bytes() for p in out.glob("*.png")} == figures  # untouched
    csv_text = (out / "trajectory.csv").read_text()
    (out / "trajectory.csv").write_text(csv_text[: len(csv_text) // 2])
    assert_one_line_error(cli("plot", out), "trajectory.csv")
    (out / "trajectory.csv").write_text("a,b\n1,2\n")
    npz = (out / "trajectory.npz").read_bytes()
    (out / "trajectory.npz").unlink()
    assert_one_line_error(cli("plot", out), "trajectory.csv", "column")
    (out / "trajectory.npz").write_bytes(npz)
    (out / "trajectory.csv").write_text(csv_text)
    (out / "summary.json").write_text("{not json")
    assert_one_line_error(cli("plot", out), "summary.json")


SUITE = """name: tiny
methods: [capsule]
entries:
  - family: gap
    params: {width: 1.6, duration: 2.0}
    seeds: [0]
"""


def test_bad_suites_and_schedulers_are_one_line(tmp_path):
    cases = [("", "entries"), ("name: s\nentries: [{family: gap}]\n", "width"),
             ("name: s\nentries: [{family: gap, params: {width: 1, wdth: 2}}]\n", "wdth"),
             ("name: ../s\nentries: [{family: gap, params: {width: 1}}]\n", "name")]
    for i, (text, needle) in enumerate(cases):
        (tmp_path / f"s{i}.yaml").write_text(text)
        assert_one_line_error(cli("batch", tmp_path / f"s{i}.yaml", "--out", tmp_path / "o"),
                              needle)
    (tmp_path / "ok.yaml").write_text(SUITE)
    assert_one_line_error(cli("batch", tmp_path / "ok.yaml", "--scheduler", "not a url",
                              "--out", tmp_path / "o"), "--scheduler")
    start = time.monotonic()
    assert_one_line_error(cli("batch", tmp_path / "ok.yaml", "--scheduler",
                              "tcp://127.0.0.1:9", "--out", tmp_path / "o"), "127.0.0.1:9")
    assert time.monotonic() - start < 30.0


def test_batch_resumes_only_matching_intact_runs(tmp_path):
    (tmp_path / "ok.yaml").write_text(SUITE)
    out = tmp_path / "o"
    first = cli("batch", tmp_path / "ok.yaml", "--out", out, "--workers", "1")
    assert first.returncode == 0 and "1 run now, 0 already done" in first.stdout
    again = cli("batch", tmp_path / "ok.yaml", "--out", out, "--workers", "1")
    assert "0 run now, 1 already done" in again.stdout
    other_mode = cli("batch", tmp_path / "ok.yaml", "--out", out, "--workers", "1", "--mode",
                     "plant")
    assert "1 run now, 0 already done" in other_mode.stdout  # not the kinematic run
    (run,) = (out / "runs").iterdir()
    (run / "summary.json").write_text("{broken")
    redo = cli("batch", tmp_path / "ok.yaml", "--out", out, "--workers", "1", "--mode",
               "plant")
    assert "1 run now, 0 already done" in redo.stdout
    assert json.loads((run / "summary.json").read_text())["mode"] == "plant"


def interrupt_after(args, tmp_path, wait_for, timeout=120):
    """Starts the CLI, waits until ``wait_for()`` holds, sends SIGINT."""
    # Ctrl-C's default in the child: a test suite started in the background by
    # a non-interactive shell inherits SIGINT ignored, and a Python started
    # with SIGINT ignored never raises KeyboardInterrupt (the run then ends
    # normally, exit 0: seen when .ci/run was started with `nohup ... &`).
    process = subprocess.Popen([sys.executable, "-m", "fpm_drake.cli", *map(str, args)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               cwd=tmp_path,
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + timeout
    while not wait_for() and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.05)
    time.sleep(0.5)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=120)
    return process.returncode, err


@pytest.mark.slow
def test_ctrl_c_keeps_no_half_written_run(tmp_path):
    long_run = tmp_path / "long.yaml"
    long_run.write_text("name: long\ngoal: {x: 40.0, y: 0.0}\n"
                        "simulation: {mode: plant, duration: 200.0, stuck_time: 0}\n")
    out = tmp_path / "run"
    # The lock appears once the checks have passed and the simulation starts.
    code, err = interrupt_after(["simulate", long_run, "--out", out], tmp_path,
                                lambda: (out / ".fpm-drake" / "lock").exists())
    assert code == 130 and "no unfinished run was kept" in err and "Traceback" not in err, \
        err[-2000:]
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["long.yaml"]
    # A batch: every run folder left behind is a complete run.
    suite = tmp_path / "suite.yaml"
    suite.write_text("name: many\nmethods: [capsule]\nentries:\n  - family: gap\n"
                     "    grid: {width: [1.2, 1.4, 1.6, 1.8, 2.0, 2.2]}\n    seeds: [0]\n")
    out = tmp_path / "batch"
    code, err = interrupt_after(["batch", suite, "--out", out, "--workers", "2"], tmp_path,
                                lambda: len(list((out / "runs").glob("*"))) >= 1
                                if (out / "runs").exists() else False)
    assert code == 130 and "Traceback" not in err
    for run in (out / "runs").glob("*"):
        if (run / "summary.json").exists():  # a folder with a summary holds a whole run
            assert json.loads((run / "summary.json").read_text())["outcome"]
            assert {p.name for p in run.iterdir()} >= {"trajectory.csv", "trajectory.npz"}
    again = cli("batch", suite, "--out", out, "--workers", "2")
    assert again.returncode == 0 and "6 runs" in again.stdout


# --- fuzzing the loader --------------------------------------------------------

SHIPPED = {name: yaml.safe_load(scenario_path(name).read_text()) for name in builtin_scenarios()}
FUZZ_EXAMPLES = 300
"""Random mutations of the shipped scenarios fed to the loader in CI."""

junk = st.one_of(st.none(), st.booleans(), st.integers(-10**12, 10**12),
                 st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12),
                 st.lists(st.floats(-10, 10), max_size=3),
                 st.dictionaries(st.text(max_size=6), st.integers(), max_size=2))


def _paths(data, prefix=()):
    yield prefix
    if isinstance(data, dict):
        for key, value in data.items():
            yield from _paths(value, prefix + (key,))
    elif isinstance(data, list):
        for i, value in enumerate(data):
            yield from _paths(value, prefix + (i,))


@st.composite
def mutated_scenario(draw):
    data = copy.deepcopy(SHIPPED[draw(st.sampled_from(sorted(SHIPPED)))])
    for _ in range(draw(st.integers(1, 4))):
        paths = [p for p in _paths(data) if p]
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = data
        for key in path[:-1]:
            parent = parent[key]
        action = draw(st.sampled_from(["replace", "delete", "add"]))
        if action == "replace":
            parent[path[-1]] = draw(junk)
        elif action == "delete" and isinstance(parent, dict):
            del parent[path[-1]]
        elif isinstance(parent, dict):
            parent[draw(st.text(min_size=1, max_size=8))] = draw(junk)
    return yaml.safe_dump(data)


@settings(max_examples=FUZZ_EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(text=mutated_scenario())
def test_the_loader_gives_a_typed_error_or_a_valid_scenario(text):
    try:
        scenario = load_scenario(data=text)
    except ParameterError as error:  # ScenarioError included: named, one line
        assert "\n" not in str(error).strip()
        return
    scenario.validate()
    try:
        check_free_space(scenario)
    except ParameterError:
        pass
    assert math.isfinite(scenario.goal.x) and os.fspath(scenario.name)
