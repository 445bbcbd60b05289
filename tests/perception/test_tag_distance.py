"""A tag's distance is a number whenever the tag is kept: solvePnP's IPPE gives NaN for
a square seen exactly head-on, as a rendered frame can show one (nominal seed 2530 with
all faults; the approach then steered by NaN and the mission stopped with a traceback)."""
import math

import numpy as np
import pytest

from bt_executor.perception.aruco_tags import _distance_by_pnp

# The corners (after the edge offset) and the camera of that frame.
HEAD_ON = np.array([[109.5, 93.5], [140.5, 93.5], [140.5, 124.5], [109.5, 124.5]])
CAMERA = np.array([[182.71199338476276, 0.0, 125.0], [0.0, 182.71199338476276, 125.0], [0.0, 0.0, 1.0]])


def test_a_tag_seen_exactly_head_on_has_its_pinhole_distance():
    distance = _distance_by_pnp(HEAD_ON, CAMERA, 0.2)

    # The centre 16 px above the image's: the distance is a little more than f * side / width.
    assert distance is not None and math.isfinite(distance)
    assert distance == pytest.approx(CAMERA[0, 0] * 0.2 / 31.0, rel=0.02)
