"""Perception cost per frame, beside bare ``detectMarkers`` on the same frames.

Renders the generated suite's frames (tests/perception/frame_factory.py) at
250x250 (the OAK-D preview) and 640x480, then on one core times, frame by frame
and in turn: OpenCV's ArUco detector with its default parameters ("bare"), the tag
detector, the tube segmentation, the whole pipeline (tubes and tags), and JPEG
decoding. Prints the median and 90th percentile in milliseconds, the pipeline's
cost relative to bare, the targets (3 ms per 250x250 frame, 1.5x bare), and the
detection quality on the same frames.

    .venv/bin/python bench/bench_perception.py [--frames N] [--repeats R] [--strict]

``--strict`` exits 1 when a target is missed (timings on a shared machine vary,
so by default the figures are only printed).
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "perception"))

import frame_factory  # noqa: E402  (the test suite's frame generator)
from detection_scoring import TagScore, TubeScore, score_tags, score_tubes  # noqa: E402

from bt_executor.common.paths import config_file  # noqa: E402
from bt_executor.perception.aruco_tags import TagDetector, aruco_api  # noqa: E402
from bt_executor.perception.colour_blobs import detect_tubes  # noqa: E402
from bt_executor.perception.image_decode import decode_compressed  # noqa: E402
from bt_executor.perception.perception_config import load_perception_config  # noqa: E402

TARGET_MS_250 = 3.0
TARGET_RATIO = 1.5
SIZES = ((250, 250, (0.3, 2.0)), (640, 480, (0.3, 3.0)))


def bare_detector():
    """OpenCV's detector with default parameters, through whichever API this OpenCV has."""
    dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50)
    if hasattr(cv2.aruco, "ArucoDetector"):
        return cv2.aruco.ArucoDetector(dictionary, cv2.aruco.DetectorParameters()).detectMarkers
    parameters = cv2.aruco.DetectorParameters_create()
    return lambda image: cv2.aruco.detectMarkers(image, dictionary, parameters=parameters)


def on_one_core() -> None:
    """Runs OpenCV on one thread and this process on one core, as every perception
    bench times it: a shared machine's load then moves the milliseconds, much less
    their ratio to bare detection."""
    cv2.setNumThreads(1)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})


def time_ms(call, argument) -> float:
    start = time.perf_counter_ns()
    call(argument)
    return (time.perf_counter_ns() - start) / 1e6


def bench_size(width: int, height: int, tag_range: tuple[float, float], frames: int, repeats: int, config) -> dict:
    rng = np.random.default_rng(2024 + width)
    fov = config.horizontal_fov_rad
    scenes = [frame_factory.random_scene(rng, width, height, fov, tag_distance_m=tag_range) for _ in range(frames)]
    images = [decode_compressed(scene.jpeg, f"bench frame {i}") for i, scene in enumerate(scenes)]
    detector = TagDetector(config.tags.accepted_ids, tuning=config.tags.detector)
    bare = bare_detector()
    side = config.tags.side_m
    camera_matrix = scenes[0].camera_matrix

    def tags(image):
        return detector.detect(image, camera_matrix, side)

    def tubes(image):
        return detect_tubes(image, camera_matrix, config.hsv)

    def pipeline(image):
        return tubes(image), tags(image)

    calls = {"bare detectMarkers": (bare, images), "tags": (tags, images), "tubes": (tubes, images),
             "pipeline": (pipeline, images), "jpeg decode": (decode_compressed, [s.jpeg for s in scenes])}
    per_frame = {name: [] for name in calls}
    for index in range(frames):
        samples = {name: [] for name in calls}
        for _ in range(repeats):
            for name, (call, inputs) in calls.items():
                samples[name].append(time_ms(call, inputs[index]))
        for name in calls:
            per_frame[name].append(float(np.median(samples[name])))
    tag_score, tube_score = TagScore(), TubeScore()
    for index, (scene, image) in enumerate(zip(scenes, images)):
        score_tags(scene, tags(image), tag_score, f"frame {index}")
        score_tubes(scene, tubes(image), tube_score, f"frame {index}")
    return {"times": per_frame, "tags": tag_score, "tubes": tube_score, "tag_range": tag_range}


def report_limits(config, frames: int = 80) -> None:
    """Recall where the 250x250 preview runs out of pixels: tags at 2-3 m, tubes by distance."""
    rng = np.random.default_rng(7)
    detector = TagDetector(config.tags.accepted_ids, tuning=config.tags.detector)
    tags = TagScore()
    tube_rows = []
    for index in range(frames):
        scene = frame_factory.random_scene(rng, 250, 250, config.horizontal_fov_rad, tag_distance_m=(2.0, 3.0),
                                           tube_distance_m=(0.25, 3.0))
        image = decode_compressed(scene.jpeg, f"limit frame {index}")
        score_tags(scene, detector.detect(image, scene.camera_matrix, config.tags.side_m), tags)
        tubes = TubeScore()
        score_tubes(scene, detect_tubes(image, scene.camera_matrix, config.hsv), tubes)
        tube_rows += [(t.distance_m, 1) for t in tubes.found] + [(t.distance_m, 0) for t in tubes.missed]
    widths = [truth.width_px for truth, _ in tags.found] + [truth.width_px for truth in tags.missed]
    print(f"\n250x250 beyond the suites ({frames} frames): tags at 2-3 m ({min(widths):.0f}-{max(widths):.0f} px wide)"
          f" recall {tags.recall:.3f} ({len(tags.found)}/{len(widths)}), false ids {len(tags.false_ids)}")
    rows = np.array(tube_rows)
    for low, high in ((0.25, 1.0), (1.0, 1.5), (1.5, 2.0), (2.0, 2.5), (2.5, 3.0)):
        band = rows[(rows[:, 0] >= low) & (rows[:, 0] < high), 1]
        print(f"  tubes at {low:.2f}-{high:.2f} m: recall {band.mean():.3f} ({int(band.sum())}/{len(band)})")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=120)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--strict", action="store_true")
    args = parser.parse_args(argv)
    on_one_core()
    config = load_perception_config(config_file("perception.yaml"))
    print(f"OpenCV {cv2.__version__} ({aruco_api()} API), 1 thread, {args.frames} frames x {args.repeats} repeats")
    missed = []
    for width, height, tag_range in SIZES:
        result = bench_size(width, height, tag_range, args.frames, args.repeats, config)
        times = result["times"]
        print(f"\n{width}x{height}  ms per frame      median    p90")
        for name, values in times.items():
            print(f"  {name:22s} {np.median(values):8.3f} {np.percentile(values, 90):6.3f}")
        ratio = float(np.median(times["pipeline"]) / np.median(times["bare detectMarkers"]))
        print(f"  pipeline / bare        {ratio:8.2f}x   (target <= {TARGET_RATIO}x)")
        if ratio > TARGET_RATIO:
            missed.append(f"{width}x{height} ratio {ratio:.2f}x")
        if width == 250:
            median = float(np.median(times["pipeline"]))
            verdict = "met" if median <= TARGET_MS_250 else "MISSED"
            print(f"  pipeline target        {TARGET_MS_250:8.3f} ms ({verdict})")
            if median > TARGET_MS_250:
                missed.append(f"250x250 pipeline {median:.2f} ms")
        tags, tubes = result["tags"], result["tubes"]
        errors = tags.distance_errors(2.0)
        low, high = result["tag_range"]
        tag_count = len(tags.found) + len(tags.missed)
        print(f"  tags at {low}-{high} m: recall {tags.recall:.3f} ({len(tags.found)}/{tag_count}),"
              f" false ids {len(tags.false_ids)}; distance error to 2 m: median {np.median(errors):.3f},"
              f" max {errors.max():.3f}")
        print(f"  tubes: recall {tubes.recall:.3f} ({len(tubes.found)}/{len(tubes.found) + len(tubes.missed)}),"
              f" false {tubes.false_rate:.3f} ({len(tubes.false_tubes)}/{tubes.detections})")
    report_limits(config)
    if missed:
        print("\nmissed: " + "; ".join(missed))
    return 1 if missed and args.strict else 0


if __name__ == "__main__":
    sys.exit(main())
