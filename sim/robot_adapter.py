"""The simulated robot as the behaviour tree sees it: :class:`RobotInterface` over a
:class:`SimWorld`, in-process (no ROS)."""
from __future__ import annotations

from typing import Optional

from bt_executor.robot.types import CameraFrame, Hazards, JointStates, JointTrajectory, LaserScan, Odometry
from bt_executor.sim.gripper import GripperGoal
from bt_executor.sim.world import SimWorld


class SimRobot:
    """Reads the world's latest sensor records and sends commands into it.

    Args:
        world: the simulated world; the caller advances it with ``world.step``.
    """

    def __init__(self, world: SimWorld):
        self.world = world
        self.announced: list[tuple[str, int]] = []
        self.gripper_goal: GripperGoal | None = None

    def latest_camera(self) -> Optional[CameraFrame]:
        return self.world.latest_camera()

    def latest_scan(self) -> Optional[LaserScan]:
        return self.world.latest_scan()

    def latest_odometry(self) -> Optional[Odometry]:
        return self.world.latest_odometry()

    def latest_joint_states(self) -> Optional[JointStates]:
        return self.world.latest_joint_states()

    def latest_hazards(self) -> Optional[Hazards]:
        return self.world.latest_hazards()

    def send_velocity(self, linear: float, angular: float) -> None:
        self.world.command_velocity(linear, angular)

    def send_arm_trajectory(self, trajectory: JointTrajectory) -> None:
        self.world.command_arm(trajectory)

    def send_gripper(self, position: float, max_effort: float) -> None:
        self.gripper_goal = self.world.command_gripper(position, max_effort)

    def announce_action(self, robot_object: str, tag_id: int) -> None:
        self.announced.append((robot_object, int(tag_id)))
