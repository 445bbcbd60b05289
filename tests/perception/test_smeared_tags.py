"""The smeared look (issue 13): behind a horizontal motion streak as long as two of a
small tag's cells, the detector reads the tag by fitting a model of the streaked tag
to the frame; a pattern in no dictionary and a tag of another id behind the same
streak are never taken for an accepted tag; the streak's length is estimated from the
frame, and the sharpening undoes most of it."""
from __future__ import annotations

import dataclasses
import math

import cv2
import numpy as np
import pytest

import frame_factory as ff
import hard_tag_frames as hf
from detection_scoring import TagScore, score_tags
from bt_executor.perception.aruco_tags import TagDetector
from bt_executor.perception.motion_streak import sharpen_streak, sharpening_kernel, streak_length_px
from bt_executor.perception.smeared_tags import SmearLimits, read_smeared_tag

FOV_RAD = math.radians(42.0)   # the 250x250 preview's
SIDE_M = 0.20
# The suites' renderer behind a 6.5 px horizontal streak, with JPEG at quality 40.
STREAKED = ff.Nuisance(blur_px=6.5, noise_sigma=2.0, jpeg_quality=40)


@pytest.fixture(scope="module")
def detector(perception_config) -> TagDetector:
    return TagDetector(perception_config.tags.accepted_ids, tuning=perception_config.tags.detector)


@pytest.fixture(scope="module")
def limits(perception_config) -> SmearLimits:
    tuning = perception_config.tags.detector
    return SmearLimits(tuple(np.linspace(*tuning.smear_fit_streaks_px, 4)), tuning.smear_max_bit_error,
                       tuning.smear_max_fit_error, tuning.smear_min_contrast)


def streaked_board(cells: np.ndarray, seed: int, side_px: float = 22.0,
                   nuisance: ff.Nuisance = STREAKED) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A 250x250 frame of one board carrying ``cells`` (a tag of ``side_px``), its
    pattern's corners (TL, TR, BR, BL) and the camera matrix."""
    rng = np.random.default_rng(seed)
    scene = ff.SceneRenderer(250, 250, FOV_RAD, rng)
    scene.paint_background()
    distance = scene.camera_matrix[0, 0] * SIDE_M / side_px
    placed = scene.place_board(cells, distance, rng.uniform(-0.5, 0.5), SIDE_M, 1.0, tries=200)
    assert placed is not None
    return scene.picture(nuisance), placed[0], scene.camera_matrix


def rough(corners: np.ndarray, seed: int, error_px: float = 1.2) -> np.ndarray:
    """Corners each moved by up to ``error_px``: a quad from a smeared outline."""
    return corners + np.random.default_rng(seed).uniform(-error_px, error_px, size=(4, 2))


def grey(image: np.ndarray) -> np.ndarray:
    return cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)


def hard_smeared_frames(seed: int, count: int) -> list[hf.HardTagFrame]:
    """Hard tag frames (hard_tag_frames.py) whose small tag (20 to 26 px) is behind a
    streak of 6 to 7 px: two of its cells."""
    rng = np.random.default_rng(seed)
    frames = []
    while len(frames) < count:
        frame = hf.hard_tag_frame(rng)
        if frame.draws["blur_px"] >= 6.0 and frame.tags[0].side_px <= 26.0:
            frames.append(frame)
    return frames


def test_small_tags_behind_a_two_cell_streak_are_mostly_found_with_their_id_and_distance(detector,
                                                                                         perception_config):
    # Seed 61 was not used to choose any setting (tuned on 1, 3, 5, 7, 11, 13, 17, 19, 23 and 99).
    frames = hard_smeared_frames(61, 20)
    without = TagDetector(perception_config.tags.accepted_ids,
                          tuning=dataclasses.replace(perception_config.tags.detector, smear_min_streak_px=0.0))
    score, before = TagScore(), TagScore()
    for index, frame in enumerate(frames):
        score_tags(frame, detector.detect(frame.image, frame.camera_matrix, SIDE_M), score, f"frame {index}")
        score_tags(frame, without.detect(frame.image, frame.camera_matrix, SIDE_M), before, f"frame {index}")
    # ArUco's looks alone find almost none of them (3 of the first 40); with the fit,
    # most (15 of these 20, 33 of 40), each where it is and as far as it is.
    assert len(before.found) <= 4
    assert len(score.found) >= 13 and score.false_ids == []
    assert score.distance_errors(10.0).max() < 0.05


def test_the_fit_reads_a_tag_from_rough_corners_and_puts_its_corners_on_the_edges(limits):
    image, corners, _ = streaked_board(ff.marker_bits(2), seed=5)
    read = read_smeared_tag(grey(image).astype(np.float32), rough(corners, seed=6), limits)
    assert read is not None and read.tag_id == 2
    assert np.abs(read.corners - corners).max() < 0.6  # the marker's top-left first, as ArUco orders them


def test_the_detector_finds_a_streaked_tag_of_22_px_that_arucos_looks_miss(detector, perception_config):
    image, corners, camera_matrix = streaked_board(ff.marker_bits(3), seed=8)
    without = TagDetector(perception_config.tags.accepted_ids,
                          tuning=dataclasses.replace(perception_config.tags.detector, smear_min_streak_px=0.0))
    assert without.detect(image, camera_matrix, SIDE_M) == []
    (tag,) = detector.detect(image, camera_matrix, SIDE_M)
    assert tag.tag_id == 3
    assert np.abs(tag.corners - corners).max() < 0.6


@pytest.mark.parametrize("seed", range(20, 30))
def test_a_streaked_pattern_in_no_dictionary_is_not_read_as_a_tag(detector, limits, seed):
    cells = ff.non_dictionary_bits(np.random.default_rng(seed))
    image, corners, camera_matrix = streaked_board(cells, seed=seed)
    assert read_smeared_tag(grey(image).astype(np.float32), rough(corners, seed), limits) is None
    assert detector.detect(image, camera_matrix, SIDE_M) == []


@pytest.mark.parametrize("tag_id", [0, 4, 17, 33, 49])
def test_a_streaked_tag_of_another_id_reads_as_its_own_id_and_is_not_reported(detector, limits, tag_id):
    image, corners, camera_matrix = streaked_board(ff.marker_bits(tag_id), seed=40 + tag_id)
    read = read_smeared_tag(grey(image).astype(np.float32), rough(corners, seed=tag_id), limits)
    assert read is None or read.tag_id == tag_id
    assert detector.detect(image, camera_matrix, SIDE_M) == []


def test_decoys_behind_long_streaks_are_never_taken_for_accepted_tags(detector):
    # Hard frames with a decoy (a tag of another id, or a pattern in no dictionary)
    # behind a streak of 5 to 7 px.
    rng = np.random.default_rng(63)
    score, decoys = TagScore(), 0
    while decoys < 25:
        frame = hf.hard_tag_frame(rng)
        if frame.decoys and frame.draws["blur_px"] >= 5.0:
            decoys += 1
            score_tags(frame, detector.detect(frame.image, frame.camera_matrix, SIDE_M), score, str(frame.decoys))
    assert score.false_ids == []


def test_the_streak_estimate_tells_a_sharp_frame_from_a_streaked_one(perception_config):
    tuning = perception_config.tags.detector
    sharp, _, _ = streaked_board(ff.marker_bits(1), seed=11, side_px=30.0, nuisance=ff.Nuisance(noise_sigma=2.0))
    streaked, _, _ = streaked_board(ff.marker_bits(1), seed=11, side_px=30.0)
    assert streak_length_px(grey(sharp)) < tuning.blur_min_streak_px
    assert streak_length_px(grey(streaked)) == pytest.approx(6.5, abs=1.5)
    assert streak_length_px(grey(streaked)) >= tuning.smear_min_streak_px


def test_sharpening_steepens_a_streaked_edge_and_keeps_flat_grey_flat(perception_config):
    kernel = sharpening_kernel(*perception_config.tags.detector.smear_sharpen_streaks_px,
                               perception_config.tags.detector.smear_noise_ratio)
    assert kernel.sum() == pytest.approx(1.0)
    edge = np.zeros((20, 80), np.float32)
    edge[:, 40:] = 200.0
    streaked = cv2.blur(edge, (7, 1), borderType=cv2.BORDER_REFLECT).astype(np.uint8)

    def steepest(row: np.ndarray) -> float:
        return float(np.abs(np.diff(row.astype(float))).max())

    # A 200-level step over 7 px rises at most 29 levels a pixel; sharpened, over twice as fast.
    assert steepest(sharpen_streak(streaked, kernel)[10]) > 2.0 * steepest(streaked[10])
    flat = np.full((20, 80), 120, np.uint8)
    assert np.abs(sharpen_streak(flat, kernel).astype(int) - 120).max() <= 1


def test_a_frame_without_a_streak_is_read_by_the_first_look_alone(detector, monkeypatch):
    frame = ff.single_tag_frame(1, 1.5, 0.3, 250, 250, FOV_RAD, np.random.default_rng(12),
                                nuisance=ff.Nuisance(noise_sigma=2.0, jpeg_quality=80))

    def no_second_look(image):
        raise AssertionError("the second look ran on a sharp frame")

    monkeypatch.setattr(detector, "_detect_blurred", no_second_look)
    monkeypatch.setattr(detector, "_detect_sharpened", no_second_look)
    (tag,) = detector.detect(frame.image, frame.camera_matrix, SIDE_M)
    assert tag.tag_id == 1
