"""The whole of ``config/perception.yaml``: colours, tags, camera fallback, lidar, calibration.

``colour_blobs.load_hsv_config`` reads only the colour part; this module reads
every section, for the tools and nodes that need more than colours.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from bt_executor.perception.colour_blobs import HsvConfig, hsv_config_from_fields
from bt_executor.perception.config_fields import Fields

SECTIONS: tuple[str, ...] = ("colours", "blobs", "tags", "camera", "lidar", "calibration")


@dataclass(frozen=True)
class TagConfig:
    """ArUco tags: the black square's side length and the ids that count."""

    side_m: float
    accepted_ids: tuple[int, ...]


@dataclass(frozen=True)
class LidarConfig:
    """Lidar mounting and the window ``range_at_bearing`` looks in.

    Args:
        front_angle_rad: scan-frame angle of the robot's front.
        window_rad: half-width of the window around a bearing.
    """

    front_angle_rad: float
    window_rad: float


@dataclass(frozen=True)
class CalibrationConfig:
    """How ``calibrate_colour`` turns the pixels of a tube into an HSV range.

    Args:
        min_saturation: pixels below this saturation are not part of a tube blob.
        min_value: pixels darker than this are not part of a tube blob.
        trim_percent: the share of the blob's pixels ignored at each end of each channel.
        hue_margin: hue added either side of the observed spread.
        saturation_margin: taken off the observed low saturation.
        value_margin: taken off the observed low value.
    """

    min_saturation: int
    min_value: int
    trim_percent: float
    hue_margin: int
    saturation_margin: int
    value_margin: int


@dataclass(frozen=True)
class PerceptionConfig:
    """Everything in the perception YAML file.

    Args:
        hsv: tube colours and blob clean-up.
        tags: tag side length and accepted ids.
        horizontal_fov_rad: camera field of view, used where no ``CameraInfo`` is at hand.
        lidar: mounting and window.
        calibration: ``calibrate_colour`` settings.
    """

    hsv: HsvConfig
    tags: TagConfig
    horizontal_fov_rad: float
    lidar: LidarConfig
    calibration: CalibrationConfig


def load_perception_config(path: Path | str, fallback: Path | str | None = None) -> PerceptionConfig:
    """Reads and checks every section of a perception YAML file.

    Args:
        path: the file.
        fallback: a complete file (usually the shipped one) whose sections stand in
            for those ``path`` leaves out, so a user's file may hold only ``colours``.

    Raises:
        PerceptionConfigError: naming the file and the key at fault.
    """
    data = Fields.read_mapping(path)
    if fallback is not None:
        data = {**Fields.read_mapping(fallback), **data}
    top = Fields(path, data)
    top.reject_unknown(SECTIONS, what="section")
    tags = top.section("tags")
    tags.reject_unknown(("side_m", "accepted_ids"))
    camera = top.section("camera")
    camera.reject_unknown(("horizontal_fov_deg",))
    lidar = top.section("lidar")
    lidar.reject_unknown(("front_angle_rad", "window_rad"))
    calibration = top.section("calibration")
    calibration.reject_unknown(
        ("min_saturation", "min_value", "trim_percent", "hue_margin", "saturation_margin", "value_margin")
    )
    return PerceptionConfig(
        hsv=hsv_config_from_fields(top),
        tags=TagConfig(
            side_m=tags.number("side_m", 0.001, 10.0),
            accepted_ids=tags.integer_list("accepted_ids", 0, 49),
        ),
        horizontal_fov_rad=math.radians(camera.number("horizontal_fov_deg", 1.0, 179.0)),
        lidar=LidarConfig(
            front_angle_rad=lidar.number("front_angle_rad", -2 * math.pi, 2 * math.pi),
            window_rad=lidar.number("window_rad", 0.0, math.pi),
        ),
        calibration=CalibrationConfig(
            min_saturation=calibration.integer("min_saturation", 0, 255),
            min_value=calibration.integer("min_value", 0, 255),
            trim_percent=calibration.number("trim_percent", 0.0, 25.0),
            hue_margin=calibration.integer("hue_margin", 0, 45),
            saturation_margin=calibration.integer("saturation_margin", 0, 255),
            value_margin=calibration.integer("value_margin", 0, 255),
        ),
    )
