"""The run monitor's progress measure as a pure function: a robot held in
place while the guidance replans and penalises makes no progress and loses
none; moving along a plan is progress."""

import math

import numpy as np
import pytest

from fpm_drake.simulation.monitor import (
    HEADING_PROGRESS_WEIGHT,
    ProgressRecord,
    ProgressReference,
    progress_along_plans,
    record_progress,
)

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


def test_a_robot_rocking_in_place_while_the_guidance_replans_makes_no_progress():
    """The door-then-turn case: the robot rocks ±2 cm along its path at the
    control rate and the guidance replans as it backs off. The plan-offset
    measure ratchets down (each replan takes in a back-off), but the robot
    stays where it was: no progress after the first check."""
    reference, record, measures = ProgressReference(), ProgressRecord(), []
    plan, remaining = 0, 6.0
    for k in range(600):  # 30 s at 20 Hz
        t = 0.05 * k
        forward = k % 4 < 2
        x = -0.17 + (0.02 if forward else -0.02)
        remaining_now = remaining - (0.02 if forward else -0.02)
        if k % 4 == 2:  # backing off: a replan, its path a little shorter
            plan += 1
        reference, measure = progress_along_plans(reference, remaining_now, (float(plan), True))
        measures.append(measure)
        record = record_progress(record, t, measure, (x, 0.79, 2.24), 0.1,
                                 HEADING_PROGRESS_WEIGHT)
    assert measures[0] - measures[-1] > 1.0  # the measure alone would call this progress
    assert record.time == 0.0  # but it never moved from its first pose: stuck


def test_moving_along_a_plan_is_recorded_as_progress():
    record = ProgressRecord()
    for k in range(20):
        record = record_progress(record, float(k), 10.0 - 0.15 * k, (0.15 * k, 0.0, 0.0), 0.1,
                                 HEADING_PROGRESS_WEIGHT)
        assert record.time == float(k)
    # Turning toward the goal heading on the spot counts too (with the weight).
    turned = record_progress(record, 20.0, record.best - 0.3, (*record.pose[:2], 0.6), 0.1,
                             HEADING_PROGRESS_WEIGHT)
    assert turned.time == 20.0
    # Not where the heading is not controlled (Method I): the same turn is not a move.
    assert record_progress(record, 20.0, record.best - 0.3, (*record.pose[:2], 0.6), 0.1,
                           None).time == record.time


def test_without_guidance_the_motion_condition_changes_nothing():
    """The measure without guidance (distance to the goal plus the weighted
    heading error) cannot fall by more than the weighted motion, so wherever
    it falls by the step the robot has moved that much: the old rule."""
    rng = np.random.default_rng(3)
    goal = (4.0, -1.0, 0.7)

    def measure(pose):
        return (math.hypot(goal[0] - pose[0], goal[1] - pose[1])
                + HEADING_PROGRESS_WEIGHT * abs(math.remainder(goal[2] - pose[2], 2 * math.pi)))

    for _ in range(2000):
        before = (*rng.uniform(-5, 5, 2), rng.uniform(-7, 7))
        after = tuple(np.add(before, rng.normal(0.0, 0.2, 3)))
        record = ProgressRecord(measure(before), 0.0, before)
        new = record_progress(record, 1.0, measure(after), after, 0.1, HEADING_PROGRESS_WEIGHT)
        assert (new.time == 1.0) == (measure(after) < measure(before) - 0.1)
