"""DriveStraight: drives the distance asked by odometry, backwards too (never more than
the safety's max_reverse in one go), stops short of obstacles in the direction of
travel, and ends a reverse the base's backup limit blocks instead of stalling."""
import math

import pytest

from bt_executor.behaviours.drive_straight import DriveStraight
from bt_executor.robot.types import Hazard
from tick_harness import Harness, Status


def test_backs_up_the_distance_then_succeeds_stopped(parameters):
    harness = Harness(DriveStraight(name="Back up", parameters=parameters, distance=-0.08, speed=0.15,
                                    clearance=0.35), parameters)

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    assert harness.robot.pose.x == pytest.approx(-0.08, abs=0.015)
    assert max(v[1] for v in harness.robot.velocity_commands) <= 0.0
    assert harness.robot.last_velocity() == (0.0, 0.0)


def test_refuses_to_back_into_an_obstacle(parameters):
    harness = Harness(DriveStraight(name="Back up", parameters=parameters, distance=-0.08, speed=0.15,
                                    clearance=0.35), parameters)
    harness.robot.range_overrides[math.pi] = 0.30

    assert harness.tick() == Status.FAILURE
    assert harness.last_failure == "Back up: blocked 0.30 m behind after 0.00 of 0.08 m"
    assert harness.robot.last_velocity() == (0.0, 0.0)


def test_a_long_reverse_is_cut_to_max_reverse(parameters):
    limit = parameters.mission.safety.max_reverse
    harness = Harness(DriveStraight(name="Back up", parameters=parameters, distance=-(limit + 0.2), speed=0.15,
                                    clearance=0.35), parameters)

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    assert harness.robot.pose.x == pytest.approx(-limit, abs=0.015)


def test_a_reverse_the_backup_limit_blocks_from_the_start_fails_after_the_blocked_time(parameters):
    harness = Harness(DriveStraight(name="Back up", parameters=parameters, distance=-0.10, speed=0.15,
                                    clearance=0.35), parameters)
    harness.robot.backup_room = 0.0

    ticks = harness.tick_until(lambda: harness.subject.status != Status.RUNNING)

    assert harness.subject.status == Status.FAILURE
    blocked_s = parameters.mission.safety.backup_blocked_s
    assert blocked_s <= ticks * 0.05 <= blocked_s + 0.15  # a tick or two, not the 4.3 s timeout
    assert harness.last_failure.startswith("Back up: the base's backup limit refuses to reverse after 0.00 of "
                                           "0.10 m: it backs up only after driving forward")
    assert harness.robot.last_velocity() == (0.0, 0.0)


def test_a_reverse_stopped_by_the_backup_limit_past_half_way_succeeds(parameters):
    harness = Harness(DriveStraight(name="Back up", parameters=parameters, distance=-0.10, speed=0.15,
                                    clearance=0.35), parameters)
    harness.robot.backup_room = 0.07

    ticks = harness.tick_until(lambda: harness.subject.status != Status.RUNNING)

    assert harness.subject.status == Status.SUCCESS
    assert harness.subject.feedback_message.startswith("stopped at the base's backup limit after 0.0")
    assert -harness.robot.pose.x == pytest.approx(0.07, abs=0.005)
    assert ticks < 40  # long before the 4.3 s timeout
    assert harness.robot.last_velocity() == (0.0, 0.0)


def test_a_reverse_still_moving_in_the_backup_limits_warning_goes_on(parameters):
    harness = Harness(DriveStraight(name="Back up", parameters=parameters, distance=-0.10, speed=0.15,
                                    clearance=0.35), parameters)
    harness.robot.hazards.append(Hazard("backup_limit", "base_link"))  # the Create 3's warning, room left

    harness.tick_until(lambda: harness.subject.status != Status.RUNNING)

    assert harness.subject.status == Status.SUCCESS
    assert harness.robot.pose.x == pytest.approx(-0.10, abs=0.015)


def test_driving_forward_is_not_stopped_by_a_backup_limit_hazard(parameters):
    harness = Harness(DriveStraight(name="Forward", parameters=parameters, distance=0.10, speed=0.15,
                                    clearance=0.35), parameters)
    harness.robot.backup_room = 0.0

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    assert harness.robot.pose.x == pytest.approx(0.10, abs=0.015)
