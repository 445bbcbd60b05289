"""Conversion between ROS 2 messages and the plain records behind the edge.

Incoming sensor messages become ``bt_executor.robot.types`` records here, once;
outgoing commands become messages here. A malformed message raises
``MessageError`` naming the topic and the problem, so the node can log it and skip it.
"""
from __future__ import annotations

import math

import numpy as np
from builtin_interfaces.msg import Duration, Time
from control_msgs.action import GripperCommand
from geometry_msgs.msg import Twist, TwistStamped
from irobot_create_msgs.msg import HazardDetectionVector
from nav_msgs.msg import Odometry as OdometryMsg
from q_learning_interfaces.msg import RobotMoveObjectToTag
from sensor_msgs.msg import CameraInfo, CompressedImage, Image, JointState
from sensor_msgs.msg import LaserScan as LaserScanMsg
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg
from trajectory_msgs.msg import JointTrajectoryPoint

from bt_executor.perception.image_decode import ImageDecodeError, decode_compressed, decode_raw
from bt_executor.perception.lens import COEFFICIENT_COUNTS, SUPPORTED_MODELS
from bt_executor.robot.types import (
    HAZARD_KINDS, CameraFrame, Hazard, Hazards, JointStates, JointTrajectory, LaserScan, Odometry,
)


class MessageError(ValueError):
    """A message that cannot be used; the text names the topic and what is wrong."""


def seconds(stamp: Time) -> float:
    """Returns a ``builtin_interfaces/Time`` as float seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def duration(value: float) -> Duration:
    """Returns float seconds as a ``builtin_interfaces/Duration``."""
    whole = math.floor(value)
    nanosec = int(round((value - whole) * 1e9))
    if nanosec >= 1_000_000_000:
        whole, nanosec = whole + 1, nanosec - 1_000_000_000
    return Duration(sec=int(whole), nanosec=nanosec)


def camera_matrix_from_info(msg: CameraInfo, topic: str) -> np.ndarray:
    """Returns K (3x3) from a ``CameraInfo``.

    Raises:
        MessageError: when K holds a non-finite value or has no positive focal length.
    """
    k = np.asarray(msg.k, dtype=float).reshape(3, 3)
    if not np.all(np.isfinite(k)):
        raise MessageError(f"{topic}: camera_info K holds a non-finite value ({list(msg.k)})")
    if k[0, 0] <= 0.0 or k[1, 1] <= 0.0:
        raise MessageError(f"{topic}: camera_info has no positive focal length in K ({list(msg.k)})")
    return k


def distortion_from_info(msg: CameraInfo, topic: str) -> tuple[float, ...]:
    """Returns the lens's distortion coefficients from a ``CameraInfo`` (empty for none).

    ``plumb_bob`` and ``rational_polynomial`` (the OAK-D preview's) hold OpenCV's
    coefficients in OpenCV's order; an empty ``distortion_model`` with no or all-zero
    coefficients is a pinhole camera.

    Raises:
        MessageError: for another model, a coefficient count OpenCV does not take, or a
            non-finite coefficient.
    """
    d = tuple(float(value) for value in msg.d)
    if not any(d):  # (a NaN is true, so it is refused below)
        return ()
    if msg.distortion_model not in SUPPORTED_MODELS:
        raise MessageError(f"{topic}: camera_info distortion_model {msg.distortion_model!r} is not supported "
                           f"(only {' or '.join(SUPPORTED_MODELS)}): rectify the images or publish one of those")
    if len(d) not in COEFFICIENT_COUNTS or not all(math.isfinite(value) for value in d):
        raise MessageError(f"{topic}: camera_info D of a {msg.distortion_model} camera must be "
                           f"{', '.join(map(str, COEFFICIENT_COUNTS))} finite numbers, got {list(msg.d)}")
    return d


def camera_frame_from_msg(msg: CompressedImage, camera_matrix: np.ndarray, topic: str) -> CameraFrame:
    """Decodes a compressed colour image into a camera frame.

    ``format`` may be empty or name JPEG or PNG (image_transport writes e.g.
    ``rgb8; jpeg compressed bgr8``); a depth image (``compressedDepth``) is refused.

    Raises:
        MessageError: for a format that is not a colour JPEG or PNG, an empty or a corrupt image.
    """
    if not colour_image_format(msg.format):
        raise MessageError(f"{topic}: image format {msg.format!r} is not a colour JPEG or PNG")
    if len(msg.data) == 0:
        raise MessageError(f"{topic}: empty image data (format {msg.format!r})")
    try:
        image = decode_compressed(bytes(msg.data), source=topic)
    except ImageDecodeError as error:
        raise MessageError(str(error)) from None
    return CameraFrame(stamp=seconds(msg.header.stamp), image=image, camera_matrix=camera_matrix)


def camera_frame_from_image(msg: Image, camera_matrix: np.ndarray, topic: str) -> CameraFrame:
    """Returns the camera frame of a raw colour image (``bgr8``, ``rgb8``, ``bgra8``, ``rgba8``).

    Raises:
        MessageError: for another encoding, or data too short for its size.
    """
    try:
        image = decode_raw(bytes(msg.data), msg.width, msg.height, msg.step, msg.encoding, source=topic)
    except ImageDecodeError as error:
        raise MessageError(str(error)) from None
    return CameraFrame(stamp=seconds(msg.header.stamp), image=image, camera_matrix=camera_matrix)


def colour_image_format(text: str) -> bool:
    """True for a ``CompressedImage.format`` that may hold a colour JPEG or PNG."""
    words = text.lower()
    if "compresseddepth" in words:
        return False
    return not words.strip() or any(name in words for name in ("jpeg", "jpg", "png"))


def scan_from_msg(msg: LaserScanMsg, topic: str) -> LaserScan:
    """Returns a scan record.

    Raises:
        MessageError: for an empty scan, a non-positive angle increment, or a non-finite
            angle_min or range limit.
    """
    if len(msg.ranges) == 0:
        raise MessageError(f"{topic}: empty scan (no ranges)")
    for name in ("angle_min", "range_min", "range_max"):
        if not math.isfinite(getattr(msg, name)):
            raise MessageError(f"{topic}: {name} {getattr(msg, name)} is not a finite number")
    if not msg.angle_increment > 0.0:
        raise MessageError(f"{topic}: angle_increment {msg.angle_increment} is not positive")
    return LaserScan(stamp=seconds(msg.header.stamp), angle_min=msg.angle_min,
                     angle_increment=msg.angle_increment, range_min=msg.range_min,
                     range_max=msg.range_max, ranges=np.asarray(msg.ranges, dtype=np.float32))


def odometry_from_msg(msg: OdometryMsg, topic: str) -> Odometry:
    """Returns a planar odometry record (yaw from the orientation quaternion)."""
    q = msg.pose.pose.orientation
    norm = math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)
    if not norm > 0.0 or not math.isfinite(norm):
        raise MessageError(f"{topic}: orientation quaternion is not normalisable")
    yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
    return Odometry(stamp=seconds(msg.header.stamp), x=msg.pose.pose.position.x,
                    y=msg.pose.pose.position.y, yaw=yaw, linear=msg.twist.twist.linear.x,
                    angular=msg.twist.twist.angular.z)


def joint_states_from_msg(msg: JointState, topic: str) -> JointStates:
    """Returns joint positions and velocities by name.

    Raises:
        MessageError: when names and positions differ in length.
    """
    if len(msg.name) != len(msg.position):
        raise MessageError(f"{topic}: {len(msg.name)} joint names but {len(msg.position)} positions")
    velocities = dict(zip(msg.name, msg.velocity)) if len(msg.velocity) == len(msg.name) else {}
    return JointStates(stamp=seconds(msg.header.stamp), positions=dict(zip(msg.name, msg.position)),
                       velocities=velocities)


def hazards_from_msg(msg: HazardDetectionVector, topic: str) -> Hazards:
    """Returns the Create 3's hazard vector; the vector's stamp is its header's.

    Raises:
        MessageError: a detection of a type ``HazardDetection`` does not define.
    """
    detections = []
    for detection in msg.detections:
        if detection.type >= len(HAZARD_KINDS):
            raise MessageError(f"{topic}: unknown hazard type {detection.type}")
        detections.append(Hazard(kind=HAZARD_KINDS[detection.type], frame_id=detection.header.frame_id))
    return Hazards(stamp=seconds(msg.header.stamp), detections=tuple(detections))


def velocity_msg(linear: float, angular: float, stamped: bool, stamp: Time,
                 frame_id: str = "base_link") -> Twist | TwistStamped:
    """Returns a ``TwistStamped`` (Jazzy's cmd_vel) or a plain ``Twist``."""
    twist = Twist()
    twist.linear.x = float(linear)
    twist.angular.z = float(angular)
    if not stamped:
        return twist
    msg = TwistStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.twist = twist
    return msg


def joint_trajectory_msg(trajectory: JointTrajectory) -> JointTrajectoryMsg:
    """Returns a ``trajectory_msgs/JointTrajectory``; stamp 0 means start now."""
    msg = JointTrajectoryMsg()
    msg.joint_names = list(trajectory.joint_names)
    for point in trajectory.points:
        msg.points.append(JointTrajectoryPoint(
            positions=[float(v) for v in point.positions],
            velocities=[float(v) for v in point.velocities],
            accelerations=[float(v) for v in point.accelerations],
            time_from_start=duration(point.time_from_start)))
    return msg


def gripper_goal(position: float, max_effort: float) -> GripperCommand.Goal:
    """Returns a ``control_msgs/action/GripperCommand`` goal."""
    goal = GripperCommand.Goal()
    goal.command.position = float(position)
    goal.command.max_effort = float(max_effort)
    return goal


def robot_action_msg(robot_object: str, tag_id: int) -> RobotMoveObjectToTag:
    """Returns the course's ``RobotMoveObjectToTag`` message."""
    return RobotMoveObjectToTag(robot_object=robot_object, tag_id=int(tag_id))
