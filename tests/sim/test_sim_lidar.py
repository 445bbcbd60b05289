"""The lidar scans in the TurtleBot 4 convention and measures walls, boards and tubes."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bt_executor.sim.world import SimWorld


def _fresh_scan(world: SimWorld):
    world.step(1.0 / world.config.lidar.rate_hz + 0.02)
    return world.latest_scan()


def test_scan_follows_the_turtlebot4_convention(sim_config):
    world = SimWorld(sim_config, seed=0)
    scan = _fresh_scan(world)
    lidar = sim_config.lidar
    assert len(scan.ranges) == lidar.beams
    assert scan.angle_min == pytest.approx(-3.124, abs=1e-3)
    assert scan.angle_min + (len(scan.ranges) - 1) * scan.angle_increment == pytest.approx(math.pi, abs=1e-3)
    assert (scan.range_min, scan.range_max) == (0.15, 12.0)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_straight_ahead_reads_the_distance_to_the_wall(sim_config, tools, seed):
    world = SimWorld(sim_config, seed=seed)
    half = world.layout.half_x
    measured = 0
    for x, y in ((0.0, 0.0), (0.6, -0.3), (-0.8, 0.4)):
        for yaw, wall_distance in ((0.0, half - x), (math.pi, half + x)):
            world.set_robot_pose(x, y, yaw)
            tools.park_tubes_behind(world)
            if any(_board_blocks(board, x, y, yaw) for board in world.layout.boards):
                continue
            assert tools.range_at(_fresh_scan(world), 0.0) == pytest.approx(wall_distance, abs=0.02)
            measured += 1
    assert measured >= 3


def _board_blocks(board, x: float, y: float, yaw: float) -> bool:
    """True if a board's outline crosses the ray from (x, y) along yaw."""
    far = (x + math.cos(yaw) * 5.0, y + math.sin(yaw) * 5.0)

    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    corners = board.corners()
    for i in range(4):
        a, b = corners[i], corners[(i + 1) % 4]
        if orient((x, y), far, a) * orient((x, y), far, b) < 0 and orient(a, b, (x, y)) * orient(a, b, far) < 0:
            return True
    return False


@pytest.mark.parametrize("distance", [0.3165 + 0.0225, 0.5, 0.9, 1.3])
def test_straight_ahead_reads_the_distance_to_a_tube_surface(sim_config, tools, distance):
    world = SimWorld(sim_config, seed=4)
    world.set_robot_pose(-0.7, 0.1, 0.0)
    tools.park_tubes_behind(world, keep=("green",))
    world.set_tube("green", *tools.ahead(world, distance))
    expected = distance - world.config.tubes.radius
    assert tools.range_at(_fresh_scan(world), 0.0) == pytest.approx(expected, abs=0.02)


def test_left_and_back_are_at_zero_and_plus_half_pi(exact_config, tools):
    world = SimWorld(exact_config, seed=0)
    world.set_robot_pose(0.3, -0.2, math.pi / 2)
    world.set_tube("pink", -0.9, -0.2)
    world.set_tube("green", 0.3, -1.0)
    world.set_tube("blue", 1.1, 1.1)
    scan = _fresh_scan(world)
    index_left = int(round((0.0 - scan.angle_min) / scan.angle_increment))
    index_back = int(round((math.pi / 2 - scan.angle_min) / scan.angle_increment))
    assert scan.ranges[index_left] == pytest.approx(1.2 - world.config.tubes.radius, abs=0.01)
    assert scan.ranges[index_back] == pytest.approx(0.8 - world.config.tubes.radius, abs=0.01)


def test_a_board_face_is_measured_and_a_fallen_tube_is_not_seen(exact_config, tools):
    world = SimWorld(exact_config, seed=3)
    board = world.layout.boards[0]
    nx, ny = board.normal
    world.set_robot_pose(board.x + nx * 0.46, board.y + ny * 0.46, board.facing + math.pi)
    tools.park_tubes_behind(world, keep=("blue",))
    world.set_tube("blue", *tools.ahead(world, 0.3), standing=False)
    assert tools.range_at(_fresh_scan(world), 0.0) == pytest.approx(0.46, abs=0.005)


def test_nothing_beyond_range_max_reads_inf(exact_config, tools):
    short = dataclasses.replace(exact_config, lidar=dataclasses.replace(exact_config.lidar, range_max=1.0))
    world = SimWorld(short, seed=0)
    world.set_robot_pose(0.0, 0.0, 0.0)
    tools.park_tubes_behind(world)
    ranges = _fresh_scan(world).ranges
    assert np.isinf(ranges).sum() > len(ranges) / 2
    assert np.all(ranges[np.isfinite(ranges)] <= 1.0)


def test_scans_come_at_five_to_ten_hertz(sim_config):
    world = SimWorld(sim_config, seed=0)
    stamps = set()
    for _ in range(400):
        world.step(0.01)
        stamps.add(world.latest_scan().stamp if world.latest_scan() else None)
    stamps.discard(None)
    assert 5 * 4 <= len(stamps) <= 10 * 4 + 1
