"""What every base controller shares: a lidar range corrected for the travel since its
scan, and proportional speeds bounded by the minimum and the top speed."""
import math

import pytest

from bt_executor.mission.base_control import BaseObservation, drive_speed, turn_rate
from bt_executor.motion.loop_latency import LoopLatency
from bt_executor.robot.pose_history import OdometryHistory, Pose2D
from bt_executor.robot.types import Odometry
from scripted_robot import FakeClock, ScriptedRobot


def _latency(parameters, value=0.0):
    control = parameters.mission.motion_control
    return LoopLatency(memory_s=control.latency_memory_s, max_gain_latency=control.max_gain_latency, value=value)


def test_a_range_is_shortened_by_the_distance_driven_since_its_scan(parameters):
    robot = ScriptedRobot(FakeClock(), parameters)  # walls 2 m all round
    history = OdometryHistory(5.0)
    history.add(Odometry(1.0, 0.0, 0.0, 0.0, 0.2, 0.0))
    history.add(Odometry(1.5, 0.1, 0.0, 0.0, 0.2, 0.0))
    robot.stamps["scan"] = 1.0
    seen = BaseObservation(now=1.5, pose=Pose2D(0.1, 0.0, 0.0), history=history, scan=robot.latest_scan(),
                           last_linear=0.2, at_rest=False, scan_front_angle=parameters.geometry.scan_front_angle)

    assert seen.range_towards(0.0, 0.0) == pytest.approx(1.9)
    assert seen.range_towards(math.pi, 0.0) == pytest.approx(2.1)


def test_without_a_scan_every_range_is_open(parameters):
    history = OdometryHistory(5.0)
    history.add(Odometry(1.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    seen = BaseObservation(now=1.0, pose=Pose2D(0.0, 0.0, 0.0), history=history, scan=None, last_linear=0.0,
                           at_rest=True, scan_front_angle=parameters.geometry.scan_front_angle)

    assert seen.range_towards(0.0, 0.1) == math.inf


def test_speeds_are_proportional_between_the_minimum_and_the_top_speed(parameters):
    control = parameters.mission.motion_control
    quiet = _latency(parameters)

    assert turn_rate(0.001, 1.0, control, quiet) == pytest.approx(control.min_turn_speed)
    assert turn_rate(-3.0, 0.5, control, quiet) == pytest.approx(-0.5)
    assert drive_speed(0.2, 1.0, control, quiet) == pytest.approx(max(control.min_drive_speed,
                                                                       control.distance_gain * 0.2))


def test_a_slow_loop_lowers_the_gain(parameters):
    control = parameters.mission.motion_control
    slow = _latency(parameters, value=0.5)

    assert abs(turn_rate(0.3, 5.0, control, slow)) < abs(turn_rate(0.3, 5.0, control, _latency(parameters)))
