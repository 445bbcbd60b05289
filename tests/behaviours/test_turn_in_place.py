"""TurnInPlace: turns by the angle asked, measured with odometry, and stops."""
import math

import pytest

from bt_executor.behaviours.turn_in_place import TurnInPlace
from tick_harness import Harness, Status


@pytest.mark.parametrize("angle", [1.57, -1.0])
def test_turns_by_the_angle_then_succeeds_stopped(parameters, angle):
    harness = Harness(TurnInPlace(name="Turn", parameters=parameters, angle=angle), parameters)

    assert harness.tick() == Status.RUNNING
    assert math.copysign(1.0, harness.robot.last_velocity()[1]) == math.copysign(1.0, angle)
    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    assert harness.robot.pose.yaw == pytest.approx(angle, abs=0.06)
    assert harness.robot.last_velocity() == (0.0, 0.0)


def test_fails_with_the_reason_when_the_base_does_not_turn(parameters):
    harness = Harness(TurnInPlace(name="Turn", parameters=parameters, angle=1.0), parameters)
    harness.robot.send_velocity = lambda linear, angular: None

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.FAILURE
    assert harness.last_failure == "Turn: turned only 0.00 of 1.00 rad"
