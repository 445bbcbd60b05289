"""Decoding ``sensor_msgs/CompressedImage`` data (JPEG or PNG) and ``sensor_msgs/Image`` pixels without cv_bridge."""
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


# Raw encodings of a colour camera, and the conversion of each to BGR (None: already BGR).
_RAW_COLOUR = {"bgr8": None, "rgb8": cv2.COLOR_RGB2BGR, "bgra8": cv2.COLOR_BGRA2BGR, "rgba8": cv2.COLOR_RGBA2BGR}


def decode_raw(data: bytes, width: int, height: int, step: int, encoding: str, source: str = "image") -> np.ndarray:
    """Returns the BGR image held in a raw ``sensor_msgs/Image``'s fields.

    Args:
        data: the pixel bytes, ``height`` rows of ``step`` bytes (rows may be padded).
        width: pixels per row.
        height: rows.
        step: bytes per row.
        encoding: ``bgr8``, ``rgb8``, ``bgra8`` or ``rgba8``.
        source: what the pixels came from, for the error message.

    Returns:
        HxWx3 uint8 BGR image.

    Raises:
        ImageDecodeError: another encoding, or a size the data does not hold.
    """
    if encoding not in _RAW_COLOUR:
        raise ImageDecodeError(f"{source}: raw encoding {encoding!r} is not one of {', '.join(_RAW_COLOUR)}")
    channels = 4 if encoding.endswith("a8") else 3
    raw = bytes(data)
    if width <= 0 or height <= 0 or step < width * channels or len(raw) < step * height:
        raise ImageDecodeError(f"{source}: {len(raw)} bytes do not hold a {width}x{height} {encoding} image "
                               f"with {step} bytes per row")
    rows = np.frombuffer(raw, dtype=np.uint8, count=step * height).reshape(height, step)
    image = rows[:, :width * channels].reshape(height, width, channels)
    conversion = _RAW_COLOUR[encoding]
    return np.ascontiguousarray(image) if conversion is None else cv2.cvtColor(image, conversion)
