"""The robot namespace, the robot's topic and action names, and how a name resolves.

The lab gives each robot a number NN, sets ``ROS_DOMAIN_ID`` to it and puts the
robot's topics under ``/tbNN`` (``tb09`` for robot 9). Without a domain id the
course's examples use ``tb10``. ROBOTIS' OpenMANIPULATOR-X bringup starts the arm's
controller manager in the root namespace, so the arm's names are absolute.
"""
from __future__ import annotations

import functools
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass

from bt_executor.ros.parameter_file import parameter_defaults

FALLBACK_NAMESPACE = "tb10"
EXECUTOR_PARAMETER_FILE = "bt_executor.yaml"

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


# Each name parameter of the executor node and the RobotTopics field it sets. The
# names' one home is that node's parameter file, config/bt_executor.yaml.
TOPIC_PARAMETERS = {"camera_topic": "camera", "camera_raw_topic": "camera_raw", "camera_info_topic": "camera_info",
                    "scan_topic": "scan", "odom_topic": "odom", "hazard_topic": "hazard_detection",
                    "joint_states_topic": "joint_states", "cmd_vel_topic": "cmd_vel",
                    "arm_trajectory_topic": "arm_trajectory", "gripper_action": "gripper_action",
                    "robot_action_topic": "robot_action"}


@dataclass(frozen=True)
class RobotTopics:
    """The names of a TurtleBot 4 + OpenMANIPULATOR-X's topics and actions: relative
    ones resolve under the robot namespace, absolute ones (leading ``/``) are the arm's,
    in the root namespace. Two robots sharing one domain need their arm names
    namespaced, e.g. ``arm_controller/joint_trajectory``. :func:`shipped_topics` gives
    the real robot's."""

    camera: str
    camera_raw: str
    camera_info: str
    scan: str
    odom: str
    hazard_detection: str
    joint_states: str
    cmd_vel: str
    arm_trajectory: str
    gripper_action: str
    robot_action: str

    @classmethod
    def from_parameters(cls, values: Mapping[str, object]) -> RobotTopics:
        """Returns the names that the executor's name parameters (``TOPIC_PARAMETERS``) hold in ``values``."""
        return cls(**{field: str(values[parameter]) for parameter, field in TOPIC_PARAMETERS.items()})


@functools.cache
def shipped_topics() -> RobotTopics:
    """Returns the real robot's names, as the executor's shipped parameter file gives them."""
    return RobotTopics.from_parameters(parameter_defaults("bt_executor", EXECUTOR_PARAMETER_FILE))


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
