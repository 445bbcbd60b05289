"""Tube recall and cost on the hard tube frames (tests/perception/hard_tube_frames.py):
0-3 real-paint tubes at 0.3-2.5 m, shaded, partly hidden or cut by the frame, behind a
horizontal motion streak of up to 7 px, an off white balance and JPEG quality 40, with a
flat box of nearly a tube's colour and a dusty pink poster as decoys. Prints recall of the
detectable tubes overall, per whole pixel of streak and by the tube's width, what each
blob that matched no tube lay on (the false tubes among them), and ``detect_tubes``'
median and p90 milliseconds per frame beside bare ``detectMarkers`` (OpenCV's defaults)
on the same frames, on one core and one thread as bench_perception.py times them (a
shared machine's load moves the milliseconds, much less their ratio).

    .venv/bin/python bench/bench_hard_tubes.py [--seed S] [--frames N]
"""
from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "perception"))

import hard_tube_frames as hf  # noqa: E402  (the tests' hard frame generator)
from detection_scoring import LYING_DECOY, UNDETECTABLE_TUBE, TubeScore, score_hard_tubes  # noqa: E402

from bt_executor.common.paths import config_file  # noqa: E402
from bt_executor.mission.detections import is_standing  # noqa: E402
from bt_executor.mission.mission_config import load_mission_config  # noqa: E402
from bt_executor.perception.colour_blobs import detect_tubes  # noqa: E402
from bt_executor.perception.image_decode import decode_compressed  # noqa: E402
from bt_executor.perception.perception_config import load_perception_config  # noqa: E402
from bench_perception import bare_detector, on_one_core  # noqa: E402  (issue 3's bare detector and timing)

WIDTH_BANDS_PX = ((0.0, 8.0), (8.0, 16.0), (16.0, 32.0), (32.0, 80.0))


def _line(name: str, score: TubeScore) -> str:
    total = len(score.found) + len(score.missed)
    return f"  {name}: recall {score.recall:.3f} ({len(score.found)}/{total})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--frames", type=int, default=300)
    args = parser.parse_args()
    on_one_core()
    bare = bare_detector()
    hsv = load_perception_config(config_file("perception.yaml")).hsv
    tubes_config = load_mission_config().tubes
    rng = np.random.default_rng(args.seed)
    total, by_blur, by_width = TubeScore(), {}, {band: TubeScore() for band in WIDTH_BANDS_PX}
    kinds: Counter[str] = Counter()
    costs, bare_costs, undetectable = [], [], 0
    for index in range(args.frames):
        frame = hf.hard_tube_frame(rng)
        image = decode_compressed(frame.jpeg, source=f"frame {index}")
        start = time.perf_counter_ns()
        tubes = detect_tubes(image, frame.camera_matrix, hsv)
        costs.append((time.perf_counter_ns() - start) / 1e6)
        grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        start = time.perf_counter_ns()
        bare(grey)
        bare_costs.append((time.perf_counter_ns() - start) / 1e6)
        seen = TubeScore()
        kinds.update(score_hard_tubes(frame, tubes, seen, lambda d: is_standing(d, tubes_config, float(frame.camera_matrix[1, 2])), f"frame {index}"))
        total.found += seen.found
        total.missed += seen.missed
        total.false_tubes += seen.false_tubes
        total.detections += seen.detections
        undetectable += len(frame.all_tubes) - len(frame.tubes)
        blur = by_blur.setdefault(int(frame.draws["blur_px"]), TubeScore())
        for truths, outcome in ((seen.found, "found"), (seen.missed, "missed")):
            for truth in truths:
                band = next(b for b in WIDTH_BANDS_PX if b[0] <= truth.width_px < b[1])
                getattr(blur, outcome).append(truth)
                getattr(by_width[band], outcome).append(truth)
    print(f"seed {args.seed}, {args.frames} frames: tube recall {total.recall:.3f} "
          f"({len(total.found)}/{len(total.found) + len(total.missed)} detectable; {undetectable} undetectable "
          f"drawn), false tubes {len(total.false_tubes)} of {total.detections} blobs")
    for blur, score in sorted(by_blur.items()):
        print(_line(f"streak {blur}-{blur + 1} px", score))
    for (low, high), score in by_width.items():
        print(_line(f"tubes {low:.0f}-{high:.0f} px wide", score))
    print("blobs matching no detectable tube, by what they lay on:")
    for kind, count in sorted(kinds.items()):
        print(f"  {kind}: {count}" + ("" if kind in (UNDETECTABLE_TUBE, LYING_DECOY) else " (false)"))
    print(f"detect_tubes ms per frame: median {np.median(costs):.2f}, p90 {np.percentile(costs, 90):.2f}; bare "
          f"detectMarkers median {np.median(bare_costs):.2f}, p90 {np.percentile(bare_costs, 90):.2f}; "
          f"median ratio {np.median(costs) / np.median(bare_costs):.2f}x")
    for line in total.false_tubes:
        print("  false:", line)
    for truth in total.missed:
        print(f"  missed: {truth.colour} ({truth.paint}) {truth.width_px:.1f} px wide at {truth.distance_m:.2f} m, "
              f"{truth.visible_px:.0f} px seen, {truth.occluded_share:.0%} hidden, box {truth.box}")


if __name__ == "__main__":
    main()
