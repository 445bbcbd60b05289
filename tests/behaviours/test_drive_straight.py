"""DriveStraight: drives the distance asked by odometry, backwards too, and stops short
of obstacles in the direction of travel."""
import math

import pytest

from bt_executor.behaviours.drive_straight import DriveStraight
from tick_harness import Harness, Status


def test_backs_up_the_distance_then_succeeds_stopped(parameters):
    harness = Harness(DriveStraight(name="Back up", parameters=parameters, distance=-0.25, speed=0.15,
                                    clearance=0.35), parameters)

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    assert harness.robot.pose.x == pytest.approx(-0.25, abs=0.015)
    assert max(v[1] for v in harness.robot.velocity_commands) <= 0.0
    assert harness.robot.last_velocity() == (0.0, 0.0)


def test_refuses_to_back_into_an_obstacle(parameters):
    harness = Harness(DriveStraight(name="Back up", parameters=parameters, distance=-0.25, speed=0.15,
                                    clearance=0.35), parameters)
    harness.robot.range_overrides[math.pi] = 0.30

    assert harness.tick() == Status.FAILURE
    assert harness.last_failure == "Back up: blocked 0.30 m behind after 0.00 of 0.25 m"
    assert harness.robot.last_velocity() == (0.0, 0.0)
