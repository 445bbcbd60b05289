"""The oracle bound (issue 18): a positive, finite time no mission can beat, longer
for tubes farther away, driven on paths that keep the body clear of boards and walls."""
from __future__ import annotations

import math

import numpy as np
import pytest

from bt_executor.harness.mission_runner import run_mission
from bt_executor.qtable.planner import PlannedAction, plan
from bt_executor.qtable.training import train_offline
from bt_executor.sim.geometry import point_rectangle_offset
from bt_executor.sim.layout import Board
from bt_executor.sim.oracle import FreeSpace, inflate_polygon, oracle_bound, trapezoid_seconds
from bt_executor.sim.world import SimWorld

BODY = 0.17


@pytest.fixture(scope="session")
def q_matrix() -> np.ndarray:
    return train_offline().q


@pytest.fixture(scope="session")
def steps(q_matrix: np.ndarray) -> list[PlannedAction]:
    return plan(q_matrix)


def _samples(path, spacing: float = 0.005):
    for (ax, ay), (bx, by) in zip(path, path[1:]):
        count = max(1, int(math.hypot(bx - ax, by - ay) / spacing))
        for t in np.linspace(0.0, 1.0, count + 1):
            yield ax + t * (bx - ax), ay + t * (by - ay)


def _clearance(board: Board, x: float, y: float) -> float:
    distance, _ = point_rectangle_offset(x, y, board.footprint_centre, board.along, board.width / 2.0,
                                         board.thickness / 2.0)
    return distance


def test_a_trapezoid_reaches_full_speed_only_on_a_long_enough_run():
    assert trapezoid_seconds(0.0, 0.3, 0.5) == 0.0
    assert trapezoid_seconds(0.1, 0.3, 0.5) == pytest.approx(2.0 * math.sqrt(0.1 / 0.5))
    assert trapezoid_seconds(3.0, 0.3, 0.5) == pytest.approx(3.0 / 0.3 + 0.3 / 0.5)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_bound_is_positive_and_finite_and_made_of_every_planned_step(seed, steps):
    bound = oracle_bound(SimWorld(seed=seed), steps)
    assert 0.0 < bound.seconds < math.inf
    assert sum(bound.phases.values()) == pytest.approx(bound.seconds)
    assert [leg.what for leg in bound.legs if leg.what.startswith("drive")] == [
        text for step in steps for text in (f"drive to the {step.colour} tube",
                                            f"drive the {step.colour} tube to tag {step.tag}")]


def test_the_bound_grows_as_the_tube_lies_farther_from_the_robot_and_its_tag(steps):
    first = steps[:1]
    colour = first[0].colour
    bounds = []
    for x in (0.3, -0.3, -0.9):
        world = SimWorld(seed=0)
        world.set_robot_pose(1.0, 0.0, 0.0)
        others = [name for name in world.tube_states() if name != colour]
        world.set_tube(others[0], -1.1, -1.1)
        world.set_tube(others[1], -1.1, 1.1)
        world.set_tube(colour, x, 0.0)
        bounds.append(oracle_bound(world, first).seconds)
    assert bounds == sorted(bounds) and bounds[0] < bounds[-1] - 2.0


def test_a_path_goes_around_a_board_in_the_way_not_through_it():
    board = Board(tag_id=1, x=0.0, y=0.0, facing=0.0, width=0.3, thickness=0.02, on_wall=False)
    space = FreeSpace(1.5, 1.5, BODY, [inflate_polygon(board.corners(), BODY)])
    start, goal = (-0.8, 0.0), (0.8, 0.0)
    assert space.blocked(np.array([start]), np.array([goal]))[0]
    path = space.shortest_paths(start).path_to(goal)
    assert path[0] == start and path[-1] == goal and len(path) > 2
    assert min(_clearance(board, x, y) for x, y in _samples(path)) >= BODY - 1e-6
    length = sum(math.hypot(bx - ax, by - ay) for (ax, ay), (bx, by) in zip(path, path[1:]))
    # Around the end of the board: not much longer than the taut string past its corners.
    taut = 2.0 * math.hypot(0.8, 0.15 + BODY)
    assert taut - 1e-6 <= length < taut + 0.02


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_the_oracle_drives_keep_the_body_clear_of_boards_and_walls(seed, steps):
    world = SimWorld(seed=seed)
    layout = world.layout
    for leg in oracle_bound(world, steps).legs:
        for x, y in _samples(leg.path):
            assert layout.inside(x, y, BODY - 1e-6), (leg.what, x, y)
            assert min(_clearance(board, x, y) for board in layout.boards) >= BODY - 1e-6, (leg.what, x, y)


@pytest.mark.slow
def test_a_real_mission_takes_no_less_than_the_bound(q_matrix, steps):
    bound = oracle_bound(SimWorld(seed=0), steps)
    report = run_mission(0, q_matrix).report
    assert report.success
    assert bound.seconds <= report.sim_seconds
