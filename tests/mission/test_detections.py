"""Geometry of detections: standing tubes, a tube's foot on the floor, a tag's spot."""
import math

import pytest

from bt_executor.mission.detections import (
    FrameDetections, TagTarget, TubeTarget, is_standing, sight_target, tag_floor_position, tube_foot_position,
)
from scripted_robot import CAMERA_AHEAD, CAMERA_MATRIX, tag_detection, tube_detection


def _frame(tubes=(), tags=()):
    return FrameDetections(stamp=0.0, tubes=tuple(tubes), tags=tuple(tags), camera_matrix=CAMERA_MATRIX,
                           image_height=250, pose=None)


@pytest.mark.parametrize("x, y", [(1.0, 0.2), (2.0, -0.5), (0.6, 0.0)])
def test_the_foot_of_a_standing_tube_gives_its_floor_position(parameters, x, y):
    tube = tube_detection("green", x, y)
    assert is_standing(tube, parameters.mission.tubes)

    foot = tube_foot_position(tube, _frame([tube]), parameters.geometry.camera)

    assert foot == pytest.approx((x, y), abs=0.03 * x)


def test_a_tube_too_near_for_its_foot_to_show_has_no_floor_position(parameters):
    # The stock camera, 0.06 m behind the centre and 0.24 m up, sees a tube's foot from about 0.30 m.
    tube = tube_detection("green", 0.27, 0.0)
    assert tube_foot_position(tube, _frame([tube]), parameters.geometry.camera) is None


def test_a_lying_tube_is_not_a_target(parameters):
    lying = tube_detection("pink", 1.0, 0.0, standing=False)
    assert not is_standing(lying, parameters.mission.tubes)
    assert sight_target(_frame([lying]), TubeTarget("pink"), parameters.mission.tubes) is None


def test_a_tag_gives_the_spot_on_its_board(parameters):
    tag = tag_detection(3, 1.2, -0.3)

    assert tag_floor_position(tag, _frame(tags=[tag]), parameters.geometry.camera) == pytest.approx((1.2, -0.3), abs=0.01)
    sighting = sight_target(_frame(tags=[tag]), TagTarget(3), parameters.mission.tubes)
    assert sighting.bearing_rad == pytest.approx(math.atan2(-0.3, 1.2 - CAMERA_AHEAD))
    assert sight_target(_frame(tags=[tag]), TagTarget(1), parameters.mission.tubes) is None
