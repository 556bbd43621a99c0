"""Regenerates BENCHMARKS.md: every table states the machine, the command and the date.

    python benchmarks/report.py [--quick] [--out BENCHMARKS.md]

Sections: the decision cost against obstacles × directions; sensing and plant
stepping; one replan of the path guidance and a control step in closed loop;
the closed loop's real-time factor (plant and kinematic modes); batch
throughput against worker count (process pool and Dask); the gap-width sweep,
and per robot model; the SE(2) worlds, on fresh seeds and BARN-like, beside an
SE(2) planner's bound; the random suite; moving obstacles and other robots;
junction meetings over 12 seeds; the safety campaign; and the long run
(``--only NAME,…`` reruns those sections and keeps the others from
``--out``). ``--quick`` runs fewer repeats and seeds (for a check that
the script works, not for the record).
"""

import argparse
import dataclasses
import datetime
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_closed_loop  # noqa: E402
import bench_control_step  # noqa: E402
import bench_decision  # noqa: E402
import bench_planner  # noqa: E402
import bench_world  # noqa: E402

from fpm_drake.batch import (  # noqa: E402
    Suite,
    SuiteEntry,
    aggregate,
    aggregates_markdown,
    finite_median,
    gap_sweep,
    gap_sweep_markdown,
    load_suite,
    run_suite,
)
from fpm_drake.fpm import backend  # noqa: E402


def machine() -> str:
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numpy
    import pydrake

    drake_version = getattr(pydrake, "__version__", None)
    if drake_version is None:
        from importlib.metadata import version

        drake_version = version("drake")
    return (f"{os.cpu_count()} × {cpu}, {platform.system()} {platform.machine()}, "
            f"Python {platform.python_version()}, numpy {numpy.__version__}, "
            f"drake {drake_version}, FPM backend {backend.backend()}")


def _judged(met: bool, wanted_backend: str) -> str:
    """"met" / "NOT met" for a target of one backend, or that this run's
    backend is another (a compiled number does not meet a numpy target)."""
    if backend.backend() != wanted_backend:
        return f"not judged: this run's backend is {backend.backend()}"
    return "met" if met else "NOT met"


def header(title: str, command: str) -> str:
    return (f"## {title}\n\nMachine: {machine()}. Date: {datetime.date.today().isoformat()}. "
            f"Command: `{command}`.\n")


def section_decision(quick: bool) -> str:
    repeats = 300 if quick else 3000
    rows = []
    for n_dir in (90, 180, 360, 720):
        for n_obs in (1, 10, 100):
            rows.append((n_dir, n_obs,
                         bench_decision.median_decision_time(n_dir, n_obs, repeats) * 1e6))
    table = ["| N directions | obstacles | median [µs] |", "|---:|---:|---:|"]
    table += [f"| {d} | {o} | {t:.1f} |" for d, o, t in rows]
    at = {(d, o): t for d, o, t in rows}
    return (header("One FPM decision (translation + rotation)",
                   f"python benchmarks/bench_decision.py --repeats {repeats}")
            + "\nRandom circles around the robot, a random range profile, the goal ahead; "
              "`fpm_drake.fpm.decision.decide`, median over the repeats.\n\n" + "\n".join(table)
            + f"\n\nTargets at N = 360: ≤ 100 µs with 10 obstacles (issue 14: ≤ 50 µs in pure "
              f"numpy) — {at[(360, 10)]:.0f} µs "
              f"({_judged(at[(360, 10)] <= 50, 'numpy')}); ≤ 300 µs with 100 — "
              f"{at[(360, 100)]:.0f} µs ({'met' if at[(360, 100)] <= 300 else 'NOT met'}); "
              f"issue 31: ≤ 30 µs compiled with 10 — {at[(360, 10)]:.0f} µs "
              f"({'met' if at[(360, 10)] <= 30 else 'NOT met'}). "
              "The obstacle-dependent part is at most linear in obstacles × directions: "
              "notches are combined by a dense mask up to 20 obstacles and a backwards sparse "
              "table (O(N log N + n)) above; most of the time is the fixed numpy call "
              "overhead.\n")


def section_world() -> str:
    s = bench_world.sensing()
    open_loop = [max((bench_world.open_loop_real_time_factor(m) for _ in range(3)),
                     key=lambda r: r["real_time_factor"]) for m in ("plant", "kinematic")]
    lines = ["| what | median [µs] |", "|---|---:|",
             f"| RangeSensor output (query object → scene → ray casting) | "
             f"{s['range_sensor_us']:.0f} |",
             f"| ray casting alone (numpy) | {s['ray_casting_numpy_us']:.0f} |",
             f"| RangeSensor + ObstacleDetector | {s['range_sensor_and_detector_us']:.0f} |",
             "", "| mode (open loop, 20 s) | time step [s] | wall [s] | real-time factor |",
             "|---|---:|---:|---:|"]
    for r in open_loop:
        lines.append(f"| {r['mode']} | {r['time_step_s']} | {r['wall_time_s']:.3f} | "
                     f"{r['real_time_factor']:.0f}× |")
    plant = open_loop[0]["real_time_factor"]
    many = bench_world.many_obstacles()
    spread, packed = many["spread"]["step_cost_ratio"], many["packed"]["step_cost_ratio"]
    many_text = (f"\n\nMany obstacles: the §4.2 closed loop (kinematic, Method II) with "
                 f"{many['columns']} more 0.1 m columns, best of 3; the wall time is the "
                 "simulation alone, the build time the diagram's.\n\n"
                 + bench_world.many_obstacles_markdown(many)
                 + f"\n\nTarget per-step cost at 1000 cylinders ≤ 1.3× the paper layout's — "
                   f"{spread:.2f}× spread, {packed:.2f}× packed "
                   f"({'met' if max(spread, packed) <= 1.3 else 'NOT met'}; columns in sensing "
                   "range are cast against the beams they can hit only, `docs/design.md` "
                   "§6.2). Building is Drake's SceneGraph registering proximity geometry, "
                   "which grows quadratically (§6.2).\n")
    return (header("Drake world: sensing and plant stepping", "python benchmarks/bench_world.py")
            + f"\n{s['beams']} beams against {s['cylinders']} cylinders and {s['boxes']} boxes; "
              "a 20 s open-loop run (constant wheel commands), best of 3.\n\n"
            + "\n".join(lines)
            + f"\n\nTargets: scan ≤ 0.5 ms — {s['range_sensor_us'] / 1e3:.2f} ms "
              f"({'met' if s['range_sensor_us'] <= 500 else 'NOT met'}); plant stepping ≥ 60× — "
              f"{plant:.0f}× ({'met' if plant >= 60 else 'NOT met'}).\n" + many_text)


def section_planner(quick: bool) -> str:
    repeats = 5 if quick else 20
    results = [bench_planner.replan_cost(repeats, resolution=r) for r in (0.05, 0.1)]
    lines = ["| resolution [m] | cells | clearance (distance transform) [ms] | cost [ms] | "
             "path (coarse to fine Dijkstra + walk back) [ms] | heading plan [ms] | "
             "one replan [ms] |",
             "|---:|---:|---:|---:|---:|---:|---:|"]
    for r in results:
        lines.append(f"| {r['resolution_m']} | {r['cells']} | {r['clearance_ms']:.1f} | "
                     f"{r['cost_ms']:.1f} | {r['path_ms']:.1f} | {r['heading_plan_ms']:.1f} | "
                     f"{r['replan_ms']:.1f} |")
    fine, fine_path = results[0]["replan_ms"], results[0]["path_replan_ms"]
    return (header("Path guidance: one replan", f"python benchmarks/bench_planner.py --repeats "
                   f"{repeats}")
            + f"\nA {bench_planner.SIZE:.0f} m × {bench_planner.SIZE:.0f} m map, 60 columns and "
              "8 walls, corner to corner; medians. SciPy only, no Drake.\n\n"
            + "\n".join(lines)
            + f"\n\nTarget one replan ≤ 20 ms at 5 cm — {fine:.1f} ms "
              f"({'met' if fine <= 20 else 'NOT met'}; without the heading plan "
              f"{fine_path:.1f} ms). One replan is the clearance of the "
              "changed map (SciPy's distance transform, C: the floor here; 6 ms for 160 000 cells "
              "on the machine of 2026-12-15, where the whole replan took 17.9 ms), the cost, "
              "the path (54 ms before the coarse-to-fine search, of which 40 ms Dijkstra on "
              "the whole grid) and the heading plan along its first 8 m "
              "(docs/design.md §8.8). The shipped default is 0.1 m.\n")


def section_closed_loop(quick: bool) -> str:
    repeats = 1 if quick else 3
    rows = [bench_closed_loop.measure(mode, repeats) for mode in ("plant", "kinematic")]
    cli = [bench_closed_loop.measure_cli(mode, repeats) for mode in ("plant", "kinematic")]
    lines = ["| mode | time step [s] | control period [s] | simulated [s] | wall [s] | "
             "real-time factor | outcome |", "|---|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        lines.append(f"| {r['mode']} | {r['time_step_s']} | {r['control_period_s']} | "
                     f"{r['sim_time_s']:.2f} | {r['wall_time_s']:.3f} | "
                     f"{r['real_time_factor']:.0f}× | {r['outcome']} |")
    cli_lines = ["| mode | benchmark | `fpm-drake simulate` prints | ratio |",
                 "|---|---:|---:|---:|"]
    ratios = []
    for r, c in zip(rows, cli):
        ratio = c["real_time_factor"] / r["real_time_factor"]
        ratios.append(ratio)
        cli_lines.append(f"| {r['mode']} | {r['real_time_factor']:.0f}× | "
                         f"{c['real_time_factor']:.0f}× | {ratio:.2f} |")
    within = all(ratio >= 0.85 for ratio in ratios)
    plant, kinematic = rows[0]["real_time_factor"], rows[1]["real_time_factor"]
    step_ms = rows[1]["wall_time_s"] / (rows[1]["sim_time_s"] / rows[1]["control_period_s"]) * 1e3
    needed_ms = rows[1]["control_period_s"] / 200.0 * 1e3
    return (header("Closed loop: the paper's §4.2 gap, Method II",
                   f"python benchmarks/bench_closed_loop.py --repeats {repeats}")
            + "\nBest of the repeats after a warm-up; every run builds its diagram; 20 Hz "
              "Python FPM controllers, sensors at the control rate, the clearance checked "
              "after every step, PMF logging off.\n\n" + "\n".join(lines)
            + "\n\nWhat `fpm-drake simulate --mode MODE` prints for its default scenario (this "
              "run) with its default outputs on (PMF logging, the replay page built from the "
              f"logged trajectory after the run), best of {repeats} fresh processes:\n\n"
            + "\n".join(cli_lines)
            + f"\n\nTargets (issue 14): plant ≥ 85× at a 10 ms step — {plant:.1f}× "
              f"({'met' if plant >= 85 else 'NOT met'}); kinematic ≥ 200× in pure numpy — "
              f"{kinematic:.0f}× ({_judged(kinematic >= 200, 'numpy')}: a kinematic run "
              "is one Python control step per 0.05 s — the scan and detection, both "
              f"decisions, the safety governor, the IK, the base, the monitor and the loggers "
              f"— {step_ms:.2f} ms each; 200× would need {needed_ms:.2f} ms); what "
              "`fpm-drake simulate` prints within 15 % of the benchmark — "
              f"{min(ratios):.2f} of it at worst ({'met' if within else 'NOT met'}). "
              f"Issue 31 (compiled): kinematic ≥ 150× — {kinematic:.1f}× "
              f"({'met' if kinematic >= 150 else 'NOT met'}); plant ≥ 60× — {plant:.1f}× "
              f"({'met' if plant >= 60 else 'NOT met'}).\n")


def throughput_suite(runs: int) -> Suite:
    return Suite(name="throughput", mode="kinematic", methods=["capsule"], entries=[
        SuiteEntry(family="four_column_gap", params={"spacing": 1.8}, seeds=list(range(runs)))])


def section_throughput(quick: bool) -> str:
    runs = 8 if quick else 40
    lines = ["| executor | workers | runs | wall [s] | runs / min | runs / min / core |",
             "|---|---:|---:|---:|---:|---:|"]
    measured = []
    for label, workers, scheduler in (("serial (this process)", 1, None),
                                      ("process pool", 1, None), ("process pool", 2, None),
                                      ("Dask LocalCluster", 2, "local")):
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            run_suite(throughput_suite(runs), out, workers=workers, scheduler=scheduler,
                      progress=False, serial=label.startswith("serial"))
            wall = time.perf_counter() - start
        per_minute = runs / wall * 60
        measured.append((label, workers, per_minute))
        lines.append(f"| {label} | {workers} | {runs} | {wall:.1f} | {per_minute:.0f} | "
                     f"{per_minute / workers:.0f} |")
    pool_one = next(m for m in measured if m[0] == "process pool" and m[1] == 1)[2]
    pool_two = next(m for m in measured if m[0] == "process pool" and m[1] == 2)[2]
    return (header("Batch throughput", "python benchmarks/report.py (section 'throughput')")
            + f"\n{runs} kinematic runs of the §4.2 gap (four-column layout, 1.8 m, Method II, "
              "seeded start jitter); the wall time includes starting the workers.\n\n"
            + "\n".join(lines)
            + "\n\nA generated scenario gets the full capability (sensed path guidance, "
              "passage alignment, tracking): a run costs two to three times the wall of "
              "the paper-pinned one (section 'Closed loop').\n\nTarget (issue 14) ≥ 300 runs "
              f"per minute per core — {pool_one:.0f} with one worker "
              f"({'met' if pool_one >= 300 else 'NOT met'}; issue 31: ≥ 150 — "
              f"{'met' if pool_one >= 150 else 'NOT met'}). Two workers on this 2-core machine: "
              f"{pool_two / pool_one:.2f}× one worker (near-linear means ≈ 2×; the rest is "
              "worker start-up and the shared machine).\n")


def _suite_section(name: str, quick: bool, title: str, extra: str = "",
                   by_parameters: bool = False) -> str:
    suite = load_suite(name)
    if quick:
        suite.entries = [dataclasses.replace(e, grid={k: v[:2] for k, v in e.grid.items()},
                                             seeds=e.seeds[:1]) for e in suite.entries]
    out = ROOT / "out" / "benchmarks" / name
    shutil.rmtree(out, ignore_errors=True)  # measure this code: no resumed runs
    result = run_suite(suite, out, progress=False)
    text = (header(title, f"fpm-drake batch {name} --out out/benchmarks/{name}")
            + f"\n{suite.description}; {len(result.rows)} runs, {suite.mode} mode. Rates with "
              "95 % Wilson intervals; medians of time and path over successful runs.\n\n"
            + aggregates_markdown(result.aggregates) + "\n")
    if by_parameters:
        text += ("\nPer grid point:\n\n"
                 + aggregates_markdown(aggregate(result.rows, by_parameters=True)) + "\n")
    steps = {method: finite_median(r.get("control_step_ms_median") for r in result.rows
                                  if r["method"] == method)
             for method in suite.methods}
    steps = {method: ms for method, ms in steps.items() if ms is not None}
    if steps:
        text += ("\nMedian control step (the robot's work per 20 Hz step: the FPM "
                 "controller, the tracker and the path guidance — planner and map updates — "
                 "not the simulated sensors; median over the runs of each run's median): "
                 + ", ".join(f"{method} {ms:.2f} ms" for method, ms in steps.items())
                 + " (issue 12 target ≤ 1 ms).\n")
    sweep = gap_sweep(result.rows)
    if sweep and name == "gap_sweep_models":
        text += ("\nThe narrowest gap each model passes *through*, every width from it on "
                 "(the path crosses the gap line inside the opening, no collision), beside "
                 "what it must pass: its own least extent + 2 d_s + 5 % (met: every width "
                 "tried from it on was passed through).\n\n"
                 + models_markdown(sweep) + "\n\n" + gap_sweep_markdown(sweep) + "\n")
    if sweep and name == "gap_sweep":
        from fpm_drake.plotting import gap_sweep_figure, pyplot

        figure = gap_sweep_figure(sweep)
        figure.savefig(ROOT / "benchmarks" / "gap_sweep.png", dpi=110)
        pyplot().close(figure)
        text += ("\nThe narrowest gap passed *through* (the path crosses the gap line inside "
                 "the opening, no collision); plot: `benchmarks/gap_sweep.png`.\n\n"
                 + gap_sweep_markdown(sweep) + "\n")
    return text + extra


def models_markdown(sweep) -> str:
    """Per robot model (the sweep's ``[model]`` label): the width every wider
    gap was passed from, per gap kind, and the width it must pass from."""
    kinds = sorted({s["kind"].split(" [")[0] for s in sweep})
    models = {}
    for s in sweep:
        kind, _, model = s["kind"].partition(" [")
        entry = models.setdefault(model.rstrip("]") or "wide_robot",
                                  {"limit": s["body_limit_m"], "points": []})
        entry[kind] = s["passes_all_from_m"]
        entry["points"] += s["points"]
    lines = ["| model | depth [m] | must pass from [m] | " + " | ".join(
                 f"{k}: passes from [m]" for k in kinds) + " | all met |",
             "|---|---:|---:|" + "---:|" * len(kinds) + "---|"]
    for model, entry in models.items():
        required = (entry["limit"] + 2 * 0.3) * 1.05
        # Met: every width tried from the required one on was passed through.
        due = [ok for width, ok in entry["points"] if width >= required - 1e-9]
        met = bool(due) and all(due) and all(entry.get(k) is not None for k in kinds)
        cells = [entry.get(k) for k in kinds]
        shown_required = f"{required:.4f}".rstrip("0").rstrip(".")
        lines.append(f"| {model} | {entry['limit']:.2f} | {shown_required} | " + " | ".join(
            "none" if c is None else f"{c:.2f}" for c in cells) + f" | {'yes' if met else 'no'} |")
    return "\n".join(lines)


def bounds_file(suite: str) -> Path:
    """OMPL's bound per world of an SE(2) suite (``se2_reference.py bounds``;
    OMPL is not a runtime dependency, so the bounds are kept as data,
    ``benchmarks/results/<suite>_bounds.csv``, and rerun by hand)."""
    return ROOT / "benchmarks" / "results" / f"{suite}_bounds.csv"


def section_se2(quick: bool, suite: str = "se2",
                title: str = "SE(2) worlds against an SE(2) planner's bound") -> str:
    """An SE(2) suite beside an SE(2) planner's bound for each world, and
    issue 30's targets: reached share, time / bound, true clearance, twins."""
    import statistics

    import se2_reference

    text = _suite_section(suite, quick, title)
    out = ROOT / "out" / "benchmarks" / suite
    worlds = out / "worlds.json"
    worlds.write_text(json.dumps(se2_reference.world_records(suite)))
    bounds = bounds_file(suite)
    rows = se2_reference.joined_rows(out / "results.csv", bounds, worlds)
    reached = [r for r in rows if r["success"] == "True"]
    ratios = [r["time_over_bound"] for r in reached if "time_over_bound" in r]
    kept = [r for r in reached if (r.get("true_clearance_m") or 0.0) >= 0.15]
    by_world = {r["world_id"]: r for r in rows}
    twins = [(by_world[r["world_id"].removesuffix("_mirror")], r) for r in rows
             if r["world_id"].endswith("_mirror")]
    same = [a for a, b in twins if a["outcome"] == b["outcome"] and (
        not a["time_to_goal_s"] or abs(float(b["time_to_goal_s"]) - float(a["time_to_goal_s"]))
        <= 0.1 * float(a["time_to_goal_s"]))]
    median_ratio = f"{statistics.median(ratios):.2f}" if ratios else "none"
    targets = (
        f"\nTargets (issue 30): reached {len(reached)}/{len(rows)} "
        f"({len(reached) / len(rows):.1%}; target ≥ 95 %); median time / bound "
        f"{median_ratio} (target ≤ 1.5); reached runs keeping ≥ 0.15 m true "
        f"clearance {len(kept)}/{len(reached)} ({len(kept) / max(len(reached), 1):.1%}; "
        f"target ≥ 90 %); mirrored twins with the same outcome and times within 10 % "
        f"{len(same)}/{len(twins)}. Bounds: `{bounds.relative_to(ROOT)}` (OMPL "
        "RRT-Connect then PRM*, the true body keeping d_s; the shorter of its path and the "
        "generator's certified witness, over v_max; `python benchmarks/se2_reference.py`). "
        "True clearance: the exact body at the logged poses.\n\n")
    return text + targets + se2_reference.summary_markdown(rows) + "\n"


def section_safety(quick: bool) -> str:
    script = ROOT / "benchmarks" / "safety_campaign.py"
    if not script.exists():
        return ""
    runs = 60 if quick else 1000
    completed = subprocess.run([sys.executable, str(script), "--runs", str(runs), "--markdown"],
                               capture_output=True, text=True, check=True)
    return completed.stdout


def section_long_run(quick: bool) -> str:
    script = ROOT / "benchmarks" / "long_run.py"
    hours = "0.05" if quick else "1"
    completed = subprocess.run([sys.executable, str(script), "--hours", hours, "--markdown"],
                               capture_output=True, text=True, check=True)
    return completed.stdout


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--out", default=str(ROOT / "BENCHMARKS.md"))
    parser.add_argument("--only", default="",
                        help="comma-separated sections to rerun (" + ", ".join(SECTIONS)
                             + "); the others are kept as they are in --out")
    args = parser.parse_args()
    only = [name for name in args.only.split(",") if name]
    unknown = sorted(set(only) - set(SECTIONS))
    if unknown:
        parser.error(f"--only: unknown section(s) {', '.join(unknown)}; "
                     f"allowed: {', '.join(SECTIONS)}")
    out = Path(args.out)
    kept = _sections_of(out.read_text()) if only and out.exists() else {}
    texts = []
    for name, (title, make) in SECTIONS.items():
        if only and name not in only and title in kept:
            texts.append(kept[title])
        else:
            texts.append(make(args.quick))
    out.write_text("\n".join([INTRO] + [t for t in texts if t]))
    print(json.dumps({"written": args.out}))


INTRO = ("# Benchmarks\n\nRegenerated by `python benchmarks/report.py` (one section: "
         "`--only NAME`). This machine is shared: repeated runs vary by about ±10 %.\n")

def section_control_step(quick: bool) -> str:
    repeats = 1 if quick else 3
    rows = [bench_control_step.measure(family, seed, repeats)
            for family, seed in bench_control_step.SCENARIOS]
    lines = ["| scenario | outcome | control step, median [ms] | FPM controller alone, median "
             "[ms] | control step, max [ms] | real-time factor |", "|---|---|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['family']} seed {r['seed']} | {r['outcome']} | "
                     f"{r['control_step_ms_median']:.2f} | {r['controller_step_ms_median']:.2f} | "
                     f"{r['control_step_ms_max']:.1f} | {r['real_time_factor']:.0f}× |")
    worst = max(r["control_step_ms_median"] for r in rows)
    office = next(r["real_time_factor"] for r in rows if r["family"] == "office_floor")
    return (header("Control step in closed loop",
                   f"python benchmarks/bench_control_step.py --repeats {repeats}")
            + "\nGenerated scenarios with the full default capability (sensed guidance, passage "
              "alignment, tracking), kinematic mode; a control step is the robot's work at "
              "one instant: the FPM controller's update, the tracker's, and the path "
              "guidance's (carrot, replans, the mapper's update), not the simulated sensors' "
              "scan and detection; least median of "
              f"{repeats} runs each. The real-time factor is the whole closed loop's (the "
              "sensors, the replans and Drake's stepping included), the best of the runs.\n\n"
            + "\n".join(lines)
            + f"\n\nTarget median ≤ 1 ms including guidance (issue 12) — worst here "
              f"{worst:.2f} ms ({'met' if worst <= 1.0 else 'NOT met'}); issue 31: ≤ 0.5 ms "
              f"({'met' if worst <= 0.5 else 'NOT met'}); a generated office floor with the full "
              f"capability ≥ 100× real time — {office:.0f}× "
              f"({'met' if office >= 100 else 'NOT met'}: its SE(2) replans, ~20 ms every "
              "second, are about half of its wall time). Where the time goes: "
              "docs/design.md §6.8; the compiled core: §6.10.\n")


SECTIONS = {
    "decision": ("One FPM decision (translation + rotation)", section_decision),
    "world": ("Drake world: sensing and plant stepping", lambda quick: section_world()),
    "closed_loop": ("Closed loop: the paper's §4.2 gap, Method II", section_closed_loop),
    "planner": ("Path guidance: one replan", section_planner),
    "control_step": ("Control step in closed loop", section_control_step),
    "throughput": ("Batch throughput", section_throughput),
    "gap_sweep": ("Gap-width sweep",
                  lambda quick: _suite_section("gap_sweep", quick, "Gap-width sweep")),
    "gap_sweep_models": ("Gap-width sweep per robot model",
                         lambda quick: _suite_section("gap_sweep_models", quick,
                                                      "Gap-width sweep per robot model")),
    "se2": ("SE(2) worlds against an SE(2) planner's bound", section_se2),
    "se2_fresh": ("SE(2) worlds on fresh seeds",
                  lambda quick: section_se2(quick, "se2_fresh", "SE(2) worlds on fresh seeds")),
    "barn": ("BARN-like worlds against an SE(2) planner's bound",
             lambda quick: section_se2(quick, "barn",
                                       "BARN-like worlds against an SE(2) planner's bound")),
    "random": ("Random suite", lambda quick: _suite_section("random", quick, "Random suite")),
    "moving": ("Moving obstacles and other robots",
               lambda quick: _suite_section("moving", quick,
                                            "Moving obstacles and other robots")),
    "junctions": ("Junction meetings, 12 seeds",
                  lambda quick: _suite_section("junctions", quick,
                                               "Junction meetings, 12 seeds",
                                               by_parameters=True)),
    "safety": ("Safety campaign", section_safety),
    "long_run": ("Long run", section_long_run),
}
"""Name → (the section's title, as in its ``## `` header; the function that
measures it and returns its text)."""


def _sections_of(text: str) -> dict:
    """The ``## `` sections of an existing report, title → text."""
    parts = ("\n" + text).split("\n## ")[1:]
    return {part.split("\n", 1)[0].strip(): "## " + part.rstrip("\n") + "\n" for part in parts}


if __name__ == "__main__":
    main()
