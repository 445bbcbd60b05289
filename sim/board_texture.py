"""The picture on a tag board's face: white board, the real ``DICT_4X4_50`` marker bitmap
from cv2.aruco with a white quiet zone around it, optionally partly covered."""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from bt_executor.sim.config import SimTagConfig

_MARKER_CELLS = 6  # 4x4 data bits plus a one-cell black border on each side
_PIXELS_PER_CELL = 14


@dataclass(frozen=True)
class BoardTexture:
    """A board face image (row 0 at the board's top edge) and its scale."""

    image: np.ndarray
    pixels_per_metre: float


def board_texture(tag_id: int, tags: SimTagConfig, cover_fraction: float = 0.0,
                  cover_bgr: tuple[int, int, int] = (0, 0, 0)) -> BoardTexture:
    """Draws a board face.

    Args:
        tag_id: marker id in ``DICT_4X4_50``.
        tags: board and marker geometry.
        cover_fraction: share of the marker's width hidden under a sheet (0 = none).
        cover_bgr: the sheet's colour.

    Returns:
        The face texture, BGR.
    """
    marker_px = _MARKER_CELLS * _PIXELS_PER_CELL
    ppm = marker_px / tags.marker_side
    width = int(round(tags.board_width * ppm))
    height = int(round(tags.board_height * ppm))
    image = np.empty((height, width, 3), dtype=np.uint8)
    image[:] = tags.board_bgr
    dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50)
    marker = _marker_bitmap(dictionary, tag_id, marker_px)
    top = int(round((tags.board_height - tags.marker_centre_height - tags.marker_side / 2.0) * ppm))
    left = (width - marker_px) // 2
    image[top:top + marker_px, left:left + marker_px] = marker[:, :, None]
    if cover_fraction > 0.0:
        covered = int(round(marker_px * cover_fraction))
        margin = _PIXELS_PER_CELL
        image[top - margin:top + marker_px + margin, left - margin:left + covered] = cover_bgr
    return BoardTexture(image=image, pixels_per_metre=ppm)


def _marker_bitmap(dictionary, tag_id: int, side_px: int) -> np.ndarray:
    """The marker's real bitmap; OpenCV 4.7 renamed ``drawMarker`` (Ubuntu 24.04 ships 4.6)."""
    if hasattr(cv2.aruco, "generateImageMarker"):
        return cv2.aruco.generateImageMarker(dictionary, tag_id, side_px, borderBits=1)
    return cv2.aruco.drawMarker(dictionary, tag_id, side_px, borderBits=1)
