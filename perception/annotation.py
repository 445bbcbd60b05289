"""Drawing detections onto a copy of a frame, for a person tuning perception."""
from __future__ import annotations

from collections.abc import Iterable

import cv2
import numpy as np

from bt_executor.perception.aruco_tags import TagDetection
from bt_executor.perception.bgr_image import require_bgr_image
from bt_executor.perception.colour_blobs import TubeDetection

_BOX_COLOURS = {"pink": (180, 105, 255), "green": (60, 220, 60), "blue": (255, 150, 40)}
_TAG_COLOUR = (0, 230, 255)


def draw_detections(
    image_bgr: np.ndarray, tubes: Iterable[TubeDetection], tags: Iterable[TagDetection]
) -> np.ndarray:
    """Returns a copy of the frame with a box and label per tube and an outline and label per tag.

    Args:
        image_bgr: the frame the detections came from.
        tubes: tube detections (``detect_tubes``).
        tags: tag detections (``detect_tags``).

    Returns:
        The annotated BGR copy; the input is not changed.
    """
    canvas = require_bgr_image(image_bgr).copy()
    scale = max(0.35, canvas.shape[1] / 900.0)
    for tube in tubes:
        x, y, w, h = tube.bbox
        colour = _BOX_COLOURS.get(tube.colour, (255, 255, 255))
        cv2.rectangle(canvas, (x, y), (x + w - 1, y + h - 1), colour, 1)
        _label(canvas, f"{tube.colour} {tube.bearing_rad:+.2f}rad", (x, max(y - 3, 8)), colour, scale)
    for tag in tags:
        cv2.polylines(canvas, [np.round(tag.corners).astype(np.int32)], True, _TAG_COLOUR, 1, cv2.LINE_AA)
        top = int(np.min(tag.corners[:, 1]))
        left = int(np.min(tag.corners[:, 0]))
        _label(canvas, f"id {tag.tag_id} {tag.distance_m:.2f}m", (left, max(top - 3, 8)), _TAG_COLOUR, scale)
    return canvas


def _label(canvas: np.ndarray, text: str, origin: tuple[int, int], colour: tuple[int, int, int], scale: float) -> None:
    # A dark outline keeps the label readable on white walls and dark floors alike.
    cv2.putText(canvas, text, origin, cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), 3, cv2.LINE_AA)
    cv2.putText(canvas, text, origin, cv2.FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv2.LINE_AA)
