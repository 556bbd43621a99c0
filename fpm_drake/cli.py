"""The ``fpm-drake`` command line.

User errors (bad scenario files, values out of range, unknown scenarios) print
one line ``fpm-drake: error: …`` and exit with status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

from tqdm import tqdm

from fpm_drake import __version__
from fpm_drake.batch import (
    aggregates_markdown,
    gap_sweep_markdown,
    load_suite,
    run_suite,
    suite_path,
    suite_with,
)
from fpm_drake.diagram_picture import write_diagram_picture
from fpm_drake.export import load_run, write_run
from fpm_drake.fpm import backend
from fpm_drake.fpm.safety import STATUS_NAMES
from fpm_drake.fpm.step import decide_in_scene
from fpm_drake.fpm.validation import ParameterError, require_range
from fpm_drake.interrupt import Interrupted, deferred_interrupt
from fpm_drake.output.atomic import save_figure
from fpm_drake.output.run_folder import (
    RUN,
    OwnedFolder,
    RunFolderError,
    check_file_target,
    check_target,
    is_own_replay,
)
from fpm_drake.plotting import (
    COMPARISON_PNG,
    comparison_figure,
    figure_names,
    pyplot,
    write_figures,
)
from fpm_drake.robot_model import model_wheels, robot_capsule
from fpm_drake.scenario import (
    builtin_names,
    folder_inside,
    load_named_scenario,
    load_scenario,
    scenario_path,
)
from fpm_drake.simulation import make_closed_loop, run_closed_loop, scenario_for
from fpm_drake.visualization import make_meshcat, write_replay
from fpm_drake.world import check_free_space

DEFAULT_DECIDE_SCENARIO = "paper_situation_2"
DEFAULT_SIMULATE_SCENARIO = "paper_gap_method_2"
DEFAULT_DIAGRAM_SCENARIO = "doorway"


def _print_decision(scenario, summary: dict) -> None:
    print(f"scenario {scenario.name} ({scenario.method}): one FPM decision at the start pose")
    print(f"  translation: phi_out = {summary['phi_out']:+.4f} rad CCW "
          f"({summary['phi_out_paper_cw']:+.4f} rad clockwise, the paper's convention), "
          f"v_out = {summary['v_out']:.4f} m/s")
    print(f"  rotation:    phi_ori = {summary['phi_ori']:+.4f} rad CCW "
          f"({math.degrees(summary['phi_ori']):+.1f} deg), omega = {summary['omega']:+.4f} rad/s")
    if "command_twist" in summary:
        v_x, v_y, omega = summary["command_twist"]
        print(f"  command:     (v_x, v_y, omega) = ({v_x:+.4f} m/s, {v_y:+.4f} m/s, "
              f"{omega:+.4f} rad/s) after the governor "
              f"({STATUS_NAMES[summary['translational_status']]}, "
              f"{STATUS_NAMES[summary['rotational_status']]}), the closed loop's step at t = 0")


def cmd_decide(args) -> int:
    scenario = load_named_scenario(args.scenario)
    check_free_space(scenario)
    params = scenario.fpm_params(robot_capsule(scenario.robot))
    drive = scenario.robot.drive
    decision = decide_in_scene(params, scenario.world.planar_scene(0.0),
                               scenario.robot.start.as_array(), scenario.goal.as_array(),
                               model_wheels(scenario.robot.arm, drive.max_wheel_speed,
                                            scenario.robot.model),
                               drive.motor_time_constant)
    summary = {"scenario": scenario.name, "method": scenario.method, **decision.summary()}
    if args.json:
        print(json.dumps(summary))
    else:
        _print_decision(scenario, summary)
    return 0


def _print_summary(summary: dict, written) -> None:
    outcome = summary["outcome"].replace("_", " ")
    print(f"scenario {summary['scenario']} ({summary['method']}, {summary['mode']} mode): "
          f"{outcome} after {summary['sim_time_s']:.2f} s simulated "
          f"({summary['wall_time_s']:.2f} s wall, {summary['real_time_factor']:.0f}x real time)")
    waiting = summary.get("other_robots_not_at_goal") or []
    if summary["reached_goal"]:
        print(f"  time to goal {summary['time_to_goal_s']:.2f} s")
    elif waiting and summary.get("time_to_goal_s") is not None:
        print(f"  at its goal from {summary['time_to_goal_s']:.2f} s; not at theirs: "
              + ", ".join(waiting))
    elif summary.get("at_goal_position"):
        print(f"  at the goal position ({summary['goal_distance_m']:.3f} m), heading "
              f"{summary['goal_heading_error_rad']:+.3f} rad off the goal's")
    x, y, theta = summary["final_pose"]
    print(f"  path length {summary['path_length_m']:.2f} m, minimum clearance "
          f"{summary['min_clearance_m']:.3f} m, final pose ({x:.3f} m, {y:.3f} m, "
          f"{theta:+.3f} rad)")
    for path in written:
        print(f"  wrote {path}")


def _progress_bar(duration: float):
    """A tqdm bar over simulated time; it appears only for runs longer than 2 s."""

    bar = tqdm(total=round(duration, 2), unit="s", unit_scale=False, delay=2.0, leave=False,
               desc="simulating", bar_format="{desc}: {percentage:3.0f}%|{bar}| "
                                             "{n:.0f}/{total:.0f} s simulated [{elapsed}]")

    def update(t, total):
        bar.update(round(t, 2) - bar.n)

    return bar, update


def _finite(name: str, value, low: float = 0.0) -> None:
    if value is not None and not (math.isfinite(value) and value > low):
        raise ParameterError(f"{name} must be a finite number > {low:g} (got {value})")


def _named_path(option: str, text: str | None) -> Path | None:
    """``text`` as a path, or None when the option was not given; an empty
    value is refused (``Path("")`` would be the working directory)."""
    if text is None:
        return None
    if not text.strip():
        raise ParameterError(f"{option} is empty; give a path")
    return Path(text)


def _replay_target(args, out_dir: Path, scenario_file: Path | None) -> Path | None:
    """The ``--html`` file, checked before the run (None: the replay goes into
    the run folder, or there is none)."""
    html_path = _named_path("--html", args.html)
    if args.no_html or html_path is None:
        return None
    html, run = html_path.resolve(), out_dir.resolve()
    if html == run or run in html.parents:
        raise ParameterError(f"--html {html_path} lies in the run folder {out_dir}, whose "
                             f"files the run replaces; leave --html out (the replay goes "
                             f"to {out_dir / 'replay.html'}) or choose another folder")
    if html in run.parents:
        raise ParameterError(f"--html {html_path} is a folder the run folder {out_dir} is "
                             f"made in; give the replay another file name")
    return check_file_target(html_path, "--html", is_own_replay,
                             protected=[scenario_file] if scenario_file else [])


def cmd_simulate(args) -> int:
    # Everything that can be checked is checked before simulating.
    scenario_file = scenario_path(args.scenario)
    scenario = load_scenario(scenario_file)
    _finite("--duration", args.duration)
    scenario = scenario_for(scenario, method=args.method, mode=args.mode,
                            duration=args.duration)
    out_dir = _named_path("--out", args.out) or folder_inside("out", scenario.name)
    protected = [scenario_file.resolve().parent]
    check_target(out_dir, RUN, protected=protected)
    html_path = _replay_target(args, out_dir, scenario_file)
    meshcat = None
    if args.meshcat:
        meshcat = make_meshcat()
        print(f"Meshcat: {meshcat.web_url()}", file=sys.stderr)
    with deferred_interrupt() as interrupt:
        # Building the loop checks that every robot starts in free space; a
        # Ctrl-C while it builds is taken once it is built.
        loop = make_closed_loop(scenario, meshcat=meshcat)
        interrupt.check()
        with OwnedFolder(out_dir, RUN, protected=protected) as folder:
            bar, update = _progress_bar(scenario.simulation.duration)
            try:
                def progress(t, duration):
                    update(t, duration)
                    interrupt.check()

                result = run_closed_loop(loop, progress_callback=progress)
            finally:
                bar.close()
            interrupt.check()
            with folder.staged() as staging:
                write_run(result, staging)
                if not args.no_html and html_path is None:
                    write_replay(result, staging / "replay.html", interrupt.check)
                if args.plot:
                    write_figures(result, staging)
                names = sorted(p.name for p in staging.iterdir())
            written = [out_dir / name for name in names]
            if html_path is not None:
                kept = f"the run was written to {out_dir}; the replay {html_path} was not"
                interrupt.check(kept)
                _replay_target(args, out_dir, scenario_file)  # again: the run took a while
                written.append(write_replay(result, html_path, lambda: interrupt.check(kept)))
            interrupt.check(f"the run was written to {out_dir}")
    if args.json:
        print(json.dumps(result.summary, indent=2))
    else:
        _print_summary(result.summary, written)
    if meshcat is not None and sys.stdin.isatty():
        input("The run is shown in Meshcat; press Enter to exit. ")
    return 0


MIN_EVERY = 0.05
"""[s] the finest footprint spacing ``plot --every`` draws (the control period)."""


def cmd_plot(args) -> int:
    run_dir = Path(args.run)
    every = 1.0 if args.every is None else args.every
    require_range("--every", every, low=MIN_EVERY)
    if not run_dir.is_dir() or not (run_dir / "trajectory.csv").is_file():
        raise FileNotFoundError(f"{run_dir} holds no exported run (no trajectory.csv)")
    result = load_run(run_dir)
    if result.scenario is None:
        raise FileNotFoundError(f"{run_dir} has no scenario.yaml: it cannot be redrawn")
    # Everything is checked before a figure is written: a bad --compare or
    # --time leaves the existing figures as they are.
    other = load_run(args.compare) if args.compare else None
    t_end = float(result.trajectory["t"][-1])
    if args.time is not None and not (math.isfinite(args.time) and 0.0 <= args.time <= t_end):
        raise ParameterError(f"--time must lie in [0, {t_end:g}] s, the run's span "
                             f"(got {args.time:g})")
    with deferred_interrupt() as interrupt, \
            OwnedFolder(run_dir, RUN, protected=None, inside_others=True) as folder:
        names = figure_names(result) + ([COMPARISON_PNG] if other is not None else [])
        for name in names:
            folder.may_write(name)
        # Listed before they are written: a figure finished before a Ctrl-C
        # stays the tool's own.
        folder.add(*names)
        written = write_figures(result, run_dir, every=every, t=args.time,
                                between=interrupt.check)
        if other is not None:
            interrupt.check(f"{', '.join(p.name for p in written)} were written")
            figure = comparison_figure(other, result, every=every)
            written.append(save_figure(figure, run_dir / COMPARISON_PNG, dpi=110))
            pyplot().close(figure)
        interrupt.check(f"{', '.join(p.name for p in written)} were written")
    for path in written:
        print(path)
    return 0


def cmd_batch(args) -> int:
    suite = load_suite(args.suite)
    if args.mode:
        suite = suite_with(suite, mode=args.mode)
    most = 4 * (os.cpu_count() or 1)
    if args.workers is not None and not 1 <= args.workers <= most:
        raise ParameterError(f"--workers must be >= 1 and <= {most} (4 per core; got "
                             f"{args.workers})")
    out_dir = _named_path("--out", args.out) or folder_inside(Path("out") / "batch", suite.name)
    result = run_suite(suite, out_dir, workers=args.workers, scheduler=args.scheduler,
                       protected=[suite_path(args.suite).resolve().parent])
    print(f"suite {suite.name}: {len(result.rows)} runs ({result.executed} run now, "
          f"{result.skipped} already done) in {out_dir}/")
    print(aggregates_markdown(result.aggregates))
    if result.sweep:
        print()
        print(gap_sweep_markdown(result.sweep))
    return 0


def cmd_diagram(args) -> int:
    scenario = load_named_scenario(args.scenario)
    for path in write_diagram_picture(scenario, args.out):
        print(path)
    return 0


class _VersionAction(argparse.Action):
    """``--version``: the package's version and the backend that runs the
    FPM's kernels (:mod:`fpm_drake.fpm.backend`), then exit."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS,
                 help=None):
        super().__init__(option_strings, dest, nargs=0, default=default, help=help)

    def __call__(self, parser, namespace, values, option_string=None):

        print(f"fpm-drake {__version__}, backend: {backend.describe()}")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fpm-drake",
        description="Fuzzy Potential Method with a capsule case for wide omnidirectional robots.")
    parser.add_argument("--version", action=_VersionAction,
                        help="print the version and the FPM backend (numpy or compiled; "
                             "FPM_DRAKE_BACKEND chooses) and exit")
    commands = parser.add_subparsers(dest="command", required=True)

    decide = commands.add_parser(
        "decide", help="one FPM decision at a scenario's start state",
        description="One FPM decision (translation and rotation) at the scenario's start state.")
    decide.add_argument("scenario", nargs="?", default=DEFAULT_DECIDE_SCENARIO,
                        help="scenario file or built-in name (default: %(default)s)")
    decide.add_argument("--json", action="store_true", help="print one JSON object")
    decide.set_defaults(func=cmd_decide)

    simulate = commands.add_parser(
        "simulate", help="run the closed loop and export the trajectory",
        description="Runs the closed loop (FPM controllers, omni base, sensors) until the goal, "
                    "a contact, no progress, or the time limit; writes trajectory.csv, "
                    "trajectory.npz and summary.json.")
    simulate.add_argument("scenario", nargs="?", default=DEFAULT_SIMULATE_SCENARIO,
                          help="scenario file or built-in name (default: %(default)s)")
    simulate.add_argument("--out", help="output folder (default: out/<scenario name>)")
    simulate.add_argument("--method", choices=("capsule", "circle"),
                          help="override the scenario's method")
    simulate.add_argument("--mode", choices=("plant", "kinematic"),
                          help="override the simulation mode")
    simulate.add_argument("--duration", type=float, help="time limit [s]")
    simulate.add_argument("--json", action="store_true", help="print summary.json")
    simulate.add_argument("--plot", action="store_true",
                          help="also write trajectory.png, decision.png, time_series.png")
    simulate.add_argument("--meshcat", action="store_true",
                          help="show the run live in Meshcat (localhost only)")
    simulate.add_argument("--html", help="write the offline Meshcat replay here "
                                         "(default: <out>/replay.html)")
    simulate.add_argument("--no-html", action="store_true", help="do not write a replay page")
    simulate.set_defaults(func=cmd_simulate)

    plot = commands.add_parser(
        "plot", help="redraw the figures of an exported run (no re-simulation)",
        description="Writes trajectory.png, decision.png and time_series.png into the run "
                    "folder, from trajectory.csv/.npz, summary.json and scenario.yaml.")
    plot.add_argument("run", help="a folder written by fpm-drake simulate")
    plot.add_argument("--compare", help="another run folder: also write comparison.png "
                                        "(that run left, this one right)")
    plot.add_argument("--time", type=float, help="time of the decision figure [s] "
                                                 "(default: the moment of least clearance)")
    plot.add_argument("--every", type=float, help="footprint spacing [s] (default 1)")
    plot.set_defaults(func=cmd_plot)

    batch = commands.add_parser(
        "batch", help="run a suite of scenarios on a process pool or a Dask cluster",
        description="Runs every scenario of a suite (resumable), writes results.csv (a row "
                    "per run), aggregates.csv, each run's folder, and the gap-width sweep.")
    batch.add_argument("suite", help="suite file or built-in name ("
                                     + ", ".join(builtin_names("fpm_drake.suites")) + ")")
    batch.add_argument("--workers", type=int, help="worker processes (default: one per core)")
    batch.add_argument("--scheduler", help="Dask scheduler address, or 'local' for a "
                                           "LocalCluster on loopback (default: a process pool)")
    batch.add_argument("--out", help="output folder (default: out/batch/<suite name>)")
    batch.add_argument("--mode", choices=("plant", "kinematic"), help="override the suite's")
    batch.set_defaults(func=cmd_batch)

    diagram = commands.add_parser(
        "diagram", help="the closed-loop block diagram as Graphviz (and SVG if dot exists)")
    diagram.add_argument("scenario", nargs="?", default=DEFAULT_DIAGRAM_SCENARIO,
                         help="scenario file or built-in name (default: %(default)s, the full "
                              "capability)")
    diagram.add_argument("--out", default="diagrams/closed_loop",
                         help="path without suffix (default: %(default)s)")
    diagram.set_defaults(func=cmd_diagram)
    return parser


def main(argv=None) -> int:
    """Runs a command. Every expected failure — bad input, an unreadable or
    unwritable file, a folder in use, no Dask scheduler — is one line naming
    the file or key, exit status 2; Ctrl-C is one line, exit status 130."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)  # --version loads the backend: a bad choice is an error
        return args.func(args)
    except (ParameterError, FileNotFoundError, RunFolderError) as error:
        print(f"fpm-drake: error: {' '.join(str(error).split())}", file=sys.stderr)
        return 2
    except Interrupted as interrupted:
        print(f"fpm-drake: interrupted; {interrupted}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("fpm-drake: interrupted; no unfinished run was kept", file=sys.stderr)
        return 130
    except OSError as error:  # a disk that filled up, a file that vanished, ...
        where = f"{error.filename}: " if error.filename else ""
        print(f"fpm-drake: error: {where}{error.strerror or error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
