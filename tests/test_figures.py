"""Figures: expected axes and artists, and the same pixels when redrawn from the export."""

import numpy as np
import pytest
from matplotlib.collections import LineCollection
from matplotlib.patches import Circle, Polygon

from fpm_drake.export import load_run, write_run
from fpm_drake.plotting import (
    comparison_figure,
    decision_figure,
    time_series_figure,
    trajectory_figure,
    write_figures,
)
from fpm_drake.scenario import load_named_scenario
from fpm_drake.simulation import simulate


@pytest.fixture(scope="module")
def short_run():
    return simulate(load_named_scenario("paper_gap_method_2"), mode="kinematic", duration=8.0)


def pixels(figure):
    figure.canvas.draw()
    return np.asarray(figure.canvas.buffer_rgba()).copy()


def test_trajectory_figure_has_obstacles_path_footprints_and_colour_bar(short_run):
    figure = trajectory_figure(short_run, every=1.0)
    ax = figure.axes[0]
    circles = [p for p in ax.patches if isinstance(p, Circle)]
    assert len(circles) == 2 * 4  # four columns and their dashed safety circles
    assert sum(1 for c in circles if c.get_linestyle() == "--") == 4
    footprints = [p for p in ax.patches if isinstance(p, Polygon)]
    assert len(footprints) == 9  # t = 0, 1, …, 8 s: one chassis outline each
    paths = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(paths) == 1 and len(paths[0].get_segments()) == len(short_run.trajectory["t"]) - 1
    assert len(figure.axes) == 2 and figure.axes[1].get_ylabel() == "time [s]"  # colour bar
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["start", "goal"]
    assert ax.get_xlabel() == "x [m]" and ax.get_aspect() == 1.0


def test_comparison_figure_puts_two_runs_side_by_side(short_run):
    circle_run = simulate(load_named_scenario("paper_gap_method_1"), mode="kinematic",
                          duration=4.0, log_pmfs=False)
    figure = comparison_figure(circle_run, short_run)
    left, right = figure.axes[:2]
    assert "circle" in left.get_title() and "capsule" in right.get_title()
    assert left.get_shared_x_axes().joined(left, right)


def test_decision_figure_marks_the_chosen_directions(short_run):
    figure = decision_figure(short_run, t=4.0)
    top, bottom = figure.axes[:2]
    assert [line.get_label() for line in top.get_lines()[:3]] == [
        "μ_g (goal)", "μ_o (obstacles)", "μ_mix = μ_g·μ_o"]
    chosen = top.get_lines()[3]
    k = int(np.argmin(np.abs(short_run.trajectory["t"] - 4.0)))
    assert chosen.get_xdata()[0] == pytest.approx(short_run.trajectory["cmd_phi_out"][k])
    assert bottom.get_lines()[3].get_xdata()[0] == pytest.approx(
        short_run.trajectory["cmd_phi_ori"][k])
    mu_mix = top.get_lines()[2].get_ydata()
    step = int(np.argmin(np.abs(short_run.pmfs["pmf_t"] - 4.0)))
    np.testing.assert_array_equal(mu_mix, short_run.pmfs["translational_mu_mix"][step])
    paper_axis = top.child_axes[0]  # the secondary x axis: the paper's convention
    assert "clockwise" in paper_axis.get_xlabel()
    assert bottom.get_xlim() == pytest.approx((-np.pi, np.pi))


def test_time_series_figure(short_run):
    figure = time_series_figure(short_run)
    labels = [ax.get_ylabel() for ax in figure.axes]
    assert labels == ["speed [m/s]", "ω [rad/s]", "heading [rad]", "clearance [m]",
                      "wheel speed [m/s]"]
    assert len(figure.axes[4].get_lines()) == 4


def test_figures_redraw_identically_from_the_export(short_run, tmp_path):
    write_run(short_run, tmp_path)
    loaded = load_run(tmp_path)
    for make in (lambda r: trajectory_figure(r), lambda r: decision_figure(r, t=3.0),
                 time_series_figure):
        np.testing.assert_array_equal(pixels(make(short_run)), pixels(make(loaded)))
    written = write_figures(loaded, tmp_path)
    assert sorted(p.name for p in written) == ["decision.png", "time_series.png",
                                               "trajectory.png"]
