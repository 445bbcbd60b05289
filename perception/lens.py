"""Lens distortion: frames made pinhole before anything is detected in them.

A camera's ``camera_info`` gives its distortion with its intrinsics (the TurtleBot 4's
OAK-D preview publishes ``rational_polynomial``, eight coefficients). Every later step
(bearings from columns, a tube's foot row, a tag's PnP distance) assumes a pinhole
camera with K, so each frame is undistorted once, onto the same K, by a per-pixel map
computed once per calibration.
"""
from __future__ import annotations

import cv2
import numpy as np

# The models whose coefficients OpenCV's pinhole distortion takes as they are.
SUPPORTED_MODELS = ("plumb_bob", "rational_polynomial")
# OpenCV's distortion vectors hold 4, 5, 8, 12 or 14 coefficients.
COEFFICIENT_COUNTS = (4, 5, 8, 12, 14)


class LensCorrection:
    """Undistorts frames onto their own camera matrix, keeping the maps of the last
    calibration seen (a camera's calibration does not change between frames)."""

    def __init__(self) -> None:
        self._key: tuple | None = None
        self._maps: tuple[np.ndarray, np.ndarray] | None = None

    def correct(self, image: np.ndarray, camera_matrix: np.ndarray, distortion: tuple[float, ...]) -> np.ndarray:
        """The frame as a distortion-free camera with ``camera_matrix`` would see it;
        ``image`` itself when ``distortion`` is empty or all zero."""
        if not any(distortion):
            return image
        height, width = image.shape[:2]
        key = (width, height, tuple(np.asarray(camera_matrix, dtype=float).ravel()), tuple(distortion))
        if key != self._key:
            k = np.asarray(camera_matrix, dtype=np.float64)
            self._maps = cv2.initUndistortRectifyMap(k, np.asarray(distortion, dtype=np.float64), None, k,
                                                     (width, height), cv2.CV_16SC2)
            self._key = key
        return cv2.remap(image, self._maps[0], self._maps[1], interpolation=cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_REPLICATE)

