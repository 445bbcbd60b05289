"""The simulator side of the ROS edge (``world_sim``): the world's sensor records become
TurtleBot 4 messages, and incoming command messages become plain records.

(The executor side, messages to records, lives in ``message_records``.) A malformed
command raises ``ValueError`` naming the topic, so the node logs it and carries on.
"""
from __future__ import annotations

import math

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Twist, TwistStamped
from irobot_create_msgs.msg import HazardDetection, HazardDetectionVector
from nav_msgs.msg import Odometry as OdometryMsg
from q_learning_interfaces.msg import QLearningReward
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, CompressedImage, Image, JointState
from sensor_msgs.msg import LaserScan as LaserScanMsg
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg

from bt_executor.robot.types import (
    HAZARD_KINDS, Hazards, JointStates, JointTrajectory, LaserScan, Odometry, TrajectoryPoint,
)


def sim_time_msg(seconds: float) -> Time:
    """Returns sim seconds as a ``builtin_interfaces/Time``."""
    nanoseconds = int(round(seconds * 1e9))
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def clock_msg(seconds: float) -> Clock:
    """Returns the ``/clock`` message for a sim time."""
    return Clock(clock=sim_time_msg(seconds))


def compressed_image_msg(stamp: float, jpeg: bytes, frame_id: str) -> CompressedImage:
    """Wraps a JPEG frame as ``sensor_msgs/CompressedImage`` (format ``jpeg``)."""
    msg = CompressedImage()
    msg.header.stamp = sim_time_msg(stamp)
    msg.header.frame_id = frame_id
    msg.format = "jpeg"
    msg.data = jpeg
    return msg


def image_msg(stamp: float, image: np.ndarray, frame_id: str) -> Image:
    """Wraps a BGR frame as a raw ``sensor_msgs/Image`` (``bgr8``, as the OAK-D preview)."""
    msg = Image()
    msg.header.stamp = sim_time_msg(stamp)
    msg.header.frame_id = frame_id
    msg.height, msg.width = int(image.shape[0]), int(image.shape[1])
    msg.encoding = "bgr8"
    msg.step = msg.width * 3
    msg.data = np.ascontiguousarray(image, dtype=np.uint8).tobytes()
    return msg


def camera_info_msg(stamp: float, camera_matrix: np.ndarray, width: int, height: int, frame_id: str,
                    distortion: tuple[float, ...] = ()) -> CameraInfo:
    """Returns the ``CameraInfo`` of a ``plumb_bob`` camera with intrinsics K and the
    lens's ``distortion`` (k1, k2, p1, p2, k3; none when empty)."""
    k = np.asarray(camera_matrix, dtype=float).reshape(3, 3)
    msg = CameraInfo()
    msg.header.stamp = sim_time_msg(stamp)
    msg.header.frame_id = frame_id
    msg.width, msg.height = int(width), int(height)
    msg.distortion_model = "plumb_bob"
    msg.d = [float(value) for value in distortion] or [0.0] * 5
    msg.k = [float(v) for v in k.ravel()]
    msg.r = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    msg.p = [k[0, 0], 0.0, k[0, 2], 0.0, 0.0, k[1, 1], k[1, 2], 0.0, 0.0, 0.0, 1.0, 0.0]
    return msg


def laser_scan_msg(scan: LaserScan, frame_id: str, scan_time: float) -> LaserScanMsg:
    """Returns the ``sensor_msgs/LaserScan`` of a scan record.

    Args:
        scan: the scan.
        frame_id: the scan frame (``rplidar_link``).
        scan_time: time between scans, s.
    """
    msg = LaserScanMsg()
    msg.header.stamp = sim_time_msg(scan.stamp)
    msg.header.frame_id = frame_id
    count = len(scan.ranges)
    msg.angle_min = float(scan.angle_min)
    msg.angle_increment = float(scan.angle_increment)
    msg.angle_max = float(scan.angle_min + (count - 1) * scan.angle_increment)
    msg.scan_time = float(scan_time)
    msg.time_increment = float(scan_time / count)
    msg.range_min = float(scan.range_min)
    msg.range_max = float(scan.range_max)
    msg.ranges = np.asarray(scan.ranges, dtype=np.float32).tolist()
    return msg


def odometry_msg(odometry: Odometry, frame_id: str, child_frame_id: str) -> OdometryMsg:
    """Returns the ``nav_msgs/Odometry`` of a planar odometry record."""
    msg = OdometryMsg()
    msg.header.stamp = sim_time_msg(odometry.stamp)
    msg.header.frame_id = frame_id
    msg.child_frame_id = child_frame_id
    msg.pose.pose.position.x = float(odometry.x)
    msg.pose.pose.position.y = float(odometry.y)
    msg.pose.pose.orientation.z = math.sin(odometry.yaw / 2.0)
    msg.pose.pose.orientation.w = math.cos(odometry.yaw / 2.0)
    msg.twist.twist.linear.x = float(odometry.linear)
    msg.twist.twist.angular.z = float(odometry.angular)
    return msg


def joint_state_msg(states: JointStates) -> JointState:
    """Returns the ``sensor_msgs/JointState`` of a joint-states record."""
    msg = JointState()
    msg.header.stamp = sim_time_msg(states.stamp)
    msg.name = list(states.positions)
    msg.position = [float(states.positions[name]) for name in msg.name]
    msg.velocity = [float(states.velocities.get(name, 0.0)) for name in msg.name]
    return msg


def hazards_msg(hazards: Hazards, frame_id: str = "base_link") -> HazardDetectionVector:
    """Returns a ``HazardDetectionVector`` as the Create 3 publishes it: each detection
    stamped with the vector and framed by the sensor that made it."""
    stamp = sim_time_msg(hazards.stamp)
    msg = HazardDetectionVector()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    for hazard in hazards.detections:
        detection = HazardDetection(type=HAZARD_KINDS.index(hazard.kind))
        detection.header.stamp = stamp
        detection.header.frame_id = hazard.frame_id
        msg.detections.append(detection)
    return msg


def reward_msg(stamp: float, reward: int, iteration: int) -> QLearningReward:
    """Returns the course's ``QLearningReward`` message."""
    msg = QLearningReward()
    msg.header.stamp = sim_time_msg(stamp)
    msg.reward = int(reward)
    msg.iteration_num = int(iteration)
    return msg


def velocity_from_msg(msg: Twist | TwistStamped, topic: str) -> tuple[float, float]:
    """Returns ``(linear, angular)`` from a ``Twist`` or ``TwistStamped`` command.

    Raises:
        ValueError: a component is not finite.
    """
    twist = msg.twist if isinstance(msg, TwistStamped) else msg
    linear, angular = float(twist.linear.x), float(twist.angular.z)
    if not (math.isfinite(linear) and math.isfinite(angular)):
        raise ValueError(f"{topic}: velocity command is not finite (linear {linear}, angular {angular})")
    return linear, angular


def trajectory_from_msg(msg: JointTrajectoryMsg) -> JointTrajectory:
    """Returns the plain trajectory of a ``trajectory_msgs/JointTrajectory``, as it is:
    whether the controller takes it is ``controller_rules.jtc_rejection``'s call."""
    names = tuple(msg.joint_names)
    points = []
    for point in msg.points:
        time = point.time_from_start.sec + point.time_from_start.nanosec * 1e-9
        points.append(TrajectoryPoint(time_from_start=time, positions=tuple(float(p) for p in point.positions),
                                      velocities=tuple(float(v) for v in point.velocities),
                                      accelerations=tuple(float(a) for a in point.accelerations)))
    return JointTrajectory(joint_names=names, points=tuple(points))
