"""Tag recall and cost on the hard tag frames (tests/perception/hard_tag_frames.py):
20-40 px tags in 3-D perspective, horizontal motion blur up to 7 px, JPEG quality 40,
light gradients and shadows, with decoy tags and patterns. Prints recall per whole
pixel of streak, false ids, and the detector's median and p90 milliseconds per frame
beside bare ``detectMarkers`` (OpenCV's defaults) on the same frames, on one core
and one thread as bench_perception.py times them (a shared machine's load moves the
milliseconds, much less their ratio).

    .venv/bin/python bench/bench_hard_tags.py [--seed S] [--frames N]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "perception"))

import hard_tag_frames as hf  # noqa: E402  (the tests' hard frame generator)
from detection_scoring import TagScore, score_tags  # noqa: E402

from bt_executor.common.paths import config_file  # noqa: E402
from bt_executor.perception.aruco_tags import TagDetector  # noqa: E402
from bt_executor.perception.image_decode import decode_compressed  # noqa: E402
from bt_executor.perception.perception_config import load_perception_config  # noqa: E402
from bench_perception import bare_detector, on_one_core  # noqa: E402  (issue 3's bare detector and timing)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--frames", type=int, default=300)
    args = parser.parse_args()
    on_one_core()
    bare = bare_detector()
    config = load_perception_config(config_file("perception.yaml"))
    detector = TagDetector(config.tags.accepted_ids, tuning=config.tags.detector)
    rng = np.random.default_rng(args.seed)
    total, by_blur, costs, bare_costs = TagScore(), {}, [], []
    for index in range(args.frames):
        frame = hf.hard_tag_frame(rng)
        image = decode_compressed(frame.jpeg, source=f"frame {index}")
        start = time.perf_counter_ns()
        tags = detector.detect(image, frame.camera_matrix, 0.2)
        costs.append((time.perf_counter_ns() - start) / 1e6)
        grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        start = time.perf_counter_ns()
        bare(grey)
        bare_costs.append((time.perf_counter_ns() - start) / 1e6)
        score_tags(frame, tags, total, f"frame {index}")
        score_tags(frame, tags, by_blur.setdefault(int(frame.draws["blur_px"]), TagScore()))
    print(f"seed {args.seed}, {args.frames} frames: tag recall {total.recall:.3f}, false ids {len(total.false_ids)}")
    for blur, score in sorted(by_blur.items()):
        print(f"  streak {blur}-{blur + 1} px: recall {score.recall:.2f} of {len(score.found) + len(score.missed)}")
    print(f"detector ms per frame: median {np.median(costs):.2f}, p90 {np.percentile(costs, 90):.2f}; bare "
          f"detectMarkers median {np.median(bare_costs):.2f}, p90 {np.percentile(bare_costs, 90):.2f}; "
          f"median ratio {np.median(costs) / np.median(bare_costs):.2f}x")
    for line in total.false_ids:
        print("  false:", line)


if __name__ == "__main__":
    main()
