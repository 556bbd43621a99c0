"""Figures of a run, like the paper's: the trajectory (Figs. 13–14), the PMFs of
one control step (Figs. 7, 9, 12), and time series.

Every function takes a :class:`fpm_drake.export.RunResult` — from
:func:`fpm_drake.simulation.simulate` or read back by
:func:`fpm_drake.export.load_run` — and returns a matplotlib Figure; nothing
is re-simulated. :func:`write_figures` writes the PNGs of a run folder.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from fpm_drake.fpm.capsule import Capsule, capsule_outline
from fpm_drake.fpm.directions import direction_grid
from fpm_drake.fpm.planar_scene import robot_to_world
from fpm_drake.output.atomic import save_figure
from fpm_drake.robot_model import model_outlines

TRAJECTORY_PNG = "trajectory.png"
DECISION_PNG = "decision.png"
TIME_SERIES_PNG = "time_series.png"
COMPARISON_PNG = "comparison.png"
OBSTACLE_COLOUR = "0.45"
SAFETY_COLOUR = "0.6"


def pyplot():
    """matplotlib.pyplot, imported on first use with the configured backend."""
    import matplotlib

    matplotlib.use(matplotlib.get_backend())  # respects MPLBACKEND (Agg in tests)
    import matplotlib.pyplot as plt

    return plt


def _pose_at(trajectory, t: float, prefix: str = "") -> np.ndarray:
    """The pose logged nearest ``t``: the main robot's, or with ``prefix``
    ``"{name}_"`` another robot's."""
    k = int(np.argmin(np.abs(trajectory["t"] - t)))
    return np.array([trajectory[f"{prefix}{axis}"][k] for axis in ("x", "y", "theta")])


def draw_world(ax, scenario, t: float = 0.0) -> None:
    """Obstacles with their safety circles (radius r_o + d_s, dashed; paper Figs. 5
    and 15), boxes and walls, moving obstacles at time ``t``, start and goal."""
    from matplotlib.patches import Circle, Polygon

    safety = scenario.controller.translational.safety_distance
    for c in scenario.world.cylinders:
        ax.add_patch(Circle((c.x, c.y), c.radius, color=OBSTACLE_COLOUR, zorder=2))
        ax.add_patch(Circle((c.x, c.y), c.radius + safety, fill=False, ls="--",
                            color=SAFETY_COLOUR, zorder=2))
    for box in scenario.world.all_boxes():
        corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * [box.length / 2,
                                                                     box.width / 2]
        ax.add_patch(Polygon(robot_to_world(corners, (box.x, box.y, box.yaw)), closed=True,
                             color=OBSTACLE_COLOUR, zorder=2))
    for m in scenario.world.moving_cylinders:
        x, y = m.position(t)
        ax.add_patch(Circle((x, y), m.radius, color="tab:orange", alpha=0.7, zorder=2))
    start, goal = scenario.robot.start, scenario.goal
    ax.plot(start.x, start.y, "o", color="tab:green", ms=8, zorder=5, label="start")
    ax.plot(goal.x, goal.y, "*", color="tab:red", ms=14, zorder=5, label="goal")


def draw_trajectory(ax, result, every: float = 1.0, colour_map: str = "viridis"):
    """The path coloured by time, with the real footprint and the capsule drawn
    every ``every`` seconds (paper Figs. 13–14); other robots' paths dashed,
    their footprints in the same time colours (Fig. 1). Returns the main
    path's LineCollection."""
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Polygon

    scenario, trajectory = result.scenario, result.trajectory
    draw_world(ax, scenario)
    points = np.column_stack([trajectory["x"], trajectory["y"]])
    segments = np.stack([points[:-1], points[1:]], axis=1)
    path = LineCollection(segments, cmap=colour_map, linewidths=2, zorder=4)
    path.set_array(trajectory["t"][:-1])
    ax.add_collection(path)
    capsule = Capsule(**result.summary["capsule"])
    outline = capsule_outline(capsule)
    footprints = model_outlines(scenario.robot.arm, scenario.robot.model)
    norm = path.norm
    norm.autoscale(trajectory["t"])
    colours = path.get_cmap()
    t_end = trajectory["t"][-1]
    # The other robots (paper Fig. 1): dashed paths, their footprints at the
    # same instants in the same time colours, so who was where when reads
    # off the colour.
    others = [(f"{name}_", model_outlines(o.arm, o.model), o, name)
              for name, o in zip(scenario.robot_names()[1:], scenario.other_robots)
              if f"{name}_x" in trajectory]
    for prefix, _, other, name in others:
        other_points = np.column_stack([trajectory[f"{prefix}x"], trajectory[f"{prefix}y"]])
        other_path = LineCollection(np.stack([other_points[:-1], other_points[1:]], axis=1),
                                    cmap=colour_map, norm=norm, linewidths=1.5,
                                    linestyles="dashed", zorder=4)
        other_path.set_array(trajectory["t"][:-1])
        ax.add_collection(other_path)
        ax.plot(other.goal.x, other.goal.y, "x", color="k", ms=8, zorder=5)
        ax.annotate(name, other_points[0], textcoords="offset points", xytext=(4, 4),
                    fontsize=8)
    for t in np.arange(0.0, t_end + 1e-9, every):
        colour = colours(norm(t))
        pose = _pose_at(trajectory, t)
        for footprint in footprints:
            ax.add_patch(Polygon(robot_to_world(footprint, pose), closed=True, fill=False,
                                 ec=colour, lw=1.0, zorder=3))
        ax.plot(*robot_to_world(np.vstack([outline, outline[:1]]), pose).T, ":", color=colour,
                lw=0.8, zorder=3)
        front = robot_to_world(np.array([[0.0, 0.0], [0.25, 0.0]]), pose)
        ax.plot(*front.T, "-", color=colour, lw=1.0, zorder=3)
        for prefix, other_footprints, _, _ in others:
            other_pose = _pose_at(trajectory, t, prefix)
            for footprint in other_footprints:
                ax.add_patch(Polygon(robot_to_world(footprint, other_pose), closed=True,
                                     fill=False, ec=colour, lw=1.0, ls="--", zorder=3))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    outcome = result.summary["outcome"].replace("_", " ")
    ax.set_title(f"{result.summary['scenario']} — method {result.summary['method']}: {outcome}")
    ax.autoscale_view()
    return path


def trajectory_figure(result, every: float = 1.0):
    """One run: path, footprint and capsule every ``every`` s, time colour bar."""
    plt = pyplot()
    figure, ax = plt.subplots(figsize=(9, 6), layout="constrained")
    path = draw_trajectory(ax, result, every)
    figure.colorbar(path, ax=ax, label="time [s]")
    ax.legend(loc="upper left", fontsize=8)
    return figure


def comparison_figure(result_a, result_b, every: float = 1.0):
    """Two runs side by side (e.g. Method I vs Method II), shared axes and colour bar."""
    plt = pyplot()
    figure, axes = plt.subplots(1, 2, figsize=(15, 6), sharex=True, sharey=True,
                                layout="constrained")
    paths = [draw_trajectory(ax, result, every) for ax, result in zip(axes, (result_a,
                                                                           result_b))]
    t_max = max(r.trajectory["t"][-1] for r in (result_a, result_b))
    for path in paths:
        path.set_clim(0.0, t_max)
    figure.colorbar(paths[-1], ax=list(axes), label="time [s]")
    axes[0].legend(loc="upper left", fontsize=8)
    return figure


def decision_step(result, t: float | None = None) -> int:
    """Index of the control step nearest ``t``; default: the step of the smallest
    clearance (the most telling moment of a run)."""
    pmf_t = result.pmfs["pmf_t"]
    if t is None:
        k = int(np.argmin(result.trajectory["clearance"]))
        t = result.trajectory["t"][k]
    return int(np.argmin(np.abs(pmf_t - t)))


def decision_figure(result, t: float | None = None):
    """μ_g, μ_o, μ_mix over direction for one control step (paper Figs. 7, 9, 12),
    translation on top, rotation below, the chosen direction marked. The x axis
    is CCW from the front; the top axis gives the paper's clockwise angle."""
    if not result.pmfs:
        raise ValueError("this run has no PMF log (it was run with log_pmfs=False)")
    plt = pyplot()
    step = decision_step(result, t)
    t_step = float(result.pmfs["pmf_t"][step])
    n = result.pmfs["translational_mu_mix"].shape[1]
    psi = direction_grid(n)
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(9, 7), sharex=True,
                                         layout="constrained")
    k = int(np.argmin(np.abs(result.trajectory["t"] - t_step)))
    phi_out = result.trajectory["cmd_phi_out"][k]
    phi_ori = result.trajectory["cmd_phi_ori"][k]
    for ax, prefix, chosen, label in ((top, "translational", phi_out, "φ_out"),
                                      (bottom, "rotational", phi_ori, "φ_ori")):
        ax.plot(psi, result.pmfs[f"{prefix}_mu_goal"][step], label="μ_g (goal)")
        ax.plot(psi, result.pmfs[f"{prefix}_mu_obstacle"][step], label="μ_o (obstacles)")
        ax.plot(psi, result.pmfs[f"{prefix}_mu_mix"][step], lw=2, label="μ_mix = μ_g·μ_o")
        ax.axvline(chosen, color="tab:red", ls="--",
                   label=f"{label} = {chosen:+.2f} rad (paper: {-chosen:+.2f} cw)")
        ax.set_ylim(-0.02, 1.05)
        ax.set_ylabel("grade")
        ax.set_title(f"{prefix} PMFs at t = {t_step:.2f} s")
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(alpha=0.3)
    bottom.set_xlim(-math.pi, math.pi)
    bottom.set_xlabel("direction ψ [rad], counter-clockwise from the front")
    paper = top.secondary_xaxis("top", functions=(lambda x: -x, lambda x: -x))
    paper.set_xlabel("paper convention: clockwise from the front [rad]")
    return figure


def time_series_figure(result):
    """Speed, ω, heading, clearance and wheel speeds over time."""
    plt = pyplot()
    tr = result.trajectory
    figure, axes = plt.subplots(5, 1, figsize=(9, 10), sharex=True, layout="constrained")
    axes[0].plot(tr["t"], np.hypot(tr["v_x"], tr["v_y"]), label="actual")
    axes[0].plot(tr["t"], tr["cmd_v_out"], "--", label="v_out (command)")
    axes[0].set_ylabel("speed [m/s]")
    axes[1].plot(tr["t"], tr["omega"], label="actual")
    axes[1].plot(tr["t"], tr["cmd_omega"], "--", label="command")
    axes[1].set_ylabel("ω [rad/s]")
    axes[2].plot(tr["t"], tr["theta"], label="θ")
    axes[2].plot(tr["t"], tr["cmd_target_heading"], "--", label="target θ + φ_ori")
    axes[2].set_ylabel("heading [rad]")
    axes[3].plot(tr["t"], tr["clearance"], label="body ↔ world")
    axes[3].axhline(0.0, color="tab:red", lw=0.8)
    axes[3].set_ylabel("clearance [m]")
    i = 1
    while f"wheel_{i}" in tr:
        axes[4].plot(tr["t"], tr[f"wheel_{i}"], label=f"wheel {i}")
        i += 1
    axes[4].set_ylabel("wheel speed [m/s]")
    axes[4].set_xlabel("t [s]")
    for ax in axes:
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].set_title(f"{result.summary['scenario']} — method {result.summary['method']}")
    return figure


def figure_names(result) -> list[str]:
    """The files :func:`write_figures` writes for ``result``."""
    return [TRAJECTORY_PNG, TIME_SERIES_PNG] + ([DECISION_PNG] if result.pmfs else [])


def write_figures(result, out_dir, every: float = 1.0, t: float | None = None,
                  between=None) -> list[Path]:
    """Writes trajectory.png, time_series.png and (if PMFs were logged)
    decision.png into ``out_dir``, each atomically (an interrupted write
    keeps the figure before); returns their paths. ``between(kept)``, if
    given, is called before each figure with a note of what is written so
    far (e.g. to take Ctrl-C there)."""
    plt = pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    makers = {TRAJECTORY_PNG: lambda: trajectory_figure(result, every),
              TIME_SERIES_PNG: lambda: time_series_figure(result),
              DECISION_PNG: lambda: decision_figure(result, t)}
    written = []
    for name in figure_names(result):
        if between is not None:
            between(f"{', '.join(p.name for p in written) or 'no figure'} written, the "
                    f"other figures as they were")
        figure = makers[name]()
        written.append(save_figure(figure, out / name, dpi=110))
        plt.close(figure)
    return written


def gap_sweep_figure(sweep):
    """Success against gap width per method, with the body's geometric limit."""
    plt = pyplot()
    figure, ax = plt.subplots(figsize=(8, 4), layout="constrained")
    for i, s in enumerate(sweep):
        widths = [w for w, _ in s["points"]]
        passed = [1.0 if ok else 0.0 for _, ok in s["points"]]
        ax.step(widths, np.asarray(passed) + 0.03 * i, where="mid",
                label=f"{s['family']} ({s['kind']}), {s['method']}")
    for depth in sorted({s["body_limit_m"] for s in sweep}):
        ax.axvline(depth, color="k", ls=":", label=f"body depth {depth:.2f} m")
    ax.set_xlabel("gap width (clear, surface to surface) [m]")
    ax.set_ylabel("passed through (1) / not (0)")
    ax.set_yticks([0, 1])
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return figure
