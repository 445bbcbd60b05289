"""Pinhole camera geometry: intrinsics from a field of view, pixels to bearings.

Pixel coordinates follow OpenCV: ``u`` grows to the right, and the centre of the
left-most pixel is at ``u = 0``. Bearings follow ROS: 0 straight ahead along the
optical axis, positive to the left.
"""
from __future__ import annotations

import math

import numpy as np


def camera_matrix_from_fov(width: int, height: int, horizontal_fov_rad: float) -> np.ndarray:
    """Returns the 3x3 intrinsic matrix of an ideal camera with square pixels.

    Args:
        width: image width in pixels.
        height: image height in pixels.
        horizontal_fov_rad: full horizontal field of view, in (0, pi).

    Returns:
        ``K`` with the principal point at the image centre, as ``CameraInfo.k`` holds it.
    """
    if width <= 0 or height <= 0:
        raise ValueError(f"image size must be positive, got {width}x{height}")
    if not 0.0 < horizontal_fov_rad < math.pi:
        raise ValueError(f"horizontal field of view must be in (0, pi) rad, got {horizontal_fov_rad}")
    focal = (width / 2.0) / math.tan(horizontal_fov_rad / 2.0)
    return np.array(
        [[focal, 0.0, (width - 1) / 2.0], [0.0, focal, (height - 1) / 2.0], [0.0, 0.0, 1.0]],
        dtype=np.float64,
    )


def bearing_from_pixel(u: float, camera_matrix: np.ndarray) -> float:
    """Returns the horizontal bearing of image column ``u``.

    Args:
        u: horizontal pixel coordinate (may be fractional).
        camera_matrix: 3x3 intrinsic matrix.

    Returns:
        Radians, positive to the left of the optical axis.
    """
    focal = float(camera_matrix[0, 0])
    centre = float(camera_matrix[0, 2])
    return math.atan2(centre - u, focal)
