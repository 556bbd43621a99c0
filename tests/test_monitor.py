"""The run monitor's progress measure as a pure function: a robot held in
place while the guidance replans and penalises makes no progress and loses
none; moving along a plan is progress."""

import pytest

from fpm_drake.simulation.monitor import ProgressReference, progress_along_plans

pytestmark = pytest.mark.fast


def test_new_plans_neither_restart_nor_move_the_measure():
    reference, measures = ProgressReference(), []
    for k in range(40):
        # Held in place: every fifth check a replan with a penalty, each
        # route 2 m longer than the last (and once no path: the straight
        # line to the goal).
        plan = k // 5
        distance = 5.0 if plan == 3 else 6.0 + 2.0 * plan
        reference, measure = progress_along_plans(reference, distance, (float(plan), plan != 3))
        measures.append(measure)
    assert max(measures) - min(measures) == 0.0
    assert measures[0] == 6.0  # the first plan's distance as it is


def test_moving_along_a_plan_is_progress_and_backing_off_is_not():
    reference, first = progress_along_plans(ProgressReference(), 10.0, (1.0, True))
    reference, shorter = progress_along_plans(reference, 9.0, (1.0, True))
    assert shorter == first - 1.0
    # A new plan 3 m longer where the robot stands: no loss; then 1 m along it.
    reference, replanned = progress_along_plans(reference, 12.0, (2.0, True))
    assert replanned == shorter
    reference, on = progress_along_plans(reference, 11.0, (2.0, True))
    assert on == shorter - 1.0
    # Going back along the same plan is a loss of progress.
    reference, back = progress_along_plans(reference, 11.5, (2.0, True))
    assert back == on + 0.5


def test_the_reference_is_not_changed_in_place():
    start = ProgressReference()
    after, _ = progress_along_plans(start, 4.0, (1.0, True))
    assert start == ProgressReference() and after.plan == (1.0, True)
