"""Decoding ``sensor_msgs/CompressedImage`` data (JPEG or PNG) without cv_bridge."""
from __future__ import annotations

import cv2
import numpy as np

_JPEG_START = b"\xff\xd8\xff"
_JPEG_END = b"\xff\xd9"
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


class ImageDecodeError(ValueError):
    """Compressed image data that is not a whole JPEG or PNG; the message names its source."""


def decode_compressed(data: bytes, source: str = "image") -> np.ndarray:
    """Returns the BGR image held in JPEG or PNG bytes.

    Args:
        data: the ``CompressedImage.data`` bytes (any bytes-like object).
        source: what the bytes came from (a topic or a file), for the error message.

    Returns:
        HxWx3 uint8 BGR image (grey and 16-bit images are converted).

    Raises:
        ImageDecodeError: empty, not JPEG or PNG, truncated or corrupt data.
    """
    raw = bytes(data)
    if not raw:
        raise ImageDecodeError(f"{source}: empty compressed image")
    if raw.startswith(_JPEG_START):
        # libjpeg decodes a cut-off JPEG into a half-grey frame with only a warning;
        # a frame without its end marker is treated as corrupt instead.
        if not raw.rstrip(b"\x00").endswith(_JPEG_END):
            raise ImageDecodeError(f"{source}: truncated JPEG ({len(raw)} bytes, no end-of-image marker)")
    elif not raw.startswith(_PNG_SIGNATURE):
        raise ImageDecodeError(f"{source}: not a JPEG or PNG image (starts with {raw[:4].hex(' ')})")
    image = cv2.imdecode(np.frombuffer(raw, dtype=np.uint8), cv2.IMREAD_COLOR)
    if image is None:
        raise ImageDecodeError(f"{source}: corrupt image data ({len(raw)} bytes could not be decoded)")
    return image
