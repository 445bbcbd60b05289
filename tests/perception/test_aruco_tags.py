"""ArUco tags of DICT_4X4_50: the accepted ids are found with their corners, centre,
bearing and a solvePnP distance; other ids, patterns in no dictionary and shoes are not."""
from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

import frame_factory as ff
from frame_factory import CAMERA_FOV_RAD
from bt_executor.perception.aruco_tags import TagDetector, detect_tags
from bt_executor.perception.camera_model import bearing_from_pixel

CLEAN = ff.Nuisance(noise_sigma=2.0, jpeg_quality=80)
EVERY_ID = tuple(range(ff.DICTIONARY_SIZE))


@pytest.fixture(scope="session")
def detector(perception_config) -> TagDetector:
    return TagDetector(tuning=perception_config.tags.detector)


# Nearer than about 0.5 m a strongly turned board no longer fits the frame.
POSES = [(0.3, 0), (0.4, 30), (0.6, -60), (1.0, 0), (1.0, -35), (1.5, 60), (2.0, 0), (2.0, 35), (2.0, -60)]


@pytest.mark.parametrize("width, height", [(250, 250), (640, 480)])
@pytest.mark.parametrize("distance, yaw_deg", POSES)
def test_a_tag_is_found_with_its_pose_within_ten_percent(detector, width, height, distance, yaw_deg):
    rng = np.random.default_rng(int(distance * 100) + yaw_deg + width)
    frame = ff.single_tag_frame(2, distance, math.radians(yaw_deg), width, height, CAMERA_FOV_RAD, rng,
                                nuisance=CLEAN)
    (truth,) = frame.tags
    (tag,) = detector.detect(frame.image, frame.camera_matrix, 0.20)
    assert tag.tag_id == 2
    assert tag.distance_m == pytest.approx(distance, rel=0.10)
    assert np.abs(tag.corners - truth.corners).max() < 1.5
    assert math.hypot(tag.cx - truth.centre[0], tag.cy - truth.centre[1]) < 1.0
    assert tag.bearing_rad == pytest.approx(bearing_from_pixel(truth.centre[0], frame.camera_matrix), abs=0.005)


@pytest.mark.parametrize("width, height, fov_rad, seed, least", [
    (640, 480, CAMERA_FOV_RAD, 3, 0.85),
    # 0.81 before the smeared look (issue 13), 0.97 with it.
    (250, 250, math.radians(42.0), 4, 0.92),
])
def test_small_tags_behind_a_motion_streak_are_mostly_found_and_never_misread(detector, width, height, fov_rad, seed,
                                                                              least):
    rng = np.random.default_rng(seed)  # not the seeds the tuning was chosen on (1 and 2)
    found = misread = 0
    for _ in range(100):
        frame = ff.small_blurred_tag_frame(rng, width, height, fov_rad)
        ids = {tag.tag_id for tag in detector.detect(frame.image, frame.camera_matrix, 0.2)}
        found += frame.tags[0].tag_id in ids
        misread += len(ids - {frame.tags[0].tag_id})
    assert found >= least * 100 and misread == 0


def test_a_640x480_frame_is_looked_at_whole_only_in_a_reduced_copy_and_its_streaked_tags_are_still_found(
        perception_config, monkeypatch):
    # Thresholding and tracing every pixel is most of a look's cost: at 640x480 only a
    # copy of half the size is looked at whole, the full-size looks read crops of it.
    looked = TagDetector(tuning=perception_config.tags.detector)
    shapes = []
    for name in ("_detect", "_detect_blurred", "_detect_reduced"):
        def recording(image, look=getattr(looked, name)):
            shapes.append(image.shape)
            return look(image)
        monkeypatch.setattr(looked, name, recording)
    rng = np.random.default_rng(8)  # not a seed the tuning was chosen on
    found = 0
    for _ in range(40):
        frame = ff.small_blurred_tag_frame(rng, 640, 480, CAMERA_FOV_RAD)
        (truth,) = frame.tags
        tags = looked.detect(frame.image, frame.camera_matrix, 0.2)
        assert {tag.tag_id for tag in tags} <= {truth.tag_id}
        for tag in tags:
            found += 1
            assert tag.distance_m == pytest.approx(truth.distance_m, rel=0.10)
    assert (240, 320) in shapes and (480, 640) not in shapes
    assert found >= 35  # 37 of the 40 with full-size looks at the whole frame, 38 so


def test_the_distance_scales_with_the_tag_side_given(detector):
    frame = ff.single_tag_frame(3, 1.0, 0.0, 250, 250, CAMERA_FOV_RAD, np.random.default_rng(1), tag_side_m=0.10,
                                nuisance=CLEAN)
    (as_small,) = detector.detect(frame.image, frame.camera_matrix, 0.10)
    (as_large,) = detector.detect(frame.image, frame.camera_matrix, 0.20)
    assert as_small.distance_m == pytest.approx(1.0, rel=0.05)
    assert as_large.distance_m == pytest.approx(2 * as_small.distance_m, rel=1e-6)


def test_a_tag_to_the_left_has_a_positive_bearing(detector):
    rng = np.random.default_rng(5)
    for _ in range(10):
        frame = ff.single_tag_frame(1, 1.0, 0.0, 250, 250, CAMERA_FOV_RAD, rng, nuisance=CLEAN)
        (tag,) = detector.detect(frame.image, frame.camera_matrix, 0.20)
        left_of_centre = frame.tags[0].centre[0] < frame.camera_matrix[0, 2]
        assert (tag.bearing_rad > 0) == left_of_centre


def test_other_ids_are_ignored_unless_accepted(perception_config):
    frame = ff.single_tag_frame(7, 1.0, 0.3, 250, 250, CAMERA_FOV_RAD, np.random.default_rng(2), nuisance=CLEAN)
    tuning = perception_config.tags.detector
    assert detect_tags(frame.image, frame.camera_matrix, 0.20, tuning=tuning) == []
    assert [t.tag_id for t in detect_tags(frame.image, frame.camera_matrix, 0.20, accepted_ids=[7],
                                          tuning=tuning)] == [7]


def test_square_patterns_in_no_dictionary_decode_to_no_id_at_all(perception_config):
    everything = TagDetector(EVERY_ID, tuning=perception_config.tags.detector)
    rng = np.random.default_rng(11)
    for _ in range(30):
        scene = ff.SceneRenderer(250, 250, CAMERA_FOV_RAD, rng)
        scene.paint_background()
        for _ in range(2):
            scene.place_board(ff.non_dictionary_bits(rng), rng.uniform(0.4, 1.5), rng.uniform(-0.8, 0.8), 0.2, 1.5)
        image = scene.picture(ff.random_nuisance(rng, scene.camera_matrix))
        assert everything.detect(image, scene.camera_matrix, 0.2) == []


def test_shoes_are_not_tags(perception_config):
    everything = TagDetector(EVERY_ID, tuning=perception_config.tags.detector)
    rng = np.random.default_rng(12)
    for _ in range(30):
        scene = ff.SceneRenderer(250, 250, CAMERA_FOV_RAD, rng)
        scene.paint_background()
        assert scene.place_shoe(rng.uniform(0.3, 1.2))
        image = scene.picture(ff.random_nuisance(rng, scene.camera_matrix))
        assert everything.detect(image, scene.camera_matrix, 0.2) == []


def test_tags_come_nearest_first(detector):
    rng = np.random.default_rng(4)
    scene = ff.SceneRenderer(640, 480, CAMERA_FOV_RAD, rng)
    scene.paint_background()
    assert scene.place_board(ff.marker_bits(3), 2.0, 0.0, 0.2, 1.5) is not None
    assert scene.place_board(ff.marker_bits(1), 0.8, 0.0, 0.2, 1.5) is not None
    image = scene.picture(CLEAN)
    assert [t.tag_id for t in detector.detect(image, scene.camera_matrix, 0.2)] == [1, 3]


def test_a_blank_frame_has_no_tags(detector):
    image = np.full((250, 250, 3), 200, np.uint8)
    assert detector.detect(image, np.eye(3), 0.2) == []


def test_bad_arguments_are_refused(detector):
    image = np.full((250, 250, 3), 200, np.uint8)
    with pytest.raises(ValueError, match="tag side length"):
        detector.detect(image, np.eye(3), 0.0)
    with pytest.raises(ValueError, match="HxWx3 uint8"):
        detector.detect(cv2.cvtColor(image, cv2.COLOR_BGR2GRAY), np.eye(3), 0.2)
