"""Pixels become ROS bearings: zero on the optical axis, positive to the left,
half the field of view at the image's edges."""
from __future__ import annotations

import math

import numpy as np
import pytest

from bt_executor.perception.camera_model import bearing_from_pixel, camera_matrix_from_fov


def test_a_camera_matrix_has_the_focal_length_of_its_field_of_view_and_a_centred_principal_point():
    k = camera_matrix_from_fov(250, 250, math.radians(90))
    assert k[0, 0] == pytest.approx(125.0)
    assert k[1, 1] == pytest.approx(125.0)
    assert (k[0, 2], k[1, 2]) == (124.5, 124.5)
    assert k[2].tolist() == [0.0, 0.0, 1.0]


def test_the_principal_point_has_bearing_zero_and_the_left_edge_is_positive():
    k = camera_matrix_from_fov(640, 480, math.radians(69))
    assert bearing_from_pixel(k[0, 2], k) == 0.0
    assert bearing_from_pixel(0.0, k) > 0.0
    assert bearing_from_pixel(639.0, k) < 0.0


def test_the_outer_edges_of_the_frame_are_half_the_field_of_view_away():
    fov = math.radians(69)
    k = camera_matrix_from_fov(250, 250, fov)
    # The left edge of pixel 0 is at u = -0.5.
    assert bearing_from_pixel(-0.5, k) == pytest.approx(fov / 2)
    assert bearing_from_pixel(249.5, k) == pytest.approx(-fov / 2)


def test_bearing_follows_a_point_projected_through_the_same_camera():
    k = camera_matrix_from_fov(250, 250, math.radians(69))
    for bearing in np.linspace(-0.5, 0.5, 11):
        point = np.array([-math.sin(bearing), 0.0, math.cos(bearing)])  # x right, z forward
        u = k[0, 0] * point[0] / point[2] + k[0, 2]
        assert bearing_from_pixel(u, k) == pytest.approx(bearing, abs=1e-12)


@pytest.mark.parametrize("width, height, fov", [(0, 250, 1.0), (250, -1, 1.0), (250, 250, 0.0), (250, 250, math.pi)])
def test_impossible_cameras_are_refused(width, height, fov):
    with pytest.raises(ValueError):
        camera_matrix_from_fov(width, height, fov)
