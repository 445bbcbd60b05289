"""MoveToVantagePoint: turns to the most open direction not leading back to an earlier
vantage point, drives there, and fails when boxed in."""
import math

import pytest

from bt_executor.behaviours.vantage_point import MoveToVantagePoint
from scripted_robot import SceneTube
from tick_harness import Harness, Status


def test_drives_the_vantage_distance_towards_open_space(parameters):
    harness = Harness(MoveToVantagePoint(name="Vantage", parameters=parameters), parameters)
    harness.robot.scene.wall_range = 0.45
    for bearing in (-math.pi / 2 - 0.4, -math.pi / 2, -math.pi / 2 + 0.4):  # an opening the body fits through
        harness.robot.range_overrides[bearing] = 3.0

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    assert harness.robot.pose.y == pytest.approx(-parameters.mission.search.vantage_distance, abs=0.03)
    assert abs(harness.robot.pose.x) < 0.05


def test_the_next_vantage_point_is_not_the_last_one(parameters):
    behaviour = MoveToVantagePoint(name="Vantage", parameters=parameters)
    harness = Harness(behaviour, parameters)
    harness.tick_until(lambda: False)
    first = (harness.robot.pose.x, harness.robot.pose.y)
    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    assert math.hypot(harness.robot.pose.x, harness.robot.pose.y) > 0.3
    assert math.hypot(harness.robot.pose.x - first[0], harness.robot.pose.y - first[1]) > 0.3


def test_fails_when_boxed_in(parameters):
    harness = Harness(MoveToVantagePoint(name="Vantage", parameters=parameters), parameters)
    harness.robot.scene.wall_range = 0.4

    assert harness.tick() == Status.FAILURE
    assert harness.last_failure == "Vantage: no open direction to move to"


def test_a_tube_beside_the_most_open_line_is_not_driven_into(parameters):
    # 25 degrees off the first candidate direction, outside its cone but inside the body's width.
    tube = SceneTube("green", 0.34 * math.cos(math.radians(25)), 0.34 * math.sin(math.radians(25)))
    harness = Harness(MoveToVantagePoint(name="Vantage", parameters=parameters), parameters)
    harness.robot.scene.tubes.append(tube)
    nearest = []

    harness.tick_until(lambda: nearest.append(math.hypot(tube.x - harness.robot.pose.x,
                                                         tube.y - harness.robot.pose.y)) and False)

    assert harness.subject.status == Status.SUCCESS
    assert min(nearest) > parameters.mission.avoidance.corridor_half_width
