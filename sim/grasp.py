"""The grasp envelope: how the gripper meets a standing tube.

Distances are horizontal, from the gripper centre to the tube's axis, and only count
while the gripper centre is within the tube's height and nearer than ``contact_radius``.
The open fingers form a channel along the arm's heading: a tube more than ``grasp_radius``
to the side of it is struck by a finger, a tube ahead of the centre in the channel sits
between the fingertips untouched, a tube behind the centre meets the palm (which lands on
it coming down and pushes it ahead moving forward). Closed fingers strike any tube in
reach. Closing grasps a tube within ``grasp_radius`` and strikes one beyond it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from bt_executor.sim.config import SimGripperConfig
from bt_executor.sim.tubes import Tube


class Contact(Enum):
    CLEAR = "clear"
    BETWEEN = "between"
    HIT = "hit"
    PALM = "palm"


@dataclass(frozen=True)
class GripperPoint:
    """Gripper centre in the world frame and the arm's horizontal heading."""

    x: float
    y: float
    z: float
    heading: float


def _offsets(gripper: GripperPoint, tube: Tube) -> tuple[float, float, float]:
    rx, ry = tube.x - gripper.x, tube.y - gripper.y
    c, s = math.cos(gripper.heading), math.sin(gripper.heading)
    return math.hypot(rx, ry), c * rx + s * ry, -s * rx + c * ry


def _within_height(gripper: GripperPoint, tube: Tube, tube_height: float) -> bool:
    return tube.z <= gripper.z <= tube.z + tube_height


def classify_motion(previous: GripperPoint | None, current: GripperPoint, tube: Tube, fingers_open: bool,
                    tube_height: float, config: SimGripperConfig) -> Contact:
    """How the gripper, having moved from ``previous`` to ``current``, meets a standing tube.

    Args:
        previous: gripper point one physics step earlier (``None`` at the start).
        current: gripper point now.
        tube: a standing tube that is not held.
        fingers_open: True if the fingers are wider than the tube.
        tube_height: tube length.
        config: grasp radii.

    Returns:
        The contact.
    """
    distance, forward, lateral = _offsets(current, tube)
    if distance >= config.contact_radius or not _within_height(current, tube, tube_height):
        return Contact.CLEAR
    if not fingers_open or abs(lateral) >= config.grasp_radius:
        return Contact.HIT
    if distance < config.grasp_radius:
        return Contact.BETWEEN
    if forward > 0.0:
        return Contact.CLEAR
    came_down = previous is not None and previous.z > tube.z + tube_height
    return Contact.HIT if came_down else Contact.PALM


def classify_close(current: GripperPoint, tube: Tube, tube_height: float, config: SimGripperConfig) -> Contact:
    """How closing fingers meet a standing tube: BETWEEN grasps it, HIT knocks or pushes it."""
    distance, _, _ = _offsets(current, tube)
    if not _within_height(current, tube, tube_height) or distance >= config.contact_radius:
        return Contact.CLEAR
    return Contact.BETWEEN if distance < config.grasp_radius else Contact.HIT


def palm_push(current: GripperPoint, tube: Tube, config: SimGripperConfig) -> tuple[float, float]:
    """Where the palm pushes a tube that is behind the gripper centre: along the arm's
    heading, just back inside the fingers."""
    _, forward, lateral = _offsets(current, tube)
    inside = math.sqrt(max(config.grasp_radius ** 2 - lateral ** 2, 0.0)) * 0.99
    shift = -inside - forward
    return (tube.x + math.cos(current.heading) * shift, tube.y + math.sin(current.heading) * shift)
