"""Where the robot was a moment ago: odometry kept for a few seconds.

Camera frames and scans arrive late; a bearing measured in a frame taken 0.2 s ago
is corrected by the turn the robot made since, and a lidar range by the distance it
drove since, so servoing on lagging sensors does not overshoot.
"""
from __future__ import annotations

import bisect
import math
from collections import deque
from dataclasses import dataclass

from bt_executor.robot.types import Odometry


def wrap_angle(angle: float) -> float:
    """Returns ``angle`` wrapped into [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class Pose2D:
    """A planar pose in the odometry frame."""

    x: float
    y: float
    yaw: float

    def to_odometry(self, point: tuple[float, float]) -> tuple[float, float]:
        """Returns a point given in the robot frame at this pose in the odometry frame."""
        cos_yaw, sin_yaw = math.cos(self.yaw), math.sin(self.yaw)
        return self.x + cos_yaw * point[0] - sin_yaw * point[1], self.y + sin_yaw * point[0] + cos_yaw * point[1]

    def to_robot(self, point: tuple[float, float]) -> tuple[float, float]:
        """Returns an odometry-frame point in the robot frame at this pose."""
        dx, dy = point[0] - self.x, point[1] - self.y
        cos_yaw, sin_yaw = math.cos(self.yaw), math.sin(self.yaw)
        return cos_yaw * dx + sin_yaw * dy, -sin_yaw * dx + cos_yaw * dy


class OdometryHistory:
    """The odometry of the last ``span_s`` seconds, oldest first.

    Args:
        span_s: how many seconds of odometry to keep.
    """

    def __init__(self, span_s: float) -> None:
        self.span_s = span_s
        self._records: deque[Odometry] = deque()

    def add(self, odometry: Odometry) -> None:
        """Appends a record newer than the last one (older or repeated ones are ignored)."""
        if self._records and odometry.stamp <= self._records[-1].stamp:
            return
        self._records.append(odometry)
        while self._records and self._records[0].stamp < odometry.stamp - self.span_s:
            self._records.popleft()

    def latest(self) -> Odometry | None:
        """The newest record, or ``None`` before the first."""
        return self._records[-1] if self._records else None

    def pose_at(self, stamp: float) -> Pose2D | None:
        """Returns the pose at ``stamp``, interpolated between records.

        Returns:
            The pose; the oldest (newest) kept pose for a stamp before (after) the
            kept span; ``None`` with no odometry at all.
        """
        if not self._records:
            return None
        stamps = [record.stamp for record in self._records]
        index = bisect.bisect_left(stamps, stamp)
        if index == 0:
            return _pose(self._records[0])
        if index == len(stamps):
            return _pose(self._records[-1])
        before, after = self._records[index - 1], self._records[index]
        fraction = (stamp - before.stamp) / (after.stamp - before.stamp)
        return Pose2D(
            x=before.x + fraction * (after.x - before.x),
            y=before.y + fraction * (after.y - before.y),
            yaw=wrap_angle(before.yaw + fraction * wrap_angle(after.yaw - before.yaw)),
        )


def _pose(odometry: Odometry) -> Pose2D:
    return Pose2D(odometry.x, odometry.y, odometry.yaw)


def pose_of(odometry: Odometry) -> Pose2D:
    """Returns the pose part of an odometry record."""
    return _pose(odometry)


def forward_travel(since: Pose2D, now: Pose2D) -> float:
    """Returns how far the robot moved along its heading at ``since`` (negative: backwards)."""
    return (now.x - since.x) * math.cos(since.yaw) + (now.y - since.y) * math.sin(since.yaw)
