"""The fpm-drake command line (run as a subprocess, as users do)."""

import json
import math
import subprocess
import sys

import pytest


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "fpm_drake.cli", *args], capture_output=True,
                          text=True, timeout=300)


def test_decide_json_default_is_situation_two():
    result = run_cli("decide", "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    for key in ("phi_out", "phi_out_paper_cw", "v_out", "phi_ori", "omega"):
        assert math.isfinite(summary[key])
    assert summary["scenario"] == "paper_situation_2"
    assert summary["phi_out_paper_cw"] == pytest.approx(-summary["phi_out"])
    assert abs(summary["phi_out_paper_cw"] - 1.37) <= 0.1


def test_decide_human_output_names_both_conventions():
    result = run_cli("decide", "paper_situation_1")
    assert result.returncode == 0, result.stderr
    assert "clockwise" in result.stdout and "phi_out" in result.stdout


def test_user_errors_exit_2_without_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nworld: {cylinders: [{x: 1, y: 1, radius: -1}]}\n")
    result = run_cli("decide", str(bad))
    assert result.returncode == 2
    assert "world.cylinders[0].radius must be > 0" in result.stderr
    assert "Traceback" not in result.stderr
    missing = run_cli("decide", "no_such_scenario")
    assert missing.returncode == 2 and "Traceback" not in missing.stderr


def test_simulate_default_writes_the_run_and_prints_a_summary(tmp_path):
    result = subprocess.run([sys.executable, "-m", "fpm_drake.cli", "simulate", "--json"],
                            capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["scenario"] == "paper_gap_method_2" and summary["method"] == "capsule"
    assert summary["reached_goal"] is True
    run = tmp_path / "out" / "paper_gap_method_2"
    for name in ("trajectory.csv", "trajectory.npz", "summary.json"):
        assert (run / name).is_file()
    assert json.loads((run / "summary.json").read_text())["reached_goal"] is True


def test_simulate_overrides_and_errors(tmp_path):
    result = run_cli("simulate", "--method", "circle", "--mode", "kinematic", "--duration",
                     "5", "--out", str(tmp_path / "run"))
    assert result.returncode == 0, result.stderr
    assert "circle" in result.stdout and "kinematic" in result.stdout
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["method"] == "circle" and summary["sim_time_s"] <= 5.0 + 1e-9
    bad = run_cli("simulate", "--duration", "-3", "--out", str(tmp_path / "bad"))
    assert bad.returncode == 2 and "--duration must be a finite number > 0" in bad.stderr
    assert "Traceback" not in bad.stderr


def test_plot_redraws_an_exported_run(tmp_path):
    run = tmp_path / "run"
    made = run_cli("simulate", "--mode", "kinematic", "--duration", "6", "--out", str(run),
                   "--no-html", "--plot")
    assert made.returncode == 0, made.stderr
    assert not (run / "replay.html").exists()
    for name in ("trajectory.png", "decision.png", "time_series.png", "scenario.yaml"):
        assert (run / name).is_file()
    (run / "trajectory.png").unlink()
    redrawn = run_cli("plot", str(run), "--compare", str(run), "--time", "3")
    assert redrawn.returncode == 0, redrawn.stderr
    assert (run / "trajectory.png").is_file() and (run / "comparison.png").is_file()
    missing = run_cli("plot", str(tmp_path / "nothing"))
    assert missing.returncode == 2 and "no exported run" in missing.stderr


def test_diagram_command_writes_graphviz(tmp_path):
    result = run_cli("diagram", "--out", str(tmp_path / "loop"))
    assert result.returncode == 0, result.stderr
    text = (tmp_path / "loop.dot").read_text()
    for name in ("robot_fpm_controller", "robot_path_guidance", "robot_occupancy_mapper",
                 "robot_range_sensor", "robot_motors"):
        assert name in text


def test_ctrl_c_is_held_until_a_clean_point():
    """A SIGINT inside :func:`deferred_interrupt` is held until the program
    checks for it (a KeyboardInterrupt raised inside Drake's bindings surfaced
    as a TypeError), then raised with what was kept; ``poll`` checks the
    active block from library code; the previous handler is back afterwards."""
    import os
    import signal
    import time

    from fpm_drake.interrupt import Interrupted, deferred_interrupt, poll

    before = signal.getsignal(signal.SIGINT)
    if before is signal.SIG_IGN:
        pytest.skip("SIGINT is ignored in this process (started in the background)")
    reached = []
    with pytest.raises(Interrupted, match="kept nothing"):
        with deferred_interrupt() as point:
            point.check()  # nothing pending: no effect
            poll()
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)  # the signal's handler runs here
            reached.append("after the signal")
            point.kept = "kept nothing"
            poll()
            reached.append("after the check")
    assert reached == ["after the signal"]
    assert signal.getsignal(signal.SIGINT) is before
    poll()  # outside any block: nothing to take
