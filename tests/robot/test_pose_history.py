"""OdometryHistory: where the robot was when a frame or scan was taken."""
import math

import pytest

from bt_executor.robot.pose_history import OdometryHistory, Pose2D, forward_travel, wrap_angle
from bt_executor.robot.types import Odometry


def test_poses_are_interpolated_between_records_and_clamped_outside():
    history = OdometryHistory(span_s=10.0)
    history.add(Odometry(1.0, 0.0, 0.0, 3.0, 0.1, 0.0))
    history.add(Odometry(2.0, 1.0, 2.0, -3.0, 0.1, 0.0))

    middle = history.pose_at(1.5)
    assert (middle.x, middle.y) == pytest.approx((0.5, 1.0))
    # Yaw interpolates the short way round, through pi.
    assert abs(wrap_angle(middle.yaw - math.pi)) < 1e-9
    assert history.pose_at(0.0) == Pose2D(0.0, 0.0, 3.0)
    assert history.pose_at(5.0) == Pose2D(1.0, 2.0, -3.0)


def test_old_records_are_dropped_and_repeats_ignored():
    history = OdometryHistory(span_s=1.0)
    for stamp in (0.0, 0.5, 0.5, 1.0, 2.0):
        history.add(Odometry(stamp, stamp, 0.0, 0.0, 0.0, 0.0))

    assert history.pose_at(0.0).x == 1.0
    assert history.latest().stamp == 2.0


def test_forward_travel_is_measured_along_the_earlier_heading():
    assert forward_travel(Pose2D(0.0, 0.0, math.pi / 2), Pose2D(0.3, -0.2, 0.0)) == pytest.approx(-0.2)
