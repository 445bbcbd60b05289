"""CompressedImage bytes decode to BGR frames; bytes that are not a whole JPEG or PNG
raise an ImageDecodeError that names where they came from; raw Image pixels in any
colour channel order become BGR too."""
from __future__ import annotations

import array

import cv2
import numpy as np
import pytest

from bt_executor.perception.image_decode import ImageDecodeError, decode_compressed, decode_raw


@pytest.fixture()
def picture() -> np.ndarray:
    rng = np.random.default_rng(1)
    image = np.zeros((60, 80, 3), np.uint8)
    image[:, :40] = (200, 30, 10)
    image[:, 40:] = (10, 200, 240)
    return cv2.GaussianBlur(image, (5, 5), 0) + rng.integers(0, 3, image.shape, dtype=np.uint8)


def _encoded(image: np.ndarray, extension: str, *params: int) -> bytes:
    ok, data = cv2.imencode(extension, image, list(params))
    assert ok
    return data.tobytes()


def test_png_decodes_to_the_exact_pixels(picture):
    assert np.array_equal(decode_compressed(_encoded(picture, ".png")), picture)


def test_jpeg_decodes_to_nearly_the_same_pixels(picture):
    decoded = decode_compressed(_encoded(picture, ".jpg", cv2.IMWRITE_JPEG_QUALITY, 90))
    assert decoded.shape == picture.shape and decoded.dtype == np.uint8
    assert np.abs(decoded.astype(int) - picture.astype(int)).mean() < 4.0


def test_message_data_as_bytearray_or_array_decodes_like_bytes(picture):
    data = _encoded(picture, ".png")
    assert np.array_equal(decode_compressed(bytearray(data)), picture)
    assert np.array_equal(decode_compressed(array.array("B", data)), picture)


def test_a_grey_png_comes_out_with_three_channels():
    grey = np.tile(np.arange(0, 250, 5, dtype=np.uint8), (10, 1))
    decoded = decode_compressed(_encoded(grey, ".png"))
    assert decoded.shape == (10, 50, 3)
    assert np.array_equal(decoded[..., 0], grey) and np.array_equal(decoded[..., 2], grey)


def test_a_cut_off_jpeg_is_an_error_naming_the_topic(picture):
    data = _encoded(picture, ".jpg")
    with pytest.raises(ImageDecodeError, match=r"^/tb09/oakd/rgb/preview/image_raw/compressed: truncated JPEG"):
        decode_compressed(data[: len(data) // 2], source="/tb09/oakd/rgb/preview/image_raw/compressed")


def test_a_cut_off_png_is_an_error_naming_the_file(picture):
    data = _encoded(picture, ".png")
    with pytest.raises(ImageDecodeError, match=r"^frame_0007\.png: corrupt image data"):
        decode_compressed(data[:200], source="frame_0007.png")


def test_empty_data_is_an_error():
    with pytest.raises(ImageDecodeError, match="empty compressed image"):
        decode_compressed(b"", source="camera")


def test_data_that_is_neither_jpeg_nor_png_is_an_error_saying_so():
    with pytest.raises(ImageDecodeError, match="not a JPEG or PNG image"):
        decode_compressed(b"GIF89a" + bytes(100), source="camera")


def test_a_jpeg_with_a_garbled_header_is_an_error(picture):
    data = bytearray(_encoded(picture, ".jpg"))
    data[3:200] = bytes(197)
    with pytest.raises(ImageDecodeError, match="corrupt image data"):
        decode_compressed(bytes(data), source="camera")


def _gradient() -> np.ndarray:
    image = np.zeros((4, 5, 3), np.uint8)
    image[..., 0] = np.arange(5) * 40        # blue grows to the right
    image[..., 2] = np.arange(4)[:, None] * 60  # red grows downwards
    return image


@pytest.mark.parametrize("encoding, convert", [("bgr8", None), ("rgb8", cv2.COLOR_BGR2RGB),
                                               ("bgra8", cv2.COLOR_BGR2BGRA), ("rgba8", cv2.COLOR_BGR2RGBA)])
def test_a_raw_colour_image_becomes_bgr_whatever_its_channel_order(encoding, convert):
    bgr = _gradient()
    pixels = bgr if convert is None else cv2.cvtColor(bgr, convert)
    step = 5 * pixels.shape[2]
    assert np.array_equal(decode_raw(pixels.tobytes(), 5, 4, step, encoding), bgr)


def test_padded_rows_of_a_raw_image_are_cut_off():
    bgr = _gradient()
    padded = np.zeros((4, 20), np.uint8)
    padded[:, :15] = bgr.reshape(4, 15)
    assert np.array_equal(decode_raw(padded.tobytes(), 5, 4, 20, "bgr8"), bgr)


@pytest.mark.parametrize("data, encoding, problem", [
    (bytes(60), "mono16", "raw encoding 'mono16' is not one of bgr8"),
    (bytes(59), "bgr8", "59 bytes do not hold a 5x4 bgr8 image with 15 bytes per row"),
])
def test_a_raw_image_in_another_encoding_or_too_short_is_refused_naming_its_source(data, encoding, problem):
    with pytest.raises(ImageDecodeError, match=f"/tb09/camera: {problem}"):
        decode_raw(data, 5, 4, 15, encoding, source="/tb09/camera")
