"""Geometry of detections: standing tubes, a tube's foot on the floor, a tag's spot."""
import math

import pytest

from bt_executor.mission.detections import (
    FrameDetections, TagTarget, TubeTarget, is_lying, is_standing, sight_target, tag_floor_position, tube_foot_position,
)
from bt_executor.perception.colour_blobs import TubeDetection
from scripted_robot import CAMERA_AHEAD, CAMERA_MATRIX, smeared, tag_detection, tube_detection


def _frame(tubes=(), tags=()):
    return FrameDetections(stamp=0.0, tubes=tuple(tubes), tags=tuple(tags), camera_matrix=CAMERA_MATRIX,
                           image_height=250, pose=None)


@pytest.mark.parametrize("x, y", [(1.0, 0.2), (2.0, -0.5), (0.6, 0.0)])
def test_the_foot_of_a_standing_tube_gives_its_floor_position(parameters, x, y):
    tube = tube_detection("green", x, y)
    assert is_standing(tube, parameters.mission.tubes, _frame([tube]).horizon_row)

    foot = tube_foot_position(tube, _frame([tube]), parameters.geometry.camera)

    assert foot == pytest.approx((x, y), abs=0.03 * x)


def test_a_tube_too_near_for_its_foot_to_show_has_no_floor_position(parameters):
    # The stock camera, 0.06 m behind the centre and 0.24 m up, sees a tube's foot from about 0.30 m.
    tube = tube_detection("green", 0.27, 0.0)
    assert tube_foot_position(tube, _frame([tube]), parameters.geometry.camera) is None


def test_a_lying_tube_is_not_a_target(parameters):
    lying = tube_detection("pink", 1.0, 0.0, standing=False)
    assert not is_standing(lying, parameters.mission.tubes, _frame([lying]).horizon_row)
    assert sight_target(_frame([lying]), TubeTarget("pink"), parameters.mission.tubes) is None


@pytest.mark.parametrize("distance", [0.35, 1.0, 2.5])
def test_a_standing_tube_has_its_top_near_the_horizon_at_any_distance(parameters, distance):
    tube = tube_detection("blue", distance, 0.0)
    assert is_standing(tube, parameters.mission.tubes, _frame([tube]).horizon_row)


def test_a_tall_blob_whose_top_is_far_below_the_horizon_is_not_a_standing_tube(parameters):
    # Randomized seed 3025: the foot of a chair leg, tinted green by the colour cast,
    # 6 px wide and 15 tall, its top 47 px below the horizon and 15 above its bottom.
    leg = TubeDetection("green", 124.0, 179.5, 90.0, (121, 172, 6, 15), -0.02)
    frame = _frame([leg])
    assert leg.bbox[3] >= parameters.mission.tubes.standing_min_aspect * leg.bbox[2]
    assert not is_standing(leg, parameters.mission.tubes, frame.horizon_row)
    assert sight_target(frame, TubeTarget("green"), parameters.mission.tubes) is None


def test_a_standing_tube_smeared_wide_by_a_turn_is_neither_standing_nor_lying(parameters):
    # Randomized seed 3400: turning fast, the green tube showed 21x41 px, its top above
    # the horizon; taken for a lying blob, its near edge blocked the way to it.
    tube = smeared(tube_detection("green", 1.2, 0.0), streak=30)
    tubes, horizon = parameters.mission.tubes, _frame([tube]).horizon_row
    assert tube.bbox[3] < tubes.standing_min_aspect * tube.bbox[2]

    assert not is_standing(tube, tubes, horizon)
    assert not is_lying(tube, tubes, horizon)
    assert is_lying(tube_detection("green", 1.2, 0.0, standing=False), tubes, horizon)


def test_a_tag_gives_the_spot_on_its_board(parameters):
    tag = tag_detection(3, 1.2, -0.3)

    assert tag_floor_position(tag, _frame(tags=[tag]), parameters.geometry.camera) == pytest.approx((1.2, -0.3), abs=0.01)
    sighting = sight_target(_frame(tags=[tag]), TagTarget(3), parameters.mission.tubes)
    assert sighting.bearing_rad == pytest.approx(math.atan2(-0.3, 1.2 - CAMERA_AHEAD))
    assert sight_target(_frame(tags=[tag]), TagTarget(1), parameters.mission.tubes) is None
