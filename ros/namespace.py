"""The robot namespace, the robot's topic and action names, and how a name resolves.

The lab gives each robot a number NN, sets ``ROS_DOMAIN_ID`` to it and puts the
robot's topics under ``/tbNN`` (``tb09`` for robot 9). Without a domain id the
course's examples use ``tb10``. ROBOTIS' OpenMANIPULATOR-X bringup starts the arm's
controller manager in the root namespace, so the arm's names are absolute.
"""
from __future__ import annotations

import os
import re
from collections.abc import Mapping
from dataclasses import dataclass

FALLBACK_NAMESPACE = "tb10"

_SEGMENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def default_robot_namespace(environ: Mapping[str, str] = os.environ) -> str:
    """Returns ``tbNN`` from ``ROS_DOMAIN_ID`` when it is a number, else ``tb10``.

    Args:
        environ: the environment to read (default: this process's).

    Returns:
        The namespace without slashes, e.g. ``tb09``.
    """
    domain = environ.get("ROS_DOMAIN_ID", "").strip()
    if domain.isdigit():
        return f"tb{int(domain):02d}"
    return FALLBACK_NAMESPACE


@dataclass(frozen=True)
class RobotTopics:
    """The names of a TurtleBot 4 + OpenMANIPULATOR-X's topics and actions, as the
    real robot has them: relative ones resolve under the robot namespace, absolute
    ones (leading ``/``) are the arm's, in the root namespace. Two robots sharing one
    domain need their arm names namespaced, e.g. ``arm_controller/joint_trajectory``."""

    camera: str = "oakd/rgb/preview/image_raw/compressed"
    camera_raw: str = "oakd/rgb/preview/image_raw"
    camera_info: str = "oakd/rgb/preview/camera_info"
    scan: str = "scan"
    odom: str = "odom"
    hazard_detection: str = "hazard_detection"
    joint_states: str = "/joint_states"
    cmd_vel: str = "cmd_vel"
    arm_trajectory: str = "/arm_controller/joint_trajectory"
    gripper_action: str = "/gripper_controller/gripper_cmd"
    robot_action: str = "q_learning/robot_action"


def topic(namespace: str, name: str) -> str:
    """Resolves a topic or action name: an absolute name (leading ``/``) stays as it
    is, a relative one goes under the robot namespace.

    Args:
        namespace: the robot namespace, with or without slashes (``tb10``, ``/tb10``).
        name: ``q_learning/reward`` (becomes ``/<namespace>/q_learning/reward``) or
            ``/joint_states`` (stays in the root namespace).

    Returns:
        The absolute name, e.g. ``/tb10/q_learning/reward``.

    Raises:
        ValueError: naming the part that is not a valid ROS 2 name.
    """
    namespace_parts = _segments("robot namespace", namespace)
    name_parts = _segments("topic name", name)
    if not name_parts:
        raise ValueError(f"topic name {name!r} is empty")
    return "/" + "/".join(name_parts if name.startswith("/") else namespace_parts + name_parts)


def controller_logger(command_topic: str) -> str:
    """Returns the logger name of the ros2_control controller that serves a resolved
    topic or action: ``/arm_controller/joint_trajectory`` is the ``~/joint_trajectory``
    of the controller node ``/arm_controller``, whose logger is ``arm_controller``
    (``tb01.arm_controller`` under ``/tb01``). Its errors reach ``/rosout`` under that name."""
    return ".".join(command_topic.strip("/").split("/")[:-1])


def _segments(label: str, value: str) -> list[str]:
    stripped = value.strip("/")
    segments = stripped.split("/") if stripped else []
    for segment in segments:
        if not _SEGMENT.fullmatch(segment):
            raise ValueError(f"{label} {value!r} is not a valid ROS 2 name: each part between slashes "
                             "must start with a letter or underscore and hold only letters, digits, underscores")
    return segments
