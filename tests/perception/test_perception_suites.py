"""The issue's acceptance suites on generated frames: tags at 0.3 to 3 m and up to 60
degrees of yaw, tubes as shaded cylinders, distractors in red, orange, brown, white and
black, decoy tags and patterns, shoes, brightness 0.6x to 1.4x, tint, noise, motion
blur and JPEG quality 40, decoded through ``decode_compressed`` as from the camera topic.

At 250x250 (the OAK-D preview) a 0.2 m tag beyond 2 m is under 18 px across and, turned
away, under 10: too few pixels for its 6x6 cells, so that suite stops at 2 m; the
640x480 suite covers the full 0.3 to 3 m.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

import frame_factory as ff
from frame_factory import CAMERA_FOV_RAD
from detection_scoring import TagScore, TubeScore, score_tags, score_tubes
from bt_executor.perception.aruco_tags import TagDetector
from bt_executor.perception.colour_blobs import detect_tubes
from bt_executor.perception.image_decode import decode_compressed

# Its module fixtures render and detect whole suites of frames.
pytestmark = pytest.mark.slow


@dataclass(frozen=True)
class Suite:
    width: int
    height: int
    frames: int
    tag_distance_m: tuple[float, float]
    seed: int


SUITES = {
    "250x250": Suite(250, 250, 200, (0.3, 2.0), 250),
    "640x480": Suite(640, 480, 100, (0.3, 3.0), 640),
}


@dataclass
class SuiteResult:
    spec: Suite
    frames: list[ff.Frame]
    tags: TagScore
    tubes: TubeScore


@pytest.fixture(scope="module", params=sorted(SUITES))
def suite(request, perception_config) -> SuiteResult:
    spec = SUITES[request.param]
    rng = np.random.default_rng(spec.seed)
    detector = TagDetector(perception_config.tags.accepted_ids, tuning=perception_config.tags.detector)
    result = SuiteResult(spec, [], TagScore(), TubeScore())
    for index in range(spec.frames):
        frame = ff.random_scene(rng, spec.width, spec.height, CAMERA_FOV_RAD, tag_distance_m=spec.tag_distance_m)
        image = decode_compressed(frame.jpeg, source=f"{request.param} frame {index}")
        label = f"{request.param} frame {index}"
        tags = detector.detect(image, frame.camera_matrix, perception_config.tags.side_m)
        score_tags(frame, tags, result.tags, label)
        score_tubes(frame, detect_tubes(image, frame.camera_matrix, perception_config.hsv), result.tubes, label)
        result.frames.append(frame)
    return result


def test_the_suite_spans_the_distances_yaws_lighting_and_decoys_it_claims(suite):
    tags = [truth for truth, _ in suite.tags.found] + suite.tags.missed
    distances = np.array([t.distance_m for t in tags])
    yaws = np.abs([math.degrees(t.yaw_rad) for t in tags])
    nearest, farthest = suite.spec.tag_distance_m
    assert distances.min() < nearest + 0.1 and distances.max() > farthest - 0.1
    assert np.sum(yaws > 45) >= 0.15 * len(tags)
    brightness = [f.nuisance.brightness for f in suite.frames]
    assert min(brightness) < 0.7 and max(brightness) > 1.3
    assert all(f.nuisance.jpeg_quality == 40 for f in suite.frames)
    assert sum(f.nuisance.blur_px >= 1.0 for f in suite.frames) > 0.3 * len(suite.frames)  # a visible streak
    decoys = {d.split(" ")[0] for f in suite.frames for d in f.decoys}
    assert {"tag", "non-dictionary", "shoe", "red", "orange", "brown", "white", "black"} <= decoys
    assert len(tags) >= 100 and len(suite.tubes.found) + len(suite.tubes.missed) >= 150


def test_tag_recall_is_at_least_97_percent(suite):
    missed = [(round(t.distance_m, 2), round(math.degrees(t.yaw_rad))) for t in suite.tags.missed]
    assert suite.tags.recall >= 0.97, missed


def test_no_tag_is_given_a_false_id(suite):
    assert suite.tags.false_ids == []


def test_distance_is_within_ten_percent_up_to_two_metres(suite):
    errors = suite.tags.distance_errors(2.0)
    assert len(errors) >= 40
    assert errors.max() < 0.10


def test_tube_recall_is_at_least_97_percent(suite):
    assert suite.tubes.recall >= 0.97, [(t.colour, round(t.distance_m, 2)) for t in suite.tubes.missed]


def test_false_tubes_are_under_two_percent_of_detections(suite):
    assert suite.tubes.false_rate < 0.02, suite.tubes.false_tubes
