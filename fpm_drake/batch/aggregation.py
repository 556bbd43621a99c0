"""What a suite's results say: per family and method the share reached (with a
Wilson interval), medians, and the gap sweep's narrowest opening passed."""

import json
import math
import statistics

from fpm_drake.metrics import wilson_interval
from fpm_drake.robot_model import ROBOT_URL, body_half_depth
from fpm_drake.scenario import model_stem

TIMING_FIELDS = ("wall_time_s", "real_time_factor", "controller_step_ms_median",
                 "controller_step_ms_max", "control_step_ms_median", "control_step_ms_max")
"""Summary fields that measure this machine, not the run: they differ between
otherwise identical runs."""


RESULT_COLUMNS = ("run_id", "family", "method", "seed", "parameters", "mirrored", "outcome",
                  "success",
                  "passed_gap",
                  "collided", "stuck", "timeout", "time_to_goal_s", "sim_time_s",
                  "path_length_m", "min_clearance_m", "time_below_safety_distance_share",
                  "mean_abs_jerk", "mean_abs_angular_acceleration", "controller_step_ms_median",
                  "controller_step_ms_max", "control_step_ms_median", "control_step_ms_max",
                  "shortest_path_m", "barn_score", "wall_time_s", "error")


def finite_median(values):
    """The median of the finite values among ``values`` (numbers or CSV strings;
    None and "" skipped), or None if there are none."""
    values = [float(v) for v in values if v is not None and v != "" and math.isfinite(float(v))]
    return statistics.median(values) if values else None


def _flag(value) -> bool:
    return value is True or value == "True"


def aggregate(rows, by_parameters: bool = False) -> list[dict]:
    """Per family and method: rates with 95 % Wilson intervals, and medians.
    With ``by_parameters``, per family, parameters (the grid's point, e.g.
    ``junction {"angle": 1.5708, "width": 1.6}`` in the ``family`` column)
    and method."""
    groups = {}
    for row in rows:
        family = row["family"] + _robot_label(json.loads(row["parameters"]))
        if by_parameters:
            family = f"{row['family']} {row['parameters']}"
        groups.setdefault((family, row["method"]), []).append(row)
    aggregates = []
    for (family, method), members in sorted(groups.items()):
        n = len(members)
        entry = {"family": family, "method": method, "runs": n,
                 "errors": sum(r["outcome"] == "error" for r in members)}
        for flag in ("success", "collided", "stuck", "timeout"):
            k = sum(_flag(r[flag]) for r in members)
            low, high = wilson_interval(k, n)
            entry[f"{flag}_rate"] = k / n
            entry[f"{flag}_ci_low"], entry[f"{flag}_ci_high"] = low, high
        successes = [r for r in members if _flag(r["success"])]
        entry["median_time_to_goal_s"] = finite_median(r["time_to_goal_s"] for r in successes)
        entry["median_path_length_m"] = finite_median(r["path_length_m"] for r in successes)
        entry["median_min_clearance_m"] = finite_median(r["min_clearance_m"] for r in members)
        entry["median_barn_score"] = finite_median(r["barn_score"] for r in members)
        entry["median_controller_step_ms"] = finite_median(r["controller_step_ms_median"]
                                                     for r in members)
        entry["median_control_step_ms"] = finite_median(r.get("control_step_ms_median")
                                                  for r in members)
        aggregates.append(entry)
    return aggregates


def aggregates_markdown(aggregates) -> str:
    lines = ["| family | method | runs | success (95 % CI) | collision (95 % CI) | stuck | "
             "timeout | median time to goal [s] | median path [m] | median min clearance [m] "
             "| median BARN score |",
             "|---|---|---:|---|---|---:|---:|---:|---:|---:|---:|"]

    def number(value, digits=2):
        return "–" if value is None else f"{float(value):.{digits}f}"

    for a in aggregates:
        lines.append(
            f"| {a['family']} | {a['method']} | {a['runs']} | "
            f"{a['success_rate']:.0%} ({a['success_ci_low']:.0%}–{a['success_ci_high']:.0%}) | "
            f"{a['collided_rate']:.0%} ({a['collided_ci_low']:.0%}–{a['collided_ci_high']:.0%}) "
            f"| {a['stuck_rate']:.0%} | {a['timeout_rate']:.0%} | "
            f"{number(a['median_time_to_goal_s'], 1)} | {number(a['median_path_length_m'])} | "
            f"{number(a['median_min_clearance_m'])} | {number(a['median_barn_score'])} |")
    return "\n".join(lines)


SWEEP_PARAMETER = {"gap": "width", "doorway": "width", "four_column_gap": "spacing"}


def _robot_label(parameters: dict) -> str:
    """`` [model]`` for a run of a suite entry's own robot model (its
    ``robot``, :class:`fpm_drake.batch.SuiteEntry`), else empty."""
    model = parameters.get("robot")
    return "" if not model else f" [{model_stem(model)}]"


def gap_sweep(rows) -> list[dict]:
    """The narrowest gap each method passes through, per gap family (and kind).

    A width counts as passed when the robot's path crossed the gap line
    inside the opening (``passed_gap``; going round the obstacles does not
    count) without a collision. ``narrowest_passed`` is the smallest such
    width; ``passes_all_from`` the smallest from which every wider one in the
    sweep was passed too.
    """
    table = {}
    for row in rows:
        family = row["family"]
        if family not in SWEEP_PARAMETER:
            continue
        parameters = json.loads(row["parameters"])
        kind = parameters.get("kind", "wall" if family == "doorway" else "columns")
        if parameters.get("side_walls"):
            kind += " + side walls"
        angle = float(parameters.get("approach_angle", 0.0))
        if angle:
            kind += f", {math.degrees(angle):.0f}°"
        key = (family, kind + _robot_label(parameters), row["method"],
               parameters.get("robot", ROBOT_URL))
        table.setdefault(key, []).append((float(parameters[SWEEP_PARAMETER[family]]),
                                          _flag(row["passed_gap"]) and not _flag(
                                              row["collided"])))
    results = []
    for (family, kind, method, model), points in sorted(table.items()):
        widths = sorted({w for w, _ in points})
        passed = {w: all(ok for v, ok in points if v == w) for w in widths}
        narrowest = min((w for w in widths if passed[w]), default=None)
        from_all = None
        for w in reversed(widths):
            if not passed[w]:
                break
            from_all = w
        results.append({"family": family, "kind": kind, "method": method,
                        "widths_tried": len(widths), "narrowest_passed_m": narrowest,
                        "passes_all_from_m": from_all,
                        "body_limit_m": 2.0 * body_half_depth("none", model),
                        "points": [(w, passed[w]) for w in widths]})
    return results


def gap_sweep_markdown(sweep) -> str:
    lines = ["| gap | method | widths tried | narrowest passed [m] | passes every width from [m] "
             "| body limit [m] |", "|---|---|---:|---:|---:|---:|"]
    for s in sweep:
        narrowest = "none" if s["narrowest_passed_m"] is None else f"{s['narrowest_passed_m']:.2f}"
        from_all = "none" if s["passes_all_from_m"] is None else f"{s['passes_all_from_m']:.2f}"
        lines.append(f"| {s['family']} ({s['kind']}) | {s['method']} | {s['widths_tried']} | "
                     f"{narrowest} | {from_all} | {s['body_limit_m']:.2f} |")
    return "\n".join(lines)


def comparable(summary_row: dict) -> dict:
    """A row without the fields that measure the machine (for equality tests)."""
    return {k: v for k, v in summary_row.items() if k not in TIMING_FIELDS}
