"""The randomized world's base: the floor takes the body only 1 - slip of the wheels'
travel, the odometry misjudges distance and turn and drifts in heading by the drawn
amounts, and base commands act the drawn latency late."""
from __future__ import annotations

import math

import pytest

from bt_executor.sim.config import load_randomized_ranges
from bt_executor.sim.world import SimWorld


@pytest.fixture(scope="module")
def ranges():
    return load_randomized_ranges()


def _drive(world: SimWorld, linear: float, angular: float, seconds: float) -> None:
    for _ in range(int(round(seconds / 0.05))):
        world.command_velocity(linear, angular)
        world.step(0.05)


def _clear_ahead(world: SimWorld, reach: float) -> bool:
    x, y, yaw = world.robot_pose()
    things = [(tx, ty) for tx, ty in world.layout.tube_starts.values()]
    things += [corner for piece in (*world.layout.boards, *world.layout.obstacles) for corner in piece.corners()]
    for px, py in things:
        along = (px - x) * math.cos(yaw) + (py - y) * math.sin(yaw)
        if -0.1 < along < reach + 0.3 and abs(-(px - x) * math.sin(yaw) + (py - y) * math.cos(yaw)) < 0.35:
            return False
    return world.layout.inside(x + math.cos(yaw) * (reach + 0.3), y + math.sin(yaw) * (reach + 0.3))


def test_the_body_travels_less_than_the_odometry_says_by_the_drawn_slip_and_scale(sim_config, ranges):
    checked = 0
    for seed in range(20):
        world = SimWorld(sim_config, seed=seed, randomized=ranges)
        if not _clear_ahead(world, 0.5):
            continue
        draw = world.draw
        x0, y0, _ = world.robot_pose()
        _drive(world, 0.2, 0.0, 2.5)
        _drive(world, 0.0, 0.0, 1.0)
        assert world.collisions == 0
        x, y, _ = world.robot_pose()
        travelled = math.hypot(x - x0, y - y0)
        odometry = world.latest_odometry()
        reported = math.hypot(odometry.x, odometry.y)
        assert travelled == pytest.approx(reported * (1.0 - draw.wheel_slip) / (1.0 + draw.odometry_scale_error),
                                          rel=2e-3)
        assert travelled > 0.4
        checked += 1
    assert checked >= 4


def test_a_turn_and_a_standstill_show_the_drawn_turn_error_and_heading_drift(sim_config, ranges):
    world = SimWorld(sim_config, seed=4, randomized=ranges)
    draw = world.draw
    _, _, yaw0 = world.robot_pose()
    _drive(world, 0.0, 0.0, 10.0)
    odometry = world.latest_odometry()
    # Standing still: the true heading stays, the odometry's drifts.
    assert world.robot_pose()[2] == pytest.approx(yaw0, abs=1e-9)
    assert odometry.yaw == pytest.approx(draw.odometry_heading_drift * odometry.stamp, abs=1e-4)
    before_true, before_odometry, started = world.robot_pose()[2], odometry.yaw, odometry.stamp
    _drive(world, 0.0, 1.0, 1.5)
    _drive(world, 0.0, 0.0, 1.0)
    odometry = world.latest_odometry()
    turned = math.remainder(world.robot_pose()[2] - before_true, 2 * math.pi)
    wheels = turned / (1.0 - draw.wheel_slip)
    expected = wheels * (1.0 + draw.odometry_turn_error) + draw.odometry_heading_drift * (odometry.stamp - started)
    assert math.remainder(odometry.yaw - before_odometry, 2 * math.pi) == pytest.approx(expected, abs=2e-3)
    assert turned > 1.0


def test_a_base_command_acts_the_drawn_latency_late(sim_config, ranges):
    worlds = sorted((SimWorld(sim_config, seed=seed, randomized=ranges) for seed in range(12)),
                    key=lambda world: world.draw.command_latency)
    world = worlds[-1]
    latency = world.draw.command_latency
    assert latency > 0.05
    start = world.robot_pose()
    world.command_velocity(0.0, 1.0)
    world.step(latency - 0.02)
    assert world.robot_pose() == start
    world.step(0.06)
    assert world.robot_pose()[2] != start[2]
