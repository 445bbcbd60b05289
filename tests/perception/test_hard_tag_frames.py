"""The hard tag frames (hard_tag_frames.py, issue 13): what the generator draws is in its
ranges and is what the detector then sees, and the shipped detector's recall on frames
of seeds no setting was chosen on."""
from __future__ import annotations

import numpy as np
import pytest

import hard_tag_frames as hf
from detection_scoring import TagScore, score_tags
from bt_executor.perception.aruco_tags import TagDetector
from bt_executor.perception.image_decode import decode_compressed


@pytest.fixture(scope="module")
def detector(perception_config) -> TagDetector:
    return TagDetector(perception_config.tags.accepted_ids, tuning=perception_config.tags.detector)


def test_every_draw_is_within_its_range():
    rng = np.random.default_rng(31)
    frames = [hf.hard_tag_frame(rng) for _ in range(40)]
    for frame in frames:
        (truth,) = frame.tags
        assert hf.SIDE_PX[0] <= truth.side_px <= hf.SIDE_PX[1]
        assert hf.BLUR_PX[0] <= frame.draws["blur_px"] <= hf.BLUR_PX[1]
        assert truth.tag_id in hf.ACCEPTED_IDS
        assert (truth.corners >= 0).all() and (truth.corners <= hf.WIDTH - 1).all()
        assert frame.image.shape == (hf.HEIGHT, hf.WIDTH, 3)
    # The ranges are spanned, not only touched: perspective, blur and decoys all occur.
    assert max(f.draws["blur_px"] for f in frames) > 5.0 and min(f.draws["blur_px"] for f in frames) < 1.0
    assert {"tag of another id", "non-dictionary pattern"} <= {d for f in frames for d in f.decoys}


def test_a_tag_with_little_blur_is_found_where_the_generator_put_it(detector):
    """The drawn corners are where the detector finds them: the generator's geometry (the
    homography of the 3-D pose) is what the picture shows."""
    rng = np.random.default_rng(32)
    checked = 0
    while checked < 15:
        frame = hf.hard_tag_frame(rng)
        if frame.draws["blur_px"] > 1.5:
            continue
        (truth,) = frame.tags
        tags = [t for t in detector.detect(frame.image, frame.camera_matrix, 0.2) if t.tag_id == truth.tag_id]
        assert tags, frame.draws
        assert np.abs(tags[0].corners - truth.corners).max() < 1.5
        assert tags[0].distance_m == pytest.approx(truth.distance_m, rel=0.12)
        checked += 1


@pytest.mark.slow
def test_recall_on_hard_frames_of_an_unseen_seed_and_no_false_id(detector):
    # Seed 2026 was never used while choosing the detector's settings (tuned on 1, 3, 5, 7, 11, 13, 17,
    # 19, 23 and 99). Figures (bench/bench_hard_tags.py, seed 2026, 150 frames): recall 1.0 up to 3 px of
    # streak; before the smeared look (issue 13) about 0.5 at 6-7 px on 20-40 px tags (0.873 overall),
    # with it 0.95-1.0 at 4-7 px (0.987 overall, the 0.98 reached).
    rng = np.random.default_rng(2026)
    score = TagScore()
    for index in range(150):
        frame = hf.hard_tag_frame(rng)
        image = decode_compressed(frame.jpeg, source=f"hard frame {index}")
        score_tags(frame, detector.detect(image, frame.camera_matrix, 0.2), score, f"hard frame {index}")
    assert score.false_ids == []
    assert score.recall >= 0.97  # 0.987 measured
