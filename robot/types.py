"""Plain sensor and command records exchanged with a robot (no rclpy).

Sensor messages are converted into these once, at the edge (the ROS node or the
simulator adapter); everything behind the edge works on numpy arrays and floats.
Times are seconds on the robot's clock (sim time in the simulator).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

ARM_JOINTS: tuple[str, ...] = ("joint1", "joint2", "joint3", "joint4")
GRIPPER_JOINT = "gripper_left_joint"
# The Create 3's wheel joints in its URDF's order (create3_sim's irobot_create_description:
# wheel_with_wheeldrop.urdf.xacro names the drop joint, then the wheel, per side), which
# the TurtleBot 4's joint_state_publisher puts on <ns>/joint_states; never the arm's.
WHEEL_JOINTS: tuple[str, ...] = ("wheel_drop_left_joint", "left_wheel_joint",
                                 "wheel_drop_right_joint", "right_wheel_joint")


@dataclass(frozen=True)
class CameraFrame:
    """A decoded colour image with the intrinsics it was taken with.

    Args:
        stamp: acquisition time, seconds.
        image: HxWx3 BGR uint8 image.
        camera_matrix: 3x3 intrinsic matrix K (as in ``CameraInfo.k``).
        distortion: the lens's distortion coefficients in OpenCV's order (``CameraInfo.d``
            of a ``plumb_bob`` or ``rational_polynomial`` model); empty for none.
    """

    stamp: float
    image: np.ndarray
    camera_matrix: np.ndarray
    distortion: tuple[float, ...] = ()


@dataclass(frozen=True)
class LaserScan:
    """A 2-D lidar scan in the ``sensor_msgs/LaserScan`` convention (scan frame, CCW)."""

    stamp: float
    angle_min: float
    angle_increment: float
    range_min: float
    range_max: float
    ranges: np.ndarray


@dataclass(frozen=True)
class Odometry:
    """Planar pose in the odometry frame and body-frame velocities."""

    stamp: float
    x: float
    y: float
    yaw: float
    linear: float
    angular: float


@dataclass(frozen=True)
class JointStates:
    """Joint positions (rad, or m for the gripper) and velocities by joint name."""

    stamp: float
    positions: dict[str, float]
    velocities: dict[str, float] = field(default_factory=dict)


# The Create 3's hazard kinds, indexed by ``irobot_create_msgs/HazardDetection.type``.
HAZARD_KINDS: tuple[str, ...] = ("backup_limit", "bump", "cliff", "stall", "wheel_drop", "object_proximity")


@dataclass(frozen=True)
class Hazard:
    """One hazard the base reports (a ``HazardDetection``).

    Args:
        kind: one of ``HAZARD_KINDS``.
        frame_id: the sensor that detected it (``bump_front_center``, ``base_link``, ...).
    """

    kind: str
    frame_id: str


@dataclass(frozen=True)
class Hazards:
    """Every hazard the base detects at ``stamp`` (a ``HazardDetectionVector``); the
    Create 3 publishes it periodically, and an empty one means no hazard."""

    stamp: float
    detections: tuple[Hazard, ...] = ()

    def has(self, kind: str) -> bool:
        """Whether a hazard of ``kind`` is among the detections."""
        return any(hazard.kind == kind for hazard in self.detections)


@dataclass(frozen=True)
class TrajectoryPoint:
    """One ``trajectory_msgs/JointTrajectoryPoint``: time from start in seconds."""

    time_from_start: float
    positions: tuple[float, ...]
    velocities: tuple[float, ...]
    accelerations: tuple[float, ...]


@dataclass(frozen=True)
class JointTrajectory:
    """A joint trajectory. ros2_controllers' JointTrajectoryController rejects one
    without points: to stop, send one point at the current position."""

    joint_names: tuple[str, ...]
    points: tuple[TrajectoryPoint, ...]
