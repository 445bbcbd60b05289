"""What perception found in one camera frame, and the geometry the behaviours need of it.

Positions are in the robot frame at the moment of the frame: x forward from the
robot centre (the lidar's origin), y to the left. The camera is level, so the foot
of a standing tube (where it meets the floor) gives its distance.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Union

import numpy as np

from bt_executor.mission.mission_config import TubeConfig
from bt_executor.perception.aruco_tags import TagDetection
from bt_executor.perception.colour_blobs import TubeDetection
from bt_executor.robot.geometry import CameraMount
from bt_executor.robot.pose_history import Pose2D


@dataclass(frozen=True)
class FrameDetections:
    """Perception's findings in one camera frame.

    Args:
        stamp: the frame's time.
        tubes: tube blobs, largest first.
        tags: accepted ArUco tags.
        camera_matrix: the frame's intrinsics.
        image_height: rows of the frame (a blob touching the bottom row is cut off).
        pose: the robot's odometry pose when the frame was taken, if known.
    """

    stamp: float
    tubes: tuple[TubeDetection, ...]
    tags: tuple[TagDetection, ...]
    camera_matrix: np.ndarray
    image_height: int
    pose: Pose2D | None

    @property
    def horizon_row(self) -> float:
        """The row of the horizon: the principal point's, the camera being level."""
        return float(self.camera_matrix[1, 2])


@dataclass(frozen=True)
class TubeTarget:
    """The tube of one colour, standing."""

    colour: str

    def describe(self) -> str:
        return f"the {self.colour} tube"


@dataclass(frozen=True)
class TagTarget:
    """The board carrying one ArUco tag."""

    tag_id: int

    def describe(self) -> str:
        return f"tag {self.tag_id}"


Target = Union[TubeTarget, TagTarget]


@dataclass(frozen=True)
class TargetSighting:
    """A target seen in a frame: its bearing then (positive left) and blob size."""

    bearing_rad: float
    area_px: float


def is_standing(tube: TubeDetection, config: TubeConfig, horizon_row: float) -> bool:
    """True when the blob is tall and narrow, as a standing tube is, and its top is
    near the horizon: a tube stands about as tall as the level camera sits, so at any
    distance its top shows near the horizon row, where the top of something low (a
    slice of a flat decoy at the frame's edge, the foot of a chair leg that a colour
    cast tints) shows far below it, much nearer its bottom row."""
    _x, _top, width, height = tube.bbox
    tall = height >= config.standing_min_aspect * max(width, 1)
    return tall and not is_lying(tube, config, horizon_row)


def is_lying(tube: TubeDetection, config: TubeConfig, horizon_row: float) -> bool:
    """True when the blob's top is far below the horizon (more than
    ``standing_top_ratio`` of the way down to its bottom), as something low on the
    floor shows: a tube fallen over, a flat box. A blob that reaches up near the
    horizon but is too wide for a standing tube is neither standing nor lying: a
    standing tube smeared sideways by a fast turn (randomized seed 3400: 21x41 px,
    its top above the horizon, taken for a lying blob whose near edge then blocked
    the approach to that very tube), or a poster on the wall."""
    _x, top, _width, height = tube.bbox
    return top - horizon_row > config.standing_top_ratio * (top + height - horizon_row)


def standing_tube(detections: FrameDetections, colour: str, config: TubeConfig) -> TubeDetection | None:
    """Returns the largest standing blob of ``colour`` big enough to trust, or ``None``."""
    for tube in detections.tubes:
        if (tube.colour == colour and tube.area >= config.min_area_px
                and is_standing(tube, config, detections.horizon_row)):
            return tube
    return None


def tag_by_id(detections: FrameDetections, tag_id: int) -> TagDetection | None:
    """Returns the detection of tag ``tag_id``, or ``None``."""
    for tag in detections.tags:
        if tag.tag_id == tag_id:
            return tag
    return None


def sight_target(detections: FrameDetections, target: Target, config: TubeConfig) -> TargetSighting | None:
    """Returns where ``target`` appears in the frame, or ``None`` when it does not."""
    if isinstance(target, TubeTarget):
        tube = standing_tube(detections, target.colour, config)
        return None if tube is None else TargetSighting(tube.bearing_rad, tube.area)
    tag = tag_by_id(detections, target.tag_id)
    if tag is None:
        return None
    quad = np.asarray(tag.corners, dtype=float).reshape(4, 2)
    x, y = quad[:, 0], quad[:, 1]
    area = 0.5 * abs(float(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1))))
    return TargetSighting(tag.bearing_rad, area)


def tube_foot_position(
    tube: TubeDetection, detections: FrameDetections, camera: CameraMount
) -> tuple[float, float] | None:
    """Returns the robot-frame floor point under a standing tube, or ``None`` when its
    foot is out of the frame (the tube is too near) or at the horizon.

    Args:
        tube: the tube's blob.
        detections: the frame it was found in (its intrinsics).
        camera: where the (level) camera sits on the robot.
    """
    _x, top, _w, height = tube.bbox
    foot_row = top + height
    if foot_row >= detections.image_height - 1:
        return None
    fy = float(detections.camera_matrix[1, 1])
    cy = float(detections.camera_matrix[1, 2])
    below_horizon = foot_row - cy
    if below_horizon <= 1.0:
        return None
    ahead = camera.height * fy / below_horizon
    return (camera.forward + ahead, ahead * math.tan(tube.bearing_rad))


def tag_floor_position(
    tag: TagDetection, detections: FrameDetections, camera: CameraMount
) -> tuple[float, float]:
    """Returns the robot-frame floor point under a tag's centre (on the board's face),
    seen by the camera mounted at ``camera``."""
    fy = float(detections.camera_matrix[1, 1])
    cy = float(detections.camera_matrix[1, 2])
    elevation = math.atan2(cy - tag.cy, fy)
    horizontal = tag.distance_m * math.cos(elevation)
    return (camera.forward + horizontal * math.cos(tag.bearing_rad),
            horizontal * math.sin(tag.bearing_rad))


def tag_face_ratio(tag: TagDetection) -> float:
    """Returns the marker's apparent width over its height in the image: about 1 seen
    square on, about the cosine of the angle off its normal seen at a slant (the camera
    is level, so the height is not foreshortened)."""
    top_left, top_right, bottom_right, bottom_left = (np.asarray(corner, dtype=float) for corner in tag.corners)
    width = np.hypot(*(top_right - top_left)) + np.hypot(*(bottom_right - bottom_left))
    height = np.hypot(*(bottom_left - top_left)) + np.hypot(*(bottom_right - top_right))
    return float(width / height) if height > 0.0 else 0.0
