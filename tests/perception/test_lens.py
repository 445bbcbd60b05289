"""Lens correction: a frame through a distorting lens is made pinhole again, so what is
detected in it sits where a pinhole camera with the same K would show it."""
import cv2
import numpy as np
import pytest

from bt_executor.perception.lens import LensCorrection

K = np.array([[196.8, 0.0, 123.9], [0.0, 196.8, 127.1], [0.0, 0.0, 1.0]])
BARREL = (-0.1, 0.03, 0.0, 0.0, 0.0)
DOTS = [(20.0, 20.0), (230.0, 25.0), (125.0, 125.0), (30.0, 225.0), (225.0, 230.0)]


def _pinhole_dots() -> np.ndarray:
    image = np.full((250, 250, 3), 255, np.uint8)
    for u, v in DOTS:
        cv2.circle(image, (int(u), int(v)), 4, (0, 0, 0), -1)
    return image


def _through_the_lens(image: np.ndarray, distortion) -> np.ndarray:
    """What a lens with ``distortion`` makes of a pinhole picture (each lens pixel
    looks up the pinhole pixel of its ray)."""
    columns, rows = np.meshgrid(np.arange(250.0), np.arange(250.0))
    pixels = np.stack((columns.ravel(), rows.ravel()), axis=1).reshape(-1, 1, 2)
    pinhole = cv2.undistortPoints(pixels, K, np.array(distortion), P=K).reshape(250, 250, 2).astype(np.float32)
    return cv2.remap(image, pinhole[..., 0], pinhole[..., 1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)


def _dot_centres(image: np.ndarray) -> list[tuple[float, float]]:
    count, _labels, _stats, centres = cv2.connectedComponentsWithStats((image[..., 0] < 128).astype(np.uint8))
    return sorted(map(tuple, centres[1:count]), key=lambda c: (round(c[1] / 60), c[0]))


def test_a_distorted_frame_is_corrected_to_where_a_pinhole_camera_shows_each_dot():
    seen = _through_the_lens(_pinhole_dots(), BARREL)

    corrected = LensCorrection().correct(seen, K, BARREL)

    expected = sorted(DOTS, key=lambda c: (round(c[1] / 60), c[0]))
    raw_error = max(np.hypot(u - x, v - y) for (u, v), (x, y) in zip(_dot_centres(seen), expected))
    corrected_error = max(np.hypot(u - x, v - y) for (u, v), (x, y) in zip(_dot_centres(corrected), expected))
    assert raw_error > 3.0  # the corners' dots moved in
    assert corrected_error < 0.7


def test_a_frame_without_distortion_is_passed_through_untouched():
    image = _pinhole_dots()

    assert LensCorrection().correct(image, K, ()) is image
    assert LensCorrection().correct(image, K, (0.0,) * 5) is image


def test_a_new_calibration_is_used_as_soon_as_it_comes():
    lens, image = LensCorrection(), _pinhole_dots()
    mild = lens.correct(image, K, (-0.02, 0.0, 0.0, 0.0, 0.0))

    strong = lens.correct(image, K, (-0.2, 0.0, 0.0, 0.0, 0.0))

    assert np.abs(strong.astype(int) - mild.astype(int)).sum() > 0
    assert pytest.approx(_dot_centres(strong)[2], abs=0.5) == _dot_centres(image)[2]  # the centre stays put
