"""The robot interface behaviours send commands through and read sensors from."""
from __future__ import annotations

from typing import Optional, Protocol

from bt_executor.robot.types import CameraFrame, Hazards, JointStates, JointTrajectory, LaserScan, Odometry


class RobotInterface(Protocol):
    """What the tree needs of a robot: the latest sensor data and four commands.

    The ``latest_*`` calls return the newest record received, or ``None`` before the
    first one; they never block. Commands are fire-and-forget: their effect shows up
    in later sensor data (odometry, joint states, camera), as on the real robot.
    """

    def latest_camera(self) -> Optional[CameraFrame]:
        """Newest decoded camera frame."""

    def latest_scan(self) -> Optional[LaserScan]:
        """Newest lidar scan."""

    def latest_odometry(self) -> Optional[Odometry]:
        """Newest odometry."""

    def latest_joint_states(self) -> Optional[JointStates]:
        """Newest arm and gripper joint states."""

    def latest_hazards(self) -> Optional[Hazards]:
        """Newest hazard vector of the base (bump, cliff, backup limit, ...)."""

    def send_velocity(self, linear: float, angular: float) -> None:
        """Command the base (m/s forward, rad/s counter-clockwise). The base stops by
        itself when commands stop arriving, so callers repeat this every tick."""

    def send_arm_trajectory(self, trajectory: JointTrajectory) -> None:
        """Replace the arm's current trajectory (one point at the current position holds it)."""

    def send_gripper(self, position: float, max_effort: float) -> None:
        """Send a gripper goal: opening in metres of ``gripper_left_joint``."""

    def announce_action(self, robot_object: str, tag_id: int) -> None:
        """Report that the action 'robot_object to tag_id' starts (``RobotMoveObjectToTag``)."""
