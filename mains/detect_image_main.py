"""``detect_image``: runs perception on saved frames and prints what it found.

    detect_image FILE... [--config PERCEPTION.yaml] [--json] [--annotate DIR] [--hfov-deg DEG]

Each file gets one line: a summary, or with ``--json`` one JSON object
``{"file", "objects": [...], "tags": [...]}``. ``--annotate DIR`` also writes each
frame with its detections drawn to ``DIR/<name>_annotated.png``; two different files
that would share that name (``a/frame.jpg b/frame.png``) are refused before any is
processed (exit 2), so one annotation never overwrites another. A file that is
missing or cannot be decoded gets a one-line error on stderr and the others are
still processed; the exit status is then 1. The ``--config`` file may hold only
the ``colours`` (and ``blobs``) sections; the others come from the shipped file.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import cv2

from bt_executor.common.atomic_files import atomic_write_bytes
from bt_executor.common.input_files import MAX_IMAGE_BYTES, read_input_bytes
from bt_executor.common.paths import config_file
from bt_executor.mains.exit_status import exit_with
from bt_executor.perception.annotation import draw_detections
from bt_executor.perception.aruco_tags import TagDetection, TagDetector
from bt_executor.perception.camera_model import camera_matrix_from_fov
from bt_executor.perception.colour_blobs import TubeDetection, detect_tubes
from bt_executor.perception.config_fields import PerceptionConfigError
from bt_executor.perception.image_decode import ImageDecodeError, decode_compressed
from bt_executor.perception.perception_config import PerceptionConfig, load_perception_config

PROGRAM = "detect_image"


def build_parser() -> argparse.ArgumentParser:
    """Returns the command-line parser."""
    parser = argparse.ArgumentParser(prog=PROGRAM, description="Find tubes and ArUco tags in saved camera frames.")
    parser.add_argument("files", nargs="+", metavar="FILE", help="JPEG or PNG frames")
    parser.add_argument(
        "--config", type=Path, default=config_file("perception.yaml"),
        help="perception YAML with the HSV ranges; missing sections come from the shipped perception.yaml",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object per file")
    parser.add_argument("--annotate", type=Path, metavar="DIR", help="write annotated frames into DIR")
    parser.add_argument(
        "--hfov-deg", type=float, metavar="DEG",
        help="camera horizontal field of view (default: camera.horizontal_fov_deg of the config)",
    )
    return parser


def tube_record(tube: TubeDetection) -> dict:
    """The JSON form of a tube detection."""
    return {
        "colour": tube.colour,
        "cx": round(tube.cx, 2),
        "cy": round(tube.cy, 2),
        "area": tube.area,
        "bbox": list(tube.bbox),
        "bearing_rad": round(tube.bearing_rad, 4),
    }


def tag_record(tag: TagDetection) -> dict:
    """The JSON form of a tag detection."""
    return {
        "id": tag.tag_id,
        "cx": round(tag.cx, 2),
        "cy": round(tag.cy, 2),
        "corners": [[round(float(x), 2), round(float(y), 2)] for x, y in tag.corners],
        "bearing_rad": round(tag.bearing_rad, 4),
        "distance_m": round(tag.distance_m, 3),
    }


def summary_line(name: str, tubes: list[TubeDetection], tags: list[TagDetection]) -> str:
    """A one-line, human-readable account of one frame."""
    parts = [
        f"{t.colour} at ({t.cx:.0f}, {t.cy:.0f}) {t.area:.0f} px bearing {t.bearing_rad:+.3f} rad" for t in tubes
    ] + [f"tag {t.tag_id} at {t.distance_m:.2f} m bearing {t.bearing_rad:+.3f} rad" for t in tags]
    return f"{name}: {'; '.join(parts) if parts else 'nothing found'}"


def _process(name: str, config: PerceptionConfig, detector: TagDetector, fov_rad: float,
             args: argparse.Namespace) -> None:
    try:
        data = read_input_bytes(name, MAX_IMAGE_BYTES)
    except OSError as error:
        raise ImageDecodeError(f"{name}: cannot read ({error.strerror or error})") from None
    image = decode_compressed(data, source=name)
    camera_matrix = camera_matrix_from_fov(image.shape[1], image.shape[0], fov_rad)
    tubes = detect_tubes(image, camera_matrix, config.hsv)
    tags = detector.detect(image, camera_matrix, config.tags.side_m)
    if args.json:
        print(json.dumps({"file": name, "objects": [tube_record(t) for t in tubes],
                          "tags": [tag_record(t) for t in tags]}), flush=True)
    else:
        print(summary_line(name, tubes, tags), flush=True)
    if args.annotate is not None:
        ok, encoded = cv2.imencode(".png", draw_detections(image, tubes, tags))
        if not ok:
            raise ImageDecodeError(f"{name}: the annotated frame could not be encoded")
        atomic_write_bytes(annotation_path(args.annotate, name), encoded.tobytes())


def annotation_path(folder: Path, name: str) -> Path:
    """Where ``--annotate`` writes the frame read from ``name``."""
    return folder / f"{Path(name).stem}_annotated.png"


def shared_annotation(folder: Path, names: list[str]) -> str | None:
    """Returns why two different input files would write one annotation, or ``None``."""
    first_source: dict[Path, str] = {}
    for name in names:
        target = annotation_path(folder, name)
        earlier = first_source.setdefault(target, name)
        # The same file given twice writes the same picture twice: nothing is lost.
        if Path(earlier).resolve() != Path(name).resolve():
            return (f"{earlier} and {name} would both be annotated as {target}; "
                    f"annotate them in separate runs with different --annotate folders, or rename one")
    return None


def main(argv: list[str] | None = None) -> int:
    """Runs the tool; returns 0 when every file was processed, 1 when some were not, 2 on bad options."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        config = load_perception_config(args.config, fallback=config_file("perception.yaml"))
    except PerceptionConfigError as error:
        return exit_with(f"{PROGRAM}: error: {error}")
    fov_rad = config.horizontal_fov_rad if args.hfov_deg is None else math.radians(args.hfov_deg)
    if not 0.0 < fov_rad < math.pi:
        parser.error(f"--hfov-deg must be between 0 and 180, got {args.hfov_deg}")
    if args.annotate is not None:
        clash = shared_annotation(args.annotate, args.files)
        if clash:
            return exit_with(f"{PROGRAM}: error: {clash}")
        try:
            args.annotate.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            return exit_with(f"{PROGRAM}: error: {args.annotate}: cannot create ({error.strerror})")
    detector = TagDetector(config.tags.accepted_ids, tuning=config.tags.detector)
    failures = 0
    for name in args.files:
        try:
            _process(name, config, detector, fov_rad, args)
        except (ImageDecodeError, OSError) as error:
            failures += 1
            message = str(error) if isinstance(error, ImageDecodeError) else f"{name}: {error}"
            print(f"{PROGRAM}: error: {message}", file=sys.stderr, flush=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
