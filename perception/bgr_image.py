"""The one check every detector makes on its input image."""
from __future__ import annotations

import numpy as np


def require_bgr_image(image: np.ndarray) -> np.ndarray:
    """Returns ``image`` if it is an HxWx3 uint8 array, else raises a ValueError saying what it is.

    Args:
        image: the candidate BGR image.

    Returns:
        The same array, for chaining.
    """
    if not isinstance(image, np.ndarray):
        raise ValueError(f"expected a BGR image as a numpy array, got {type(image).__name__}")
    if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3 or image.size == 0:
        raise ValueError(f"expected an HxWx3 uint8 BGR image, got shape {image.shape} of {image.dtype}")
    return image
