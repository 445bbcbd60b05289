"""The robot namespace every topic lives under, and topic names within it.

The lab gives each robot a number NN, sets ``ROS_DOMAIN_ID`` to it and puts the
robot's topics under ``/tbNN`` (``tb09`` for robot 9). Without a domain id the
course's examples use ``tb10``.
"""
from __future__ import annotations

import os
import re
from collections.abc import Mapping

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


def topic(namespace: str, name: str) -> str:
    """Returns the absolute topic ``/<namespace>/<name>``.

    Args:
        namespace: the robot namespace, with or without slashes (``tb10``, ``/tb10``).
        name: the topic's name inside the namespace, e.g. ``q_learning/reward``.

    Returns:
        The absolute topic name, e.g. ``/tb10/q_learning/reward``.

    Raises:
        ValueError: naming the part that is not a valid ROS 2 name.
    """
    parts = []
    for label, value in (("robot namespace", namespace), ("topic name", name)):
        stripped = value.strip("/")
        segments = stripped.split("/") if stripped else []
        for segment in segments:
            if not _SEGMENT.fullmatch(segment):
                raise ValueError(f"{label} {value!r} is not a valid ROS 2 name: each part between slashes "
                                 "must start with a letter or underscore and hold only letters, digits, underscores")
        parts.extend(segments)
    if not parts or not name.strip("/"):
        raise ValueError(f"topic name {name!r} is empty")
    return "/" + "/".join(parts)
