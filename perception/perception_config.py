"""The whole of ``config/perception.yaml``: colours, tags, camera fallback, lidar, calibration.

``colour_blobs.load_hsv_config`` reads only the colour part; this module reads
every section, for the tools and nodes that need more than colours.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bt_executor.common.config_fields import Bounds, bounded
from bt_executor.perception.aruco_tags import DetectorTuning
from bt_executor.perception.colour_blobs import HsvConfig, hsv_config_from_fields
from bt_executor.perception.config_fields import Fields

SECTIONS: tuple[str, ...] = ("colours", "blobs", "tags", "camera", "lidar", "calibration")
DETECTOR_KEYS: tuple[str, ...] = ("adaptive_threshold_window_px", "min_marker_distance_rate",
                                  "min_marker_perimeter_rate", "blur_window_px", "blur_cell_margin_rate",
                                  "blur_border_error_rate", "blur_min_streak_px", "smear_min_streak_px",
                                  "smear_sharpen_streaks_px", "smear_noise_ratio", "smear_window_px",
                                  "smear_quad_constant", "smear_fit_streaks_px", "smear_max_fits",
                                  "smear_max_bit_error", "smear_max_fit_error", "smear_min_contrast")
# Every tag distance scales with the side: from a millimetre (a typo still refused at
# zero) to 10 m, wider than any board the course could hang, as the file always allowed.
TAG_SIDE = Bounds(low=0.001, high=10.0, unit="m")


@dataclass(frozen=True)
class TagConfig:
    """ArUco tags.

    Args:
        side_m: the black square's side length.
        accepted_ids: the ids that count.
        detector: the ArUco detector's tuning.
    """

    side_m: float = bounded(TAG_SIDE)
    accepted_ids: tuple[int, ...]
    detector: DetectorTuning


@dataclass(frozen=True)
class LidarConfig:
    """The window ``range_at_bearing`` looks in (the lidar's mounting is the robot's
    geometry, ``robot.geometry``).

    Args:
        window_rad: half-width of the window around a bearing.
    """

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
        tags: tag side length, accepted ids and the detector's tuning.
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
            for those ``path`` leaves out, so a user's file may hold only ``colours``,
            and whose ``tags.detector`` stands in for a ``tags`` section without one.

    Raises:
        PerceptionConfigError: naming the file and the key at fault.
    """
    data = Fields.read_mapping(path)
    if fallback is not None:
        data = _with_fallback(data, Fields.read_mapping(fallback))
    top = Fields(path, data)
    top.reject_unknown(SECTIONS, what="section")
    tags = top.section("tags")
    tags.reject_unknown(("side_m", "accepted_ids", "detector"))
    camera = top.section("camera")
    camera.reject_unknown(("horizontal_fov_deg",))
    lidar = top.section("lidar")
    lidar.reject_unknown(("window_rad",))
    calibration = top.section("calibration")
    calibration.reject_unknown(
        ("min_saturation", "min_value", "trim_percent", "hue_margin", "saturation_margin", "value_margin")
    )
    detector = tags.section("detector")
    detector.reject_unknown(DETECTOR_KEYS)
    return PerceptionConfig(
        hsv=hsv_config_from_fields(top),
        tags=TagConfig(
            side_m=tags.bounded("side_m", TAG_SIDE),
            accepted_ids=tags.integer_list("accepted_ids", 0, 49),
            detector=_detector_tuning(detector),
        ),
        horizontal_fov_rad=math.radians(camera.number("horizontal_fov_deg", 1.0, 179.0)),
        lidar=LidarConfig(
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


def _with_fallback(data: dict[str, Any], defaults: dict[str, Any]) -> dict[str, Any]:
    """Returns ``data`` with the sections it leaves out taken from ``defaults``.

    A user's ``tags`` describes the boards (side, ids); the detector's tuning is the
    package's, so a ``tags`` without ``detector`` keeps the fallback's.
    """
    merged = {**defaults, **data}
    tags, default_tags = data.get("tags"), defaults.get("tags")
    if isinstance(tags, Mapping) and isinstance(default_tags, Mapping) and "detector" in default_tags:
        merged["tags"] = {"detector": default_tags["detector"], **tags}
    return merged


def _detector_tuning(detector: Fields) -> DetectorTuning:
    window = _odd_window(detector, "adaptive_threshold_window_px", 3)
    return DetectorTuning(
        adaptive_threshold_window_px=window,
        min_marker_distance_rate=detector.number("min_marker_distance_rate", 0.0, 1.0, positive=True),
        min_marker_perimeter_rate=detector.number("min_marker_perimeter_rate", 0.0, 4.0, positive=True),
        blur_window_px=_odd_window(detector, "blur_window_px", 0),
        blur_cell_margin_rate=detector.number("blur_cell_margin_rate", 0.0, 0.5),
        blur_border_error_rate=detector.number("blur_border_error_rate", 0.0, 1.0),
        blur_min_streak_px=detector.number("blur_min_streak_px", 0.0, 20.0),
        smear_min_streak_px=detector.number("smear_min_streak_px", 0.0, 20.0),
        smear_sharpen_streaks_px=_span(detector, "smear_sharpen_streaks_px", 1.0, 20.0),
        smear_window_px=_odd_window(detector, "smear_window_px", 3),
        smear_noise_ratio=detector.number("smear_noise_ratio", 0.0, 1.0, positive=True),
        smear_quad_constant=detector.number("smear_quad_constant", 0.0, 50.0),
        smear_fit_streaks_px=_span(detector, "smear_fit_streaks_px", 0.5, 20.0),
        smear_max_fits=detector.integer("smear_max_fits", 0, 20),
        smear_max_bit_error=detector.number("smear_max_bit_error", 0.0, 0.5),
        smear_max_fit_error=detector.number("smear_max_fit_error", 0.0, 1.0),
        smear_min_contrast=detector.number("smear_min_contrast", 0.0, 255.0),
    )


def _span(detector: Fields, key: str, lowest: float, highest: float) -> tuple[float, float]:
    """A [low, high] pair of numbers within ``lowest``..``highest``, low not above high."""
    low, high = detector.range(key)
    for end in (low, high):
        if not lowest <= end <= highest:
            raise detector.error(key, f"{end:g} is outside {lowest:g}..{highest:g}")
    return low, high


def _odd_window(detector: Fields, key: str, least: int) -> int:
    """An adaptive-threshold window in ``least``..99 pixels, odd (0 may stand for none)."""
    window = detector.integer(key, least, 99)
    if window % 2 == 0 and window != 0:
        # OpenCV would quietly use the next odd window instead.
        raise detector.error(key, f"expected an odd number of pixels, got {window}")
    return window
