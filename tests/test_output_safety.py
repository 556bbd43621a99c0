"""A user's files are never deleted or overwritten unless the tool wrote them.

Each data-loss case of issue 28 as a command-line test in a temporary folder
(``cli.main`` in this process where it refuses before any simulation, a
subprocess where two runs or a signal are involved), and the building blocks
(ownership, staging, atomic writes) on their own.
"""

import contextlib
import io
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fpm_drake import cli
from fpm_drake.output import atomic
from fpm_drake.output.run_folder import (
    MARKER,
    RUN,
    SUITE,
    OwnedFolder,
    RunFolderError,
    check_target,
    is_complete_run,
    ownership,
)

SCENARIO = "name: s\ngoal: {x: 3.0, y: 0.0}\nsimulation: {mode: kinematic, duration: 2.0}\n"
LONG = "name: long\ngoal: {x: 40.0, y: 0.0}\nsimulation: {mode: kinematic, duration: 60.0}\n"


def snapshot(folder: Path) -> dict:
    """Every file under ``folder`` with its bytes (the test's own view)."""
    return {p.relative_to(folder): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}




@pytest.fixture
def place(tmp_path, monkeypatch):
    """A working directory with a scenario file, and a home folder of its own."""
    home = tmp_path / "home"
    home.mkdir()
    (home / "notes.txt").write_text("mine")
    monkeypatch.setenv("HOME", str(home))
    work = tmp_path / "work"
    work.mkdir()
    (work / "s.yaml").write_text(SCENARIO)
    monkeypatch.chdir(work)
    return work


@pytest.mark.fast
def test_a_folder_with_a_users_file_is_refused_before_the_run(place, refuse):
    mine = place / "mine"
    mine.mkdir()
    (mine / "thesis.txt").write_text("x")
    before = snapshot(place)
    start = time.monotonic()
    refuse("simulate", "s.yaml", "--out", "mine", needles=["thesis.txt"])
    assert time.monotonic() - start < 5.0  # refused before simulating
    assert snapshot(place) == before


@pytest.mark.fast
@pytest.mark.parametrize("out, needle", [(".", "working directory"), ("..", "working"),
                                         ("~", "home folder"), ("/", "contains"),
                                         ("", "empty")])
def test_the_working_directory_home_root_and_parents_are_refused(place, refuse, out, needle):
    before, home_before = snapshot(place), snapshot(Path.home())
    refuse("simulate", "s.yaml", "--out", os.path.expanduser(out), needles=[needle])
    assert snapshot(place) == before and snapshot(Path.home()) == home_before


@pytest.mark.fast
def test_the_scenarios_own_folder_is_refused(place, refuse):
    scenarios = place / "scenarios"
    scenarios.mkdir()
    (scenarios / "s.yaml").write_text(SCENARIO)
    refuse("simulate", scenarios / "s.yaml", "--out", scenarios, needles=["folder"])
    assert (scenarios / "s.yaml").read_text() == SCENARIO


def test_earlier_runs_and_suites_are_not_replaced(place, refuse):
    assert cli.main(["simulate", "s.yaml", "--no-html"]) == 0  # out/s
    before = snapshot(place / "out")
    refuse("simulate", "s.yaml", "--out", "out", needles=["other runs", "out/s"])
    # A scenario named batch, default --out: out/batch holds the suites.
    suite = place / "out" / "batch" / "smoke"
    suite.mkdir(parents=True)
    with OwnedFolder(suite, SUITE) as folder:
        atomic.write_text(folder.may_write("results.csv"), "run_id\n")
        folder.add("results.csv")
    (place / "batch.yaml").write_text(SCENARIO.replace("name: s", "name: batch"))
    before = snapshot(place / "out")
    refuse("simulate", "batch.yaml", needles=["out/batch"])
    assert snapshot(place / "out") == before
    # A suite folder is no run folder, and a run folder no suite folder.
    refuse("simulate", "s.yaml", "--out", suite, needles=["suite folder"])
    refuse("batch", "smoke", "--out", place / "out" / "s", needles=["run folder"])


def test_a_rerun_replaces_only_what_the_tool_wrote(place, refuse):
    out = place / "run"
    assert cli.main(["simulate", "s.yaml", "--out", str(out), "--plot", "--no-html"]) == 0
    names = {p.name for p in out.iterdir()}
    assert {"trajectory.csv", "summary.json", "trajectory.png", MARKER} <= names
    assert cli.main(["simulate", "s.yaml", "--out", str(out), "--no-html"]) == 0
    assert not (out / "trajectory.png").exists()  # the tool's own figure of the run before
    (out / "my_notes.md").write_text("mine")
    refuse("simulate", "s.yaml", "--out", out, needles=["my_notes.md"])
    assert (out / "my_notes.md").read_text() == "mine"
    refuse("plot", out, "--compare", out / "nope")


@pytest.mark.fast
def test_html_never_overwrites_a_users_file(place, refuse):
    refuse("simulate", "s.yaml", "--out", "r", "--html", "s.yaml",
           needles=["s.yaml"])
    (place / "page.html").write_text("<p>my page</p>")
    refuse("simulate", "s.yaml", "--out", "r", "--html", "page.html",
           needles=["did not write"])
    refuse("simulate", "s.yaml", "--out", "r", "--html", "/dev/full",
           needles=["regular file"])
    refuse("simulate", "s.yaml", "--out", "r", "--html", "/proc/r.html",
           needles=["/proc"])
    assert (place / "s.yaml").read_text() == SCENARIO
    assert (place / "page.html").read_text() == "<p>my page</p>"
    assert not (place / "r").exists()


def test_html_rewrites_its_own_replay(place, refuse):
    assert cli.main(["simulate", "s.yaml", "--out", "r", "--html", "replay.html"]) == 0
    first = (place / "replay.html").read_text()
    assert first.startswith("<!-- written by fpm-drake")
    assert cli.main(["simulate", "s.yaml", "--out", "r", "--html", "replay.html"]) == 0
    assert (place / "replay.html").stat().st_size > 1000


@pytest.mark.fast
def test_dangling_symlinks_and_files_as_folders_are_refused(place, refuse):
    (place / "dangling").symlink_to(place / "nowhere")
    refuse("simulate", "s.yaml", "--out", "dangling", needles=["nowhere"])
    (place / "a_file").write_text("x")
    refuse("simulate", "s.yaml", "--out", place / "a_file" / "run",
           needles=["a_file"])
    assert not (place / "nowhere").exists()


def test_a_symlinked_folder_locks_its_target_and_stays_a_link(place, refuse):
    target = place / "target"
    target.mkdir()
    (place / "link").symlink_to(target)
    assert cli.main(["simulate", "s.yaml", "--out", "link", "--no-html"]) == 0
    assert (place / "link").is_symlink() and (target / "summary.json").is_file()
    with OwnedFolder(target, RUN):
        refuse("simulate", "s.yaml", "--out", "link", "--no-html",
               needles=["in use", str(os.getpid())])
    assert (place / "link").is_symlink()


def run_cli(args, cwd):
    return subprocess.Popen([sys.executable, "-m", "fpm_drake", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=cwd,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def wait_for(condition, timeout=60.0):
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline
        time.sleep(0.05)


def test_a_run_inside_a_running_run_and_a_parent_of_a_run_are_refused(place, refuse):
    (place / "long.yaml").write_text(LONG)
    outer = place / "outer"
    long_run = run_cli(["simulate", "long.yaml", "--out", outer, "--no-html"], place)
    try:
        wait_for(lambda: (outer / MARKER / "lock").exists())
        refuse("simulate", "s.yaml", "--out", outer / "inner", needles=["inside"])
    finally:
        long_run.send_signal(signal.SIGINT)
        long_run.communicate(timeout=60)
    assert not outer.exists()  # the interrupted first run left nothing
    # The other order: a finished inner run, then a run into its parent.
    assert cli.main(["simulate", "s.yaml", "--out", str(outer / "inner"), "--no-html"]) == 0
    before = snapshot(outer)
    refuse("simulate", "s.yaml", "--out", outer, needles=["other runs"])
    assert snapshot(outer) == before


def test_ctrl_c_while_the_replay_is_written_says_what_was_kept(place):
    (place / "mid.yaml").write_text(LONG.replace("duration: 60.0", "duration: 20.0")
                                    .replace("name: long", "name: mid"))
    run = place / "run"
    process = run_cli(["simulate", "mid.yaml", "--out", run, "--html", "mid.html"], place)
    wait_for(lambda: (run / "summary.json").exists(), timeout=120)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert "Traceback" not in err and "TypeError" not in err, err
    assert is_complete_run(run)
    if process.returncode == 130:  # taken while the replay was written
        assert "the run was written to" in err and "mid.html was not" in err, err
        assert not (place / "mid.html").exists()
    else:  # it had finished
        assert process.returncode == 0 and (place / "mid.html").is_file()
    assert not list(place.glob(".fpm-*.tmp"))


def test_ctrl_c_while_figures_are_drawn_keeps_the_earlier_figures(place, refuse):
    assert cli.main(["simulate", "s.yaml", "--out", "run", "--no-html", "--plot"]) == 0
    run = place / "run"
    before = {p.name: p.read_bytes() for p in run.glob("*.png")}
    for delay in (1.5, 2.0, 2.5):
        process = run_cli(["plot", run], place)
        time.sleep(delay)
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=60)
        # -SIGINT: it came after the command had finished and printed its
        # figures, while Python shut down (which restores the default handler).
        finished = out.count(".png") == len(before)
        assert process.returncode in (0, 130) or (
            process.returncode == -signal.SIGINT and finished), (process.returncode, out, err)
        assert "Traceback" not in err, err
        for name in before:  # each figure whole: the one before, or a new complete one
            data = (run / name).read_bytes()
            assert data.startswith(b"\x89PNG") and data.endswith(b"IEND\xaeB`\x82"), name
    assert not list(run.glob(".fpm-*.tmp"))


# --- the building blocks -------------------------------------------------------

@pytest.mark.fast
def test_an_interrupted_atomic_write_keeps_the_file_before(tmp_path):
    path = tmp_path / "figure.png"
    path.write_bytes(b"old")
    with pytest.raises(KeyboardInterrupt):
        with atomic.atomic_file(path, "wb") as handle:
            handle.write(b"new, half")
            raise KeyboardInterrupt
    assert path.read_bytes() == b"old" and sorted(p.name for p in tmp_path.iterdir()) == [
        "figure.png"]
    atomic.write_bytes(path, b"new")
    assert path.read_bytes() == b"new"
    assert oct(path.stat().st_mode & 0o777) == oct(0o666 & ~_umask())


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@pytest.mark.fast
def test_ownership_of_folders(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    assert ownership(empty, RUN).files == []
    legacy = tmp_path / "legacy"  # a run folder of an earlier version
    legacy.mkdir()
    for name in ("trajectory.csv", "replay.html"):
        (legacy / name).write_text("x")
    (legacy / "summary.json").write_text('{"scenario": "s", "outcome": "timeout"}')
    assert sorted(ownership(legacy, RUN).files) == ["replay.html", "summary.json",
                                                    "trajectory.csv"]
    (legacy / "thesis.txt").write_text("x")
    assert "thesis.txt" in ownership(legacy, RUN)
    damaged = tmp_path / "damaged"
    (damaged / MARKER).mkdir(parents=True)
    (damaged / "summary.json").write_text("{}")
    assert "damaged" in ownership(damaged, RUN)
    with pytest.raises(RunFolderError, match="inside"):
        with OwnedFolder(tmp_path / "run", RUN):
            check_target(tmp_path / "run" / "deeper", RUN)


@pytest.mark.fast
def test_staging_replaces_the_tools_files_and_nothing_else(tmp_path):
    folder = tmp_path / "run"
    with OwnedFolder(folder, RUN) as owned, owned.staged() as staging:
        (staging / "a.csv").write_text("1")
        (staging / "b.png").write_text("2")
    assert json.loads((folder / MARKER / "manifest.json").read_text())["files"] == [
        "a.csv", "b.png"]
    with OwnedFolder(folder, RUN) as owned:
        with pytest.raises(RuntimeError):
            with owned.staged() as staging:
                (staging / "a.csv").write_text("half")
                raise RuntimeError("the run failed")
        assert (folder / "a.csv").read_text() == "1"  # the run before, untouched
        with owned.staged() as staging:
            (staging / "a.csv").write_text("3")
    assert (folder / "a.csv").read_text() == "3" and not (folder / "b.png").exists()
    assert is_complete_run(folder)
    # An interrupted first run into a new folder leaves no trace.
    with pytest.raises(KeyboardInterrupt):
        with OwnedFolder(tmp_path / "new" / "deep", RUN):
            raise KeyboardInterrupt
    assert not (tmp_path / "new").exists()


GAP_SUITE = """name: s
mode: kinematic
entries:
  - family: gap
    grid: {width: [1.6, 1.7, 1.8, 1.9]}
    params: {duration: 20.0}
    seeds: [0, 1]
"""


@pytest.mark.slow
@pytest.mark.parametrize("scheduler", [[], ["--scheduler", "local"]], ids=["pool", "dask"])
def test_ctrl_c_during_a_batch_stops_it_in_one_line_and_keeps_finished_runs(place, scheduler):
    if scheduler:
        pytest.importorskip("dask.distributed")
    (place / "suite.yaml").write_text(GAP_SUITE)
    process = subprocess.Popen(  # its own process group: Ctrl-C at a terminal reaches all
        [sys.executable, "-m", "fpm_drake", "batch", "suite.yaml", *scheduler, "--workers",
         "2", "--out", "o"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        cwd=place, start_new_session=True)
    runs = place / "o" / "runs"
    wait_for(lambda: runs.is_dir() and any(is_complete_run(run) for run in runs.iterdir()),
             timeout=120)  # a finished run, not one whose summary is written first
    os.killpg(process.pid, signal.SIGINT)
    start = time.monotonic()
    _, err = process.communicate(timeout=120)
    lines = [line for line in err.splitlines() if line.startswith("fpm-drake")]
    assert process.returncode == 130 and "Traceback" not in err, err
    assert time.monotonic() - start < 15.0  # stopped, not run to the end
    finished = [run for run in runs.iterdir() if is_complete_run(run)]
    assert len(lines) == 1 and f"{len(finished)} of 16 runs are finished in" in lines[0], err
    assert finished and not list(place.rglob(".fpm-*.tmp"))


def test_an_earlier_versions_run_folder_is_still_the_tools(place, refuse):
    assert cli.main(["simulate", "s.yaml", "--out", "run", "--no-html"]) == 0
    shutil.rmtree(place / "run" / MARKER)  # as an earlier version left it
    assert cli.main(["plot", "run"]) == 0
    assert cli.main(["simulate", "s.yaml", "--out", "run", "--no-html"]) == 0
    (place / "mine").mkdir()
    (place / "mine" / "summary.json").write_text('{"my": "notes"}')  # a user's, by name
    refuse("simulate", "s.yaml", "--out", "mine", needles=["summary.json"])


def test_a_linked_marker_and_a_killed_writers_temporary(place, refuse, tmp_path):
    victim = tmp_path / "victim"
    (victim / "staging").mkdir(parents=True)
    (victim / "staging" / "keep.txt").write_text("mine")
    (place / "x").mkdir()
    (place / "x" / MARKER).symlink_to(victim)
    refuse("simulate", "s.yaml", "--out", "x", needles=[MARKER])
    assert (victim / "staging" / "keep.txt").read_text() == "mine"
    assert sorted(p.name for p in victim.iterdir()) == ["staging"]
    assert cli.main(["simulate", "s.yaml", "--out", "run", "--no-html"]) == 0
    (place / "run" / ".fpm-killed.tmp").write_text("half a figure")  # a SIGKILLed write
    assert cli.main(["plot", "run"]) == 0
    assert not (place / "run" / ".fpm-killed.tmp").exists()


def test_ctrl_c_in_the_first_plot_keeps_the_folder_the_tools(place):
    assert cli.main(["simulate", "s.yaml", "--out", "run", "--no-html"]) == 0  # no figures
    process = run_cli(["plot", "run"], place)
    wait_for(lambda: (place / "run" / "trajectory.png").exists(), timeout=120)
    process.send_signal(signal.SIGINT)
    process.communicate(timeout=60)
    assert cli.main(["plot", "run"]) == 0  # not "holds files fpm-drake did not write"
    assert cli.main(["simulate", "s.yaml", "--out", "run", "--no-html"]) == 0


# --- a fuzz of the command line -------------------------------------------------

VALUES = st.sampled_from(["", " ", ".", "..", "/", "~", "s.yaml", "run", "run/inner", "out",
                          "x.html", "/dev/full", "/proc/x", "nowhere/deep/run", "-1", "nan",
                          "0.5", "1e309", "paper_gap_method_2", "home"])
OPTIONS = st.sampled_from(["--out", "--html", "--duration", "--method", "--mode", "--every",
                           "--time", "--compare", "--workers", "--plot", "--no-html", "--json"])


@st.composite
def command_lines(draw):
    command = draw(st.sampled_from(["simulate", "plot", "decide", "diagram", "batch"]))
    argv = [command]
    if command != "simulate" or draw(st.booleans()):
        argv.append(draw(VALUES))
    for _ in range(draw(st.integers(0, 3))):
        option = draw(OPTIONS)
        argv.append(option)
        if option not in ("--plot", "--no-html", "--json"):
            argv.append(draw(VALUES))
    if command == "simulate":
        argv += ["--duration", "0.5"]
    return argv


@settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))
@given(argv=command_lines())
def test_any_command_line_exits_cleanly_and_writes_only_its_output(tmp_path_factory, argv):
    root = tmp_path_factory.mktemp("fuzz")
    home, work = root / "home", root / "work"
    home.mkdir()
    work.mkdir()
    (home / "notes.txt").write_text("mine")
    (work / "s.yaml").write_text(SCENARIO)
    (work / "x.html").write_text("<p>a user's page</p>")
    previous = os.environ.get("HOME"), os.getcwd()
    os.environ["HOME"] = str(home)
    os.chdir(work)
    try:
        with contextlib.redirect_stderr(io.StringIO()) as err, \
                contextlib.redirect_stdout(io.StringIO()):
            try:
                code = cli.main(argv)
            except SystemExit as exit:  # argparse: usage and one error line
                code = exit.code
    finally:
        os.chdir(previous[1])
        if previous[0] is not None:
            os.environ["HOME"] = previous[0]
    assert code in (0, 2), (argv, code, err.getvalue())
    assert "Traceback" not in err.getvalue(), argv
    # Matplotlib keeps its font cache in ~/.cache and ~/.config, as for any user.
    made_at_home = {p.name for p in home.iterdir()} - {".cache", ".config"}
    assert (home / "notes.txt").read_text() == "mine" and made_at_home == {"notes.txt"}
    assert (work / "s.yaml").read_text() == SCENARIO
    assert (work / "x.html").read_text() == "<p>a user's page</p>"
    if code == 2:
        made = {p.name for p in work.iterdir()} - {"s.yaml", "x.html"}
        assert not made, (argv, made, err.getvalue())
