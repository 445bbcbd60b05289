"""Suggesting a tube colour's HSV range from a frame, and writing it into the YAML file.

The pixels come from the largest saturated blob of the frame, or of a region the
user names. Hue is treated as an angle, so a tube whose hue straddles 180/0 gets a
wrapping range. A blob whose hue is not the colour's (an orange box taken for the
green tube) is refused, and a range reaching into another tube's is flagged. The
file is rewritten in place of the colour's one line, so the comments and the other
settings stay as they were; a read-only file is refused.
"""
from __future__ import annotations

import errno
import os
import re
import stat
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import yaml

from bt_executor.common.atomic_files import atomic_write_text
from bt_executor.common.input_files import read_input_text
from bt_executor.perception.bgr_image import require_bgr_image
from bt_executor.perception.colour_blobs import TUBE_COLOURS, HsvRange, hsv_config_from_fields
from bt_executor.perception.config_fields import Fields, PerceptionConfigError
from bt_executor.perception.perception_config import CalibrationConfig

HUE_LEVELS = 180
MIN_SAMPLE_PX = 20
# The mean hue (OpenCV's 0..180) a blob of each tube colour can show: the course's
# tubes (pink 140-170, green 30-85, blue 85-125) widened for other cameras and lamps;
# pink reaches past 180 because under warm light it leans to red. A low end above
# the high end wraps through 180/0.
EXPECTED_HUES = {"pink": (130, 5), "green": (28, 90), "blue": (85, 135)}


class CalibrationError(ValueError):
    """The frame or region holds nothing a colour range can be taken from."""


class RegionError(CalibrationError):
    """The region asked for does not lie inside the frame: the user's input is wrong."""


class WrongColourError(CalibrationError):
    """The blob found is not of the colour asked for (another object was taken)."""


@dataclass(frozen=True)
class ColourSample:
    """Where the pixels behind a suggestion came from.

    Args:
        bbox: (x, y, w, h) of the blob in the frame.
        pixel_count: number of pixels used.
        hue: the blob's mean hue (circular, 0..180).
    """

    bbox: tuple[int, int, int, int]
    pixel_count: int
    hue: float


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
        RegionError: the region reaches outside the frame.
        CalibrationError: the region holds no saturated blob.
    """
    if colour not in TUBE_COLOURS:
        raise ValueError(f"unknown colour {colour!r}; expected one of {', '.join(TUBE_COLOURS)}")
    require_bgr_image(image_bgr)
    height, width = image_bgr.shape[:2]
    x, y, w, h = roi if roi is not None else (0, 0, width, height)
    if x + w > width or y + h > height:
        raise RegionError(f"region {x},{y},{w},{h} reaches outside the {width}x{height} frame")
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
    mean_hue = _circular_mean(pixels[:, 0])
    hsv_range = HsvRange(
        colour=colour,
        hue=_hue_range(pixels[:, 0], mean_hue, settings.trim_percent, settings.hue_margin),
        saturation=(_low_end(pixels[:, 1], settings.trim_percent, settings.saturation_margin), 255),
        value=(_low_end(pixels[:, 2], settings.trim_percent, settings.value_margin), 255),
    )
    return hsv_range, ColourSample((x + bx, y + by, bw, bh), len(pixels), mean_hue)


def check_suggestion(hsv_range: HsvRange, sample: ColourSample, others: Sequence[HsvRange]) -> list[str]:
    """Judges a suggested range against the colour asked for and the other tubes' ranges.

    Args:
        hsv_range: the suggestion (its ``colour`` is the one asked for).
        sample: the blob it was taken from.
        others: the ranges in force for every colour (the suggested colour's is skipped).

    Returns:
        One warning per other tube whose hue range the suggestion reaches into (that
        tube could then be taken for this one).

    Raises:
        WrongColourError: the blob's hue is not one the colour shows, naming both.
    """
    low, high = EXPECTED_HUES[hsv_range.colour]
    expected = HsvRange(hsv_range.colour, (low, high), (0, 255), (0, 255))
    if not expected.contains_hue(np.array([round(sample.hue) % HUE_LEVELS]))[0]:
        x, y, w, h = sample.bbox
        raise WrongColourError(
            f"the largest saturated blob ({w}x{h} at ({x}, {y})) has hue {sample.hue:.0f}, which is not "
            f"{hsv_range.colour} (hue {low}..{high}); give --roi around the {hsv_range.colour} tube")
    levels = np.arange(HUE_LEVELS)
    warnings = []
    for other in others:
        shared = int(np.count_nonzero(hsv_range.contains_hue(levels) & other.contains_hue(levels)))
        if other.colour != hsv_range.colour and shared:
            warnings.append(
                f"the {hsv_range.colour} hue [{hsv_range.hue[0]}, {hsv_range.hue[1]}] overlaps {other.colour}'s "
                f"[{other.hue[0]}, {other.hue[1]}] in {shared} hue level(s): a {other.colour} tube may be taken "
                f"for {hsv_range.colour}; narrow it with --roi or recalibrate {other.colour}")
    return warnings


def _circular_mean(hues: np.ndarray) -> float:
    """The mean of hues as angles (179 and 1 average to 0, not 90), in 0..180."""
    angles = hues * (2 * np.pi / HUE_LEVELS)
    mean = np.arctan2(np.sin(angles).mean(), np.cos(angles).mean()) * HUE_LEVELS / (2 * np.pi)
    return float(mean % HUE_LEVELS)


def _hue_range(hues: np.ndarray, mean: float, trim_percent: float, margin: int) -> tuple[int, int]:
    """The trimmed spread of the hues around their circular mean, widened by ``margin``."""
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
        PermissionError: the file is read-only (the rename of an atomic write would
            replace it all the same).
    """
    path = Path(path)
    Fields.read_mapping(path)
    # The mode bits too: for root, os.access says any file is writable.
    if not path.stat().st_mode & (stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH) or not os.access(path, os.W_OK):
        raise PermissionError(errno.EACCES, "the file is read-only; make it writable to change it", str(path))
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
