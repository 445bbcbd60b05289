"""Drive the base straight ahead or back by a given distance, measured with odometry,
stopping short of anything in the way and of the Create 3's backup limit."""
from __future__ import annotations

import math

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.base_motion import BaseMotionBehaviour
from bt_executor.mission.hazards import BackupLimitWatch
from bt_executor.mission.parameters import Parameters
from bt_executor.robot.pose_history import Pose2D, forward_travel

class DriveStraight(BaseMotionBehaviour):
    """Drives ``distance`` metres (negative: backwards) at ``speed``.

    Stops when the lidar reads less than ``clearance`` in the direction of travel, or
    when backing up, the base reports its backup limit and has not moved back for
    ``backup_blocked_s`` (with safety on the Create 3 refuses to reverse further until
    it has driven forward): success when at least half the distance was covered by
    then, else failure. A reverse is cut to the safety's ``max_reverse``, so a nominal
    one stays within the limit.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        distance: metres to drive, negative to back up (at most ``max_reverse``).
        speed: m/s (magnitude).
        clearance: the free range needed in the direction of travel, m.
    """

    def __init__(self, name: str, parameters: Parameters, distance: float, speed: float,
                 clearance: float) -> None:
        super().__init__(name=name, parameters=parameters, reads=(keys.HAZARDS,))
        self.distance = max(distance, -parameters.mission.safety.max_reverse)
        self.speed = speed
        self.clearance = clearance
        self._start: Pose2D | None = None
        self._started = 0.0
        self._backup_limit = BackupLimitWatch(parameters.mission.safety.backup_blocked_s)

    def initialise(self) -> None:
        super().initialise()
        self._start = self.pose_now()
        self._started = self.now()
        self._backup_limit.reset()

    def update(self) -> py_trees.common.Status:
        pose = self.pose_now()
        if pose is None:
            return self.fail("no odometry to measure the drive")
        if self._start is None:
            self._start = pose
        travelled = forward_travel(self._start, pose)
        remaining = self.distance - travelled
        if remaining * math.copysign(1.0, self.distance) <= self.parameters.mission.motion_control.drive_tolerance:
            self.stop_base()
            return py_trees.common.Status.SUCCESS
        if self.distance < 0.0 and self._held_back_by_backup_limit():
            self.stop_base()
            done = f"after {abs(travelled):.2f} of {abs(self.distance):.2f} m"
            if abs(travelled) >= 0.5 * abs(self.distance):
                self.feedback_message = f"stopped at the base's backup limit {done}"
                return py_trees.common.Status.SUCCESS
            return self.fail(f"the base's backup limit refuses to reverse {done}: it backs up only "
                             "after driving forward (Create 3 safety_override 'none')")
        ahead = self.range_towards(0.0 if self.distance > 0 else math.pi,
                                   self.parameters.mission.safety.obstacle_window)
        if ahead < self.clearance:
            self.stop_base()
            if abs(travelled) >= 0.5 * abs(self.distance):
                self.feedback_message = f"stopped {ahead:.2f} m short of an obstacle"
                return py_trees.common.Status.SUCCESS
            way = "ahead" if self.distance > 0 else "behind"
            return self.fail(f"blocked {ahead:.2f} m {way} after {abs(travelled):.2f} of {abs(self.distance):.2f} m")
        if self.now() - self._started > 2.0 * abs(self.distance) / self.speed + 3.0:
            return self.fail(f"drove only {abs(travelled):.2f} of {abs(self.distance):.2f} m")
        self.drive(self.drive_speed(remaining, self.speed), 0.0)
        self.feedback_message = f"{abs(travelled):.2f} of {abs(self.distance):.2f} m"
        return py_trees.common.Status.RUNNING

    def _held_back_by_backup_limit(self) -> bool:
        odometry = self.odometry_history().latest() if self.odometry_history() else None
        unfollowed = odometry is not None and odometry.linear >= -self.parameters.mission.safety.moving_speed
        return self._backup_limit.held_back(self.now(), self.backup_limit_reported(), unfollowed)
