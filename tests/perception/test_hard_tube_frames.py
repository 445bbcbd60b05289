"""The hard tube frames (hard_tube_frames.py, issue 13): what the generator draws is in
its ranges and where its truth says, the scoring counts what it should, and the shipped
tube detector's recall on frames of a seed no setting was chosen on."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

import hard_tube_frames as hf
from detection_scoring import LYING_DECOY, STANDING_DECOY, UNDETECTABLE_TUBE, TubeScore, score_hard_tubes
from bt_executor.mission.detections import is_standing
from bt_executor.mission.mission_config import load_mission_config
from bt_executor.perception.camera_model import camera_matrix_from_fov
from bt_executor.perception.colour_blobs import TubeDetection, detect_tubes
from bt_executor.perception.image_decode import decode_compressed

# Generous hue families (OpenCV scale), wider than the detector's boxes: what a pink, green
# or blue paint looks like at all, to check that the truth's box holds the tube's colour.
HUE_FAMILY = {"pink": (130, 180), "green": (30, 95), "blue": (85, 135)}


@pytest.fixture(scope="module")
def frames() -> list[hf.HardTubeFrame]:
    rng = np.random.default_rng(41)
    return [hf.hard_tube_frame(rng) for _ in range(60)]


@pytest.fixture(scope="module")
def standing():
    tubes = load_mission_config().tubes
    horizon_row = float(camera_matrix_from_fov(hf.WIDTH, hf.HEIGHT, hf.FOV_RAD)[1, 2])  # the camera is level
    return lambda detection: is_standing(detection, tubes, horizon_row)


def test_every_draw_is_within_its_range(frames):
    tubes = [t for f in frames for t in f.all_tubes]
    for frame in frames:
        assert frame.image.shape == (hf.HEIGHT, hf.WIDTH, 3)
        assert hf.BLUR_PX[0] <= frame.draws["blur_px"] <= hf.BLUR_PX[1]
        colours = [t.colour for t in frame.all_tubes]
        assert len(colours) <= 3 and len(set(colours)) == len(colours)
        assert hf.DIAMETER_M[0] <= frame.draws["diameter_m"] <= hf.DIAMETER_M[1]
        for truth in frame.all_tubes:
            assert hf.DISTANCE_M[0] <= truth.distance_m <= hf.DISTANCE_M[1]
            assert truth.width_px == pytest.approx(
                frame.camera_matrix[0, 0] * frame.draws["diameter_m"] / truth.distance_m)
            assert truth.paint in hf.PAINTS[truth.colour]
            x0, y0, x1, y1 = truth.box
            assert 0 <= x0 <= x1 <= hf.WIDTH - 1 and 0 <= y0 <= y1 <= hf.HEIGHT - 1
            assert truth.detectable == (truth.visible_px >= hf.MIN_VISIBLE_PX
                                        and truth.visible_width_px >= hf.MIN_VISIBLE_WIDTH_PX
                                        and truth.occluded_share <= hf.MAX_OCCLUDED_SHARE)
    # The ranges are spanned, not only touched: small and near tubes, hidden and cut ones,
    # long and no streaks, both decoys, and tubes too hidden to count.
    assert min(t.width_px for t in tubes) < 6.5 and max(t.width_px for t in tubes) > 30.0
    assert max(t.occluded_share for t in tubes) > 0.3 and max(t.cut_share for t in tubes) > 0.3
    assert max(f.draws["blur_px"] for f in frames) > 6.0 and min(f.draws["blur_px"] for f in frames) < 1.0
    assert {"flat box", "pink poster"} <= {d.kind for f in frames for d in f.decoys}
    assert any(not t.detectable for t in tubes) and sum(t.detectable for t in tubes) > len(tubes) / 2


def test_a_tube_is_seen_where_its_truth_says(frames):
    """Inside the truth's box the tube's colour (a paint's hue, saturated) fills the middle
    column band, and its saturated pixels centre on the truth's column; an unhidden, uncut
    tube's seen centre is its axis."""
    checked = 0
    for frame in (f for f in frames if f.draws["blur_px"] < 2.0):
        hsv = cv2.cvtColor(frame.image, cv2.COLOR_BGR2HSV).astype(int)
        for truth in frame.tubes:
            x0, y0, x1, y1 = (int(v) for v in truth.box)
            if x1 - x0 < 5 or any(o is not truth and not (o.box[2] < x0 or o.box[0] > x1) for o in frame.all_tubes):
                continue  # too thin for a middle band, or another tube's box overlaps its columns
            low, high = HUE_FAMILY[truth.colour]
            patch = hsv[y0:y1 + 1, x0:x1 + 1]
            ours = (patch[..., 0] >= low) & (patch[..., 0] <= high) & (patch[..., 1] >= 60)
            middle = ours[:, (x1 - x0) // 2 - 1:(x1 - x0) // 2 + 2]
            assert middle.mean() > 0.8, (truth, frame.draws)
            columns = np.nonzero(ours)[1] + x0
            assert columns.mean() == pytest.approx(truth.centre_x, abs=1.5)
            if truth.occluded_share == 0.0 and truth.cut_share == 0.0:
                assert truth.centre_x == pytest.approx(truth.axis_u, abs=0.5)
            checked += 1
    assert checked >= 15


def _detection(colour: str, x: float, y: float, width: int, height: int) -> TubeDetection:
    return TubeDetection(colour, x, y, float(width * height), (int(x - width / 2), int(y - height / 2), width, height),
                         0.0)


def test_the_scoring_excuses_only_an_undetectable_tube_and_a_lying_decoy(standing):
    """A blob on a decoy is false when it stands (the mission would take it for a tube), and
    excused when it lies; a blob on a tube too hidden to count is neither found nor false."""
    seen = hf.HardTubeTruth("pink", "hot pink", (100.0, 120.0, 110.0, 180.0), 105.0, 105.0, 1.0, 10.0, 600.0, 10,
                            0.0, 0.0)
    hidden = hf.HardTubeTruth("blue", "cobalt", (150.0, 125.0, 151.0, 160.0), 150.5, 155.0, 1.5, 7.0, 70.0, 2, 0.8,
                              0.0)
    box = hf.HardDecoy("flat box", "green", (20.0, 190.0, 80.0, 230.0))
    poster = hf.HardDecoy("pink poster", "pink", (200.0, 100.0, 240.0, 170.0))
    frame = hf.HardTubeFrame(b"", np.eye(3), (seen, hidden), (box, poster), {})
    score = TubeScore()
    # On the box: a squat blob, and a tall slice of it whose top lies far below the
    # horizon (row 125), neither a standing tube; on the poster, a tall one reaching it.
    kinds = score_hard_tubes(frame, [_detection("pink", 105, 150, 10, 60), _detection("blue", 150, 142, 2, 35),
                                     _detection("green", 50, 210, 60, 40), _detection("green", 30, 210, 8, 40),
                                     _detection("pink", 220, 140, 8, 40)],
                             score, standing)
    assert score.found == [seen] and score.missed == []
    assert sorted(kinds) == sorted([UNDETECTABLE_TUBE, LYING_DECOY, LYING_DECOY, STANDING_DECOY])
    assert len(score.false_tubes) == 1 and "pink at (220, 140)" in score.false_tubes[0]


def test_recall_on_hard_tube_frames_of_an_unseen_seed_and_no_false_tube(perception_config, standing):
    # Seed 2026 was never used while choosing the detector's settings (tuned on seeds 1-20).
    # Figures (bench/bench_hard_tubes.py, 300 frames): seed 2026 recall 0.994, no false tube;
    # seed 4242 recall 0.994, and of the 3 standing blobs on decoys before the pieces of a
    # folder split by a nearer tube were joined (issue 13), 1 left: a dusty pink poster.
    rng = np.random.default_rng(2026)
    score = TubeScore()
    for index in range(120):
        frame = hf.hard_tube_frame(rng)
        image = decode_compressed(frame.jpeg, source=f"hard tube frame {index}")
        score_hard_tubes(frame, detect_tubes(image, frame.camera_matrix, perception_config.hsv), score, standing,
                         f"hard tube frame {index}")
    assert len(score.found) + len(score.missed) > 100
    assert score.false_tubes == []
    assert score.recall >= 0.98
