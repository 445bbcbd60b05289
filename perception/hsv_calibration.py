"""Suggesting a tube colour's HSV range from a frame, and writing it into the YAML file.

The pixels come from the largest saturated blob of the frame, or of a region the
user names. Hue is treated as an angle, so a tube whose hue straddles 180/0 gets a
wrapping range. The file is rewritten in place of the colour's one line, so the
comments and the other settings stay as they were.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import yaml

from bt_executor.atomic_files import atomic_write_text
from bt_executor.input_files import read_input_text
from bt_executor.perception.bgr_image import require_bgr_image
from bt_executor.perception.colour_blobs import TUBE_COLOURS, HsvRange, hsv_config_from_fields
from bt_executor.perception.config_fields import Fields, PerceptionConfigError
from bt_executor.perception.perception_config import CalibrationConfig

HUE_LEVELS = 180
MIN_SAMPLE_PX = 20


class CalibrationError(ValueError):
    """The frame or region holds nothing a colour range can be taken from."""


@dataclass(frozen=True)
class ColourSample:
    """Where the pixels behind a suggestion came from.

    Args:
        bbox: (x, y, w, h) of the blob in the frame.
        pixel_count: number of pixels used.
    """

    bbox: tuple[int, int, int, int]
    pixel_count: int


def parse_roi(text: str) -> tuple[int, int, int, int]:
    """Parses ``x,y,w,h`` (integers, w and h positive).

    Raises:
        ValueError: naming what is wrong with ``text``.
    """
    parts = text.split(",")
    try:
        values = tuple(int(part) for part in parts)
    except ValueError:
        raise ValueError(f"region {text!r} is not four integers x,y,w,h") from None
    if len(values) != 4:
        raise ValueError(f"region {text!r} is not four integers x,y,w,h")
    if values[0] < 0 or values[1] < 0 or values[2] <= 0 or values[3] <= 0:
        raise ValueError(f"region {text!r} needs x, y >= 0 and w, h > 0")
    return values  # type: ignore[return-value]


def suggest_hsv_range(
    image_bgr: np.ndarray,
    colour: str,
    settings: CalibrationConfig,
    roi: tuple[int, int, int, int] | None = None,
) -> tuple[HsvRange, ColourSample]:
    """Suggests the HSV range of the tube in view.

    Args:
        image_bgr: a frame with the tube in view.
        colour: which tube colour the range is for.
        settings: blob thresholds, trimming and margins.
        roi: (x, y, w, h) to search in; the whole frame when None.

    Returns:
        The suggested range and where its pixels came from.

    Raises:
        CalibrationError: the region lies outside the frame or holds no saturated blob.
    """
    if colour not in TUBE_COLOURS:
        raise ValueError(f"unknown colour {colour!r}; expected one of {', '.join(TUBE_COLOURS)}")
    require_bgr_image(image_bgr)
    height, width = image_bgr.shape[:2]
    x, y, w, h = roi if roi is not None else (0, 0, width, height)
    if x + w > width or y + h > height:
        raise CalibrationError(f"region {x},{y},{w},{h} reaches outside the {width}x{height} frame")
    hsv = cv2.cvtColor(image_bgr[y : y + h, x : x + w], cv2.COLOR_BGR2HSV)
    saturated = ((hsv[..., 1] >= settings.min_saturation) & (hsv[..., 2] >= settings.min_value)).astype(np.uint8)
    count, labels, stats, _centroids = cv2.connectedComponentsWithStats(saturated, connectivity=8)
    if count < 2:
        raise CalibrationError(
            f"no pixels with saturation >= {settings.min_saturation} and value >= {settings.min_value} "
            f"in region {x},{y},{w},{h}"
        )
    largest = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    pixels = hsv[labels == largest].astype(np.float64)
    if len(pixels) < MIN_SAMPLE_PX:
        raise CalibrationError(f"the largest saturated blob has only {len(pixels)} pixels; get closer to the tube")
    bx, by, bw, bh = (int(v) for v in stats[largest, :4])
    hsv_range = HsvRange(
        colour=colour,
        hue=_hue_range(pixels[:, 0], settings.trim_percent, settings.hue_margin),
        saturation=(_low_end(pixels[:, 1], settings.trim_percent, settings.saturation_margin), 255),
        value=(_low_end(pixels[:, 2], settings.trim_percent, settings.value_margin), 255),
    )
    return hsv_range, ColourSample((x + bx, y + by, bw, bh), len(pixels))


def _hue_range(hues: np.ndarray, trim_percent: float, margin: int) -> tuple[int, int]:
    """The trimmed spread of the hues around their circular mean, widened by ``margin``."""
    angles = hues * (2 * np.pi / HUE_LEVELS)
    mean = np.arctan2(np.sin(angles).mean(), np.cos(angles).mean()) * HUE_LEVELS / (2 * np.pi)
    offsets = (hues - mean + HUE_LEVELS / 2) % HUE_LEVELS - HUE_LEVELS / 2
    low = mean + np.percentile(offsets, trim_percent) - margin
    high = mean + np.percentile(offsets, 100.0 - trim_percent) + margin
    if high - low >= HUE_LEVELS - 1:
        return 0, HUE_LEVELS
    return int(np.floor(low)) % HUE_LEVELS, int(np.ceil(high)) % HUE_LEVELS


def _low_end(levels: np.ndarray, trim_percent: float, margin: int) -> int:
    return max(0, int(np.floor(np.percentile(levels, trim_percent))) - margin)


def format_range(hsv_range: HsvRange) -> str:
    """The one-line YAML flow mapping of a range, as the shipped file writes it."""
    return (
        f"{{hue: [{hsv_range.hue[0]}, {hsv_range.hue[1]}], "
        f"saturation: [{hsv_range.saturation[0]}, {hsv_range.saturation[1]}], "
        f"value: [{hsv_range.value[0]}, {hsv_range.value[1]}]}}"
    )


def write_colour_range(path: Path | str, hsv_range: HsvRange) -> bool:
    """Writes one colour's range into a perception YAML file, atomically.

    The colour's one-line entry under ``colours:`` is replaced, keeping every
    comment; a file laid out differently is rewritten whole, without comments.

    Args:
        path: the YAML file; it must exist and be valid.
        hsv_range: the new range (its ``colour`` names the entry).

    Returns:
        True when the comments were kept, False when the file was rewritten whole.

    Raises:
        PerceptionConfigError: the file is missing or invalid, before or after the change.
    """
    path = Path(path)
    Fields.read_mapping(path)
    text = read_input_text(path)
    entry = format_range(hsv_range)
    updated = _replace_entry_line(text, hsv_range.colour, entry)
    kept_comments = updated is not None
    if updated is None:
        data = yaml.safe_load(text)
        colours = data.get("colours")
        if not isinstance(colours, dict):
            raise PerceptionConfigError(f"{path}: colours: expected a mapping")
        colours[hsv_range.colour] = yaml.safe_load(entry)
        updated = yaml.safe_dump(data, sort_keys=False, default_flow_style=None)
    hsv_config_from_fields(Fields(path, yaml.safe_load(updated)))
    atomic_write_text(path, updated)
    return kept_comments


def _replace_entry_line(text: str, colour: str, entry: str) -> str | None:
    """Replaces ``  colour: {...}`` inside the ``colours:`` block; None if there is no such line."""
    section = re.search(r"^colours:[ \t]*(#.*)?$", text, flags=re.MULTILINE)
    if section is None:
        return None
    following = re.search(r"^[^\s#]", text[section.end() :], flags=re.MULTILINE)
    end = section.end() + following.start() if following else len(text)
    block = text[section.end() : end]
    line = re.compile(
        rf"^(?P<indent>[ \t]+){re.escape(colour)}:[ \t]*\{{[^}}\n]*\}}(?P<tail>[ \t]*(#.*)?)$", flags=re.MULTILINE
    )
    if len(line.findall(block)) != 1:
        return None
    block = line.sub(lambda match: f"{match['indent']}{colour}: {entry}{match['tail']}", block)
    return text[: section.end()] + block + text[end:]
