"""Colour segmentation of the pink, green and blue tubes.

Each colour is a box in HSV (OpenCV scale: hue 0..180, saturation and value
0..255) read from ``config/perception.yaml``. A hue range whose low end is above
its high end wraps through 180/0, as a pink that leans towards red needs. All
three colours are classified in one pass of lookup tables; each colour's mask is
cleaned by a morphological opening (speckles, JPEG colour fringes) and closing
(small holes), the halves of a near tube split by its highlight are joined, so are
the pieces of a thing a nearer thing of another colour splits (a folder lying behind
a tube), and blobs under a minimum share of the frame are dropped.
"""
from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from bt_executor.perception.bgr_image import require_bgr_image
from bt_executor.perception.camera_model import bearing_from_pixel
from bt_executor.perception.config_fields import Fields

TUBE_COLOURS: tuple[str, ...] = ("pink", "green", "blue")
# A specular highlight splitting a near tube's mask spans at most this share of the
# tube's width; two tubes standing closer than that are taken for one.
HIGHLIGHT_GAP_SHARE = 0.3
# Two pieces of one colour either side of a nearer blob of another colour are one thing
# when their rows overlap by at least this share of the rows either spans: a folder's
# pieces behind a tube do, while a tube and a flat thing of its colour beside it differ
# in rows (a tube reaches the horizon, a thing lying on the floor stays below it).
OCCLUDED_ROWS_SHARE = 0.5
# A blob too wide to stand whose tallest columns, each filled over at least this share
# of its rows, form one run at most half its width is a standing tube joined to a flat
# thing of its colour lying behind or beside it (randomized seed 3640: a tube that had
# slipped out of the gripper merged with the pink decoy behind it into one 65x117 px
# blob, so the re-centre on it never saw it standing, and the next grasp struck it).
# The run is taken as the tube and the columns either side as the rest: a tube lying
# across the view fills every column over about as many rows, one seen along its
# length fills none over most of the blob's rows. Only a blob under SPLIT_BELOW_ASPECT
# times as tall as wide is split (a tube, 25 cm by 4.5 cm, shows over 5 times): a far
# tube's blob blurred wider at its foot (about 17x37 px) is no tube and a piece apart.
STANDING_CORE_ROWS_SHARE = 0.7
SPLIT_BELOW_ASPECT = 2.0


@dataclass(frozen=True)
class HsvRange:
    """The HSV box of one colour; ``hue`` with low > high wraps through 180/0.

    Args:
        colour: 'pink', 'green' or 'blue'.
        hue: (low, high), inclusive, each in 0..180.
        saturation: (low, high), inclusive, each in 0..255.
        value: (low, high), inclusive, each in 0..255.
    """

    colour: str
    hue: tuple[int, int]
    saturation: tuple[int, int]
    value: tuple[int, int]

    @property
    def hue_wraps(self) -> bool:
        """True when the hue range runs through 180 back to 0."""
        return self.hue[0] > self.hue[1]

    def contains_hue(self, hue: np.ndarray) -> np.ndarray:
        """Returns a boolean array: which of the OpenCV hues ``hue`` fall in the range."""
        low, high = self.hue
        if self.hue_wraps:
            return (hue >= low) | (hue <= high)
        return (hue >= low) & (hue <= high)


@dataclass(frozen=True)
class HsvConfig:
    """Colour ranges and blob clean-up for ``detect_tubes``.

    Args:
        ranges: one ``HsvRange`` per tube colour.
        open_kernel_px: side of the opening's elliptical kernel (1 disables it).
        close_kernel_px: side of the closing's elliptical kernel (1 disables it).
        min_area_fraction: blobs covering less of the frame than this are not tubes.
    """

    ranges: tuple[HsvRange, ...]
    open_kernel_px: int
    close_kernel_px: int
    min_area_fraction: float

    def range_for(self, colour: str) -> HsvRange:
        """Returns the range of ``colour``; KeyError if it has none."""
        for hsv_range in self.ranges:
            if hsv_range.colour == colour:
                return hsv_range
        raise KeyError(colour)


@dataclass(frozen=True)
class TubeDetection:
    """One coloured blob taken for a tube.

    Args:
        colour: 'pink', 'green' or 'blue'.
        cx: centroid column, pixels.
        cy: centroid row, pixels.
        area: blob size, pixels.
        bbox: (x, y, w, h) of the blob, pixels.
        bearing_rad: bearing of the centroid, positive to the left.
    """

    colour: str
    cx: float
    cy: float
    area: float
    bbox: tuple[int, int, int, int]
    bearing_rad: float


def load_hsv_config(path: Path | str) -> HsvConfig:
    """Reads the ``colours`` and ``blobs`` sections of a perception YAML file.

    Args:
        path: the YAML file (``config/perception.yaml`` or a user's copy).

    Returns:
        The checked configuration.

    Raises:
        PerceptionConfigError: naming the file and key, for a missing file, an unknown
            or missing colour, a hue outside 0..180 or a saturation/value outside 0..255.
    """
    return hsv_config_from_fields(Fields.load(path))


def hsv_config_from_fields(top: Fields) -> HsvConfig:
    """Builds an ``HsvConfig`` from the top level of an already read file."""
    colours = top.section("colours")
    colours.reject_unknown(TUBE_COLOURS, what="colour")
    ranges = []
    for colour in TUBE_COLOURS:
        if colour not in colours.keys():
            raise colours.error(colour, f"missing; every tube colour needs a range ({', '.join(TUBE_COLOURS)})")
        entry = colours.section(colour)
        entry.reject_unknown(("hue", "saturation", "value"))
        saturation = entry.integer_pair("saturation", 0, 255)
        value = entry.integer_pair("value", 0, 255)
        for key, (low, high) in (("saturation", saturation), ("value", value)):
            if low > high:
                raise entry.error(key, f"low {low} is above high {high}")
        ranges.append(HsvRange(colour, entry.integer_pair("hue", 0, 180), saturation, value))
    blobs = top.section("blobs")
    blobs.reject_unknown(("open_kernel_px", "close_kernel_px", "min_area_fraction"))
    return HsvConfig(
        ranges=tuple(ranges),
        open_kernel_px=blobs.integer("open_kernel_px", 1, 31),
        close_kernel_px=blobs.integer("close_kernel_px", 1, 31),
        min_area_fraction=blobs.number("min_area_fraction", 0.0, 1.0),
    )


def detect_tubes(image_bgr: np.ndarray, camera_matrix: np.ndarray, config: HsvConfig) -> list[TubeDetection]:
    """Finds the blobs of the tube colours in a frame.

    Blobs of one colour standing side by side with the same top and bottom (to a
    tenth of their height), a gap under ``HIGHLIGHT_GAP_SHARE`` of their joint
    width, and each at least as wide as the closing kernel are taken as one near
    tube split by a specular highlight too wide for the closing to bridge. Blobs of
    one colour whose rows overlap (``OCCLUDED_ROWS_SHARE``) on either side of a blob
    of another colour that fills the gap between them are taken as one thing it
    hides the middle of: a tube cannot, the pieces of a folder behind it would each
    look like a standing tube. A blob too wide to stand that holds a standing tube's
    run of full columns is split into that run and the pieces either side
    (``STANDING_CORE_ROWS_SHARE``).

    Args:
        image_bgr: HxWx3 uint8 BGR image.
        camera_matrix: 3x3 intrinsics, for the bearings.
        config: colour ranges and clean-up (``load_hsv_config``).

    Returns:
        Every blob covering at least ``config.min_area_fraction`` of the frame, largest first.
    """
    classes = _classify(image_bgr, config)
    min_area = config.min_area_fraction * classes.shape[0] * classes.shape[1]
    masks = [_clean_mask(classes, index, config) for index in range(len(config.ranges))]
    per_colour = [_joined(_blobs(mask), lambda a, b: a.beside(b, config.close_kernel_px)) for mask in masks]
    # An occluder's blurred edge, of neither colour, is about as wide as the closing bridges.
    slack = config.close_kernel_px
    found = []
    for index, hsv_range in enumerate(config.ranges):
        nearer = [blob for other, blobs in enumerate(per_colour) if other != index for blob in blobs]
        joined = _joined(per_colour[index], lambda a, b: any(a.hidden_apart_by(b, c, slack) for c in nearer))
        for blob in (piece for whole in joined for piece in _standing_core_apart(whole, masks[index])):
            if blob.area < min_area:
                continue
            cx, cy = blob.centroid
            found.append(
                TubeDetection(hsv_range.colour, cx, cy, blob.area, blob.bbox, bearing_from_pixel(cx, camera_matrix))
            )
    found.sort(key=lambda detection: detection.area, reverse=True)
    return found


@functools.lru_cache(maxsize=16)
def _lookup_tables(ranges: tuple[HsvRange, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One 256-entry table per HSV channel whose bit ``k`` says 'inside colour k's range'.

    ANDing the three looked-up planes classifies every pixel for all colours at
    once, which is cheaper than one ``inRange`` per colour and wrap.
    """
    levels = np.arange(256)
    tables = [np.zeros(256, np.uint8) for _ in range(3)]
    for index, hsv_range in enumerate(ranges):
        bit = np.uint8(1 << index)
        tables[0][hsv_range.contains_hue(levels)] |= bit
        for table, (low, high) in ((tables[1], hsv_range.saturation), (tables[2], hsv_range.value)):
            table[(levels >= low) & (levels <= high)] |= bit
    return tables[0], tables[1], tables[2]


@functools.lru_cache(maxsize=16)
def _kernel(size: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))


def _classify(image_bgr: np.ndarray, config: HsvConfig) -> np.ndarray:
    """Returns an HxW uint8 image whose bit ``k`` is set where colour ``k``'s range holds."""
    require_bgr_image(image_bgr)
    hue, saturation, value = cv2.split(cv2.cvtColor(image_bgr, cv2.COLOR_BGR2HSV))
    hue_table, saturation_table, value_table = _lookup_tables(config.ranges)
    return cv2.bitwise_and(
        cv2.bitwise_and(cv2.LUT(hue, hue_table), cv2.LUT(saturation, saturation_table)),
        cv2.LUT(value, value_table),
    )


@dataclass(frozen=True)
class _Mask:
    """A colour's cleaned mask over the crop at ``offset`` (x, y) of the frame."""

    pixels: np.ndarray
    offset: tuple[int, int]


def _clean_mask(classes: np.ndarray, index: int, config: HsvConfig) -> _Mask | None:
    """The cleaned mask of colour ``index`` within the box around its pixels, or
    ``None`` without any.

    The clean-up runs on that box grown by the larger kernel, which gives what it
    would give on the whole frame (the mask is empty outside the box) at a fraction
    of the cost: a tube covers a few percent of a frame.
    """
    mask = np.bitwise_and(classes, np.uint8(1 << index))
    x, y, w, h = cv2.boundingRect(mask)
    if w == 0:
        return None
    pad = max(config.open_kernel_px, config.close_kernel_px)
    x0, y0 = max(x - pad, 0), max(y - pad, 0)
    x1, y1 = min(x + w + pad, mask.shape[1]), min(y + h + pad, mask.shape[0])
    mask = mask[y0:y1, x0:x1]
    if config.open_kernel_px > 1:
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, _kernel(config.open_kernel_px))
    if config.close_kernel_px > 1:
        mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, _kernel(config.close_kernel_px))
    return _Mask(mask, (x0, y0))


def _blobs(mask: _Mask | None) -> list[_Blob]:
    """The connected components of a cleaned mask."""
    if mask is None:
        return []
    count, _labels, stats, centroids = cv2.connectedComponentsWithStats(mask.pixels, connectivity=8)
    return [_Blob.of(stats[label], centroids[label], mask.offset) for label in range(1, count)]


def _standing_core_apart(blob: _Blob, mask: _Mask) -> list[_Blob]:
    """``blob``, or, when it is too wide to stand, a standing tube's run of columns and
    the pieces either side of it (``STANDING_CORE_ROWS_SHARE``), each as its own blob."""
    x0, y0, x1, y1 = blob.box
    if y1 - y0 >= SPLIT_BELOW_ASPECT * (x1 - x0):
        return [blob]
    ox, oy = mask.offset
    pixels = mask.pixels[y0 - oy:y1 - oy, x0 - ox:x1 - ox] > 0
    filled = pixels.sum(axis=0)
    tall = np.flatnonzero(filled >= STANDING_CORE_ROWS_SHARE * (y1 - y0))
    if len(tall) == 0 or tall[-1] - tall[0] + 1 != len(tall) or 2 * len(tall) > x1 - x0:
        return [blob]
    first, last = int(tall[0]), int(tall[-1])
    pieces = (slice(0, first), slice(first, last + 1), slice(last + 1, x1 - x0))
    return [piece for columns in pieces if (piece := _Blob.of_pixels(pixels[:, columns], (x0 + columns.start, y0)))]


@dataclass(frozen=True)
class _Blob:
    """A connected component: pixel count, area-weighted centroid and box (x0, y0, x1, y1), ends exclusive."""

    area: float
    centroid: tuple[float, float]
    box: tuple[int, int, int, int]

    @classmethod
    def of(cls, stats_row: np.ndarray, centroid: np.ndarray, offset: tuple[int, int]) -> _Blob:
        """The blob of one ``connectedComponentsWithStats`` row, found in a crop at ``offset``."""
        x, y, w, h, area = (int(v) for v in stats_row[:5])
        x, y = x + offset[0], y + offset[1]
        centre = (float(centroid[0]) + offset[0], float(centroid[1]) + offset[1])
        return cls(float(area), centre, (x, y, x + w, y + h))

    @classmethod
    def of_pixels(cls, pixels: np.ndarray, offset: tuple[int, int]) -> _Blob | None:
        """The blob of a boolean crop's set pixels (at ``offset`` in the frame), or ``None``."""
        rows, columns = np.nonzero(pixels)
        if len(rows) == 0:
            return None
        x, y = offset
        centre = (float(columns.mean()) + x, float(rows.mean()) + y)
        return cls(float(len(rows)), centre, (int(columns.min()) + x, int(rows.min()) + y,
                                              int(columns.max()) + x + 1, int(rows.max()) + y + 1))

    @property
    def bbox(self) -> tuple[int, int, int, int]:
        x0, y0, x1, y1 = self.box
        return x0, y0, x1 - x0, y1 - y0

    def beside(self, other: _Blob, min_width: int) -> bool:
        """True when the two blobs look like the halves of one upright tube: each at
        least ``min_width`` wide (a narrower tube's highlight is bridged by the closing)."""
        ax0, ay0, ax1, ay1 = self.box
        bx0, by0, bx1, by1 = other.box
        if min(ax1 - ax0, bx1 - bx0) < min_width:
            return False
        tolerance = 0.1 * max(ay1 - ay0, by1 - by0)
        same_rows = abs(ay0 - by0) <= tolerance and abs(ay1 - by1) <= tolerance
        gap = max(ax0, bx0) - min(ax1, bx1)
        return same_rows and gap <= HIGHLIGHT_GAP_SHARE * (max(ax1, bx1) - min(ax0, bx0))

    def hidden_apart_by(self, other: _Blob, occluder: _Blob, slack: int) -> bool:
        """True when this blob and ``other`` (of one colour) look like the two sides of one
        thing ``occluder`` hides the middle of: it fills the columns between them (to
        ``slack`` pixels, a blurred edge of neither colour) over the rows they share."""
        left, right = (self, other) if self.box[0] <= other.box[0] else (other, self)
        if right.box[0] < left.box[2]:
            return False
        top, bottom = max(left.box[1], right.box[1]), min(left.box[3], right.box[3])
        rows = max(left.box[3], right.box[3]) - min(left.box[1], right.box[1])
        if bottom - top < OCCLUDED_ROWS_SHARE * rows:
            return False
        ox0, oy0, ox1, oy1 = occluder.box
        return ox0 <= left.box[2] + slack and ox1 >= right.box[0] - slack and oy0 <= top + slack \
            and oy1 >= bottom - slack

    def joined(self, other: _Blob) -> _Blob:
        area = self.area + other.area
        centroid = tuple((a * self.area + b * other.area) / area for a, b in zip(self.centroid, other.centroid))
        box = (min(self.box[0], other.box[0]), min(self.box[1], other.box[1]),
               max(self.box[2], other.box[2]), max(self.box[3], other.box[3]))
        return _Blob(area, centroid, box)


def _joined(blobs: list[_Blob], together: Callable[[_Blob, _Blob], bool]) -> list[_Blob]:
    """Joins blobs pairwise until no two are ``together`` (a handful per frame)."""
    blobs = list(blobs)
    joined = True
    while joined:
        joined = False
        for i in range(len(blobs)):
            for j in range(i + 1, len(blobs)):
                if together(blobs[i], blobs[j]):
                    blobs[i] = blobs[i].joined(blobs.pop(j))
                    joined = True
                    break
            if joined:
                break
    return blobs
