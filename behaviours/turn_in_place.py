"""Turn the base in place by a given angle, measured with odometry."""
from __future__ import annotations

import py_trees

from bt_executor.behaviours.base_motion import BaseMotionBehaviour
from bt_executor.mission.parameters import Parameters
from bt_executor.robot.pose_history import wrap_angle

class TurnInPlace(BaseMotionBehaviour):
    """Turns by ``angle`` radians (counter-clockwise positive) at the search speed.

    Succeeds when turned within a few degrees of ``angle``; fails when odometry is
    missing or the turn takes more than twice as long as it should.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        angle: how far to turn, rad.
    """

    def __init__(self, name: str, parameters: Parameters, angle: float) -> None:
        super().__init__(name=name, parameters=parameters)
        self.angle = angle
        self.speed = parameters.mission.search.turn_speed
        self._turned = 0.0
        self._last_yaw: float | None = None
        self._started = 0.0

    def initialise(self) -> None:
        super().initialise()
        self._turned = 0.0
        pose = self.pose_now()
        self._last_yaw = None if pose is None else pose.yaw
        self._started = self.now()

    def update(self) -> py_trees.common.Status:
        pose = self.pose_now()
        if pose is None:
            return self.fail("no odometry to measure the turn")
        if self._last_yaw is not None:
            self._turned += wrap_angle(pose.yaw - self._last_yaw)
        self._last_yaw = pose.yaw
        remaining = self.angle - self._turned
        if abs(remaining) <= self.parameters.mission.motion_control.turn_tolerance:
            self.stop_base()
            return py_trees.common.Status.SUCCESS
        if self.now() - self._started > 2.0 * abs(self.angle) / self.speed + 3.0:
            return self.fail(f"turned only {self._turned:.2f} of {self.angle:.2f} rad")
        self.drive(0.0, self.turn_rate(remaining, self.speed))
        self.feedback_message = f"turned {self._turned:.2f} of {self.angle:.2f} rad"
        return py_trees.common.Status.RUNNING
