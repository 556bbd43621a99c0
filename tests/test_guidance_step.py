"""The path guidance's replan policy as a pure function, without Drake: the
first plan and its carrot, a robot held in place is penalised and replanned,
no path leaves the goal as the carrot, the old memory is never changed."""

import math

import numpy as np
import pytest

from fpm_drake.fpm.commands import GuidanceStatus
from fpm_drake.fpm.guidance_step import (
    PENALTY_COST,
    GuidanceConfig,
    GuidanceMemory,
    GuidanceObservation,
    OccupancyGrid,
    guidance_step,
)
from fpm_drake.fpm.parameters import GuidanceParams
from fpm_drake.fpm.planner import CostModel, GridSpec, clearance_map

pytestmark = pytest.mark.fast

PARAMS = GuidanceParams()
CONFIG = GuidanceConfig(PARAMS, CostModel(min_clearance=0.45, preferred_clearance=1.0,
                                          sight_clearance=0.5))
GRID = GridSpec((0.0, -5.0), 0.1, (101, 151))  # 15 m by 10 m


def occupancy(occupied) -> OccupancyGrid:
    return OccupancyGrid(GRID, occupied, clearance_map(occupied, GRID.resolution))


def wall_with_a_door():
    """A wall across x = 7 with a 2 m door at y = 3."""
    occupied = np.zeros(GRID.shape, bool)
    xs = GRID.origin[0] + GRID.resolution * np.arange(GRID.shape[1])
    ys = GRID.origin[1] + GRID.resolution * np.arange(GRID.shape[0])
    wall = np.abs(xs - 7.0) < 0.1
    occupied[:, wall] = (np.abs(ys - 3.0) > 1.0)[:, None]
    return occupied


def step(memory, t, position, goal=(12.0, 0.0, 0.0), occupied=None):
    observation = GuidanceObservation(
        time=t, robot_state=np.array([*position, 0.0, 0.0, 0.0, 0.0]),
        goal=np.asarray(goal, dtype=float),
        occupancy=occupancy(wall_with_a_door() if occupied is None else occupied))
    return guidance_step(CONFIG, memory, observation)


def test_the_first_step_plans_through_the_door_and_puts_the_carrot_on_the_way():
    start = GuidanceMemory()
    memory, output = step(start, 0.0, (1.0, 0.0))
    status = GuidanceStatus(*output.status)
    assert status.has_path == 1.0 and status.replans == 1.0
    assert memory.path is not None and start.path is None  # the old memory is unchanged
    assert 12.0 < status.remaining < 16.0  # by the door, longer than the 11 m straight line
    carrot = output.carrot
    assert math.hypot(carrot[0] - 1.0, carrot[1]) >= PARAMS.lookahead - 1e-9
    assert carrot[1] > 0.0  # toward the door, which is to the left
    assert math.isnan(output.planned_heading)  # no capsule: no heading plan


def test_a_robot_held_in_place_is_penalised_and_replanned():
    memory, _ = step(GuidanceMemory(), 0.0, (1.0, 0.0))
    t, period = 0.0, 0.05
    while t < PARAMS.stuck_time + 2 * period:
        t += period
        memory, output = step(memory, t, (1.0, 0.0))
        if memory.penalties:
            break
    assert memory.penalties and memory.penalties[0][2] == PENALTY_COST
    assert GuidanceStatus(*output.status).replans >= 2
    assert PARAMS.stuck_time < t <= PARAMS.stuck_time + 2 * period


def test_without_a_way_the_carrot_is_the_goal():
    closed = np.zeros(GRID.shape, bool)
    closed[:, 70:72] = True  # a wall across the whole map
    memory, output = step(GuidanceMemory(), 0.0, (1.0, 0.0), occupied=closed)
    assert memory.path is None and GuidanceStatus(*output.status).has_path == 0.0
    np.testing.assert_array_equal(output.carrot, [12.0, 0.0, 0.0])
