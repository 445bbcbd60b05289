"""The one small robot interface the behaviours drive, and the sensor data it delivers.

The ROS node (``bt_executor``) and the in-process simulator both implement
:class:`RobotInterface`; behaviours never know which one they drive.
"""
from bt_executor.robot.interface import RobotInterface
from bt_executor.robot.types import (
    ARM_JOINTS,
    GRIPPER_JOINT,
    CameraFrame,
    JointStates,
    JointTrajectory,
    LaserScan,
    Odometry,
    TrajectoryPoint,
)

__all__ = [
    "ARM_JOINTS",
    "GRIPPER_JOINT",
    "CameraFrame",
    "JointStates",
    "JointTrajectory",
    "LaserScan",
    "Odometry",
    "RobotInterface",
    "TrajectoryPoint",
]
