"""``calibrate_colour``: suggests a tube colour's HSV range from a frame and writes it.

    calibrate_colour IMAGE --colour pink [--roi x,y,w,h] [--config PERCEPTION.yaml] [--dry-run]

The pixels are those of the largest saturated blob in the frame, or in the region
given. The range replaces that colour's line in the YAML file (comments kept); a
file that does not exist yet is first copied from the shipped defaults. The tool
then runs ``detect_tubes`` with the new range on the same frame and says what it finds.
A blob whose hue is not the colour asked for is refused; a range reaching into
another tube's is written with a warning. A read-only file is not changed.
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from bt_executor.common.atomic_files import atomic_write_text
from bt_executor.common.input_files import MAX_IMAGE_BYTES, read_input_bytes
from bt_executor.common.paths import config_file
from bt_executor.mains.exit_status import EXIT_FAILED, exit_with
from bt_executor.perception.camera_model import camera_matrix_from_fov
from bt_executor.perception.colour_blobs import TUBE_COLOURS, detect_tubes
from bt_executor.perception.config_fields import PerceptionConfigError
from bt_executor.perception.hsv_calibration import (
    CalibrationError,
    RegionError,
    check_suggestion,
    format_range,
    parse_roi,
    suggest_hsv_range,
    write_colour_range,
)
from bt_executor.perception.image_decode import ImageDecodeError, decode_compressed
from bt_executor.perception.perception_config import load_perception_config

PROGRAM = "calibrate_colour"
# A tube in view covers a few percent of a frame; a blob far larger is more likely a floor or a wall.
LARGE_BLOB_SHARE = 0.25


def build_parser() -> argparse.ArgumentParser:
    """Returns the command-line parser."""
    parser = argparse.ArgumentParser(prog=PROGRAM, description="Retune a tube colour's HSV range from a frame.")
    parser.add_argument("image", type=Path, metavar="IMAGE", help="JPEG or PNG frame with the tube in view")
    parser.add_argument("--colour", required=True, choices=TUBE_COLOURS, help="the tube's colour")
    parser.add_argument("--roi", metavar="x,y,w,h", help="search only this region (pixels)")
    parser.add_argument(
        "--config", type=Path, default=config_file("perception.yaml"),
        help="perception YAML to update (default: the shipped perception.yaml)",
    )
    parser.add_argument("--dry-run", action="store_true", help="print the suggestion, change no file")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Runs the tool; returns 0 on success, 1 when no range could be taken, 2 on bad input."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        roi = parse_roi(args.roi) if args.roi is not None else None
    except ValueError as error:
        parser.error(f"--roi: {error}")
    source = args.config if args.config.exists() else config_file("perception.yaml")
    try:
        config = load_perception_config(source, fallback=config_file("perception.yaml"))
        image = decode_compressed(_read(args.image), source=str(args.image))
    except (PerceptionConfigError, ImageDecodeError) as error:
        return exit_with(f"{PROGRAM}: error: {error}")
    try:
        hsv_range, sample = suggest_hsv_range(image, args.colour, config.calibration, roi)
        overlaps = check_suggestion(hsv_range, sample, config.hsv.ranges)
    except RegionError as error:
        return exit_with(f"{PROGRAM}: error: {args.image}: --roi: {error}")
    except CalibrationError as error:
        return exit_with(f"{PROGRAM}: error: {args.image}: {error}", EXIT_FAILED)
    x, y, w, h = sample.bbox
    print(f"{args.colour}: {format_range(hsv_range)} from {sample.pixel_count} px in {w}x{h} at ({x}, {y})")
    share = sample.pixel_count / (image.shape[0] * image.shape[1])
    if share > LARGE_BLOB_SHARE:
        print(f"{PROGRAM}: warning: that blob covers {share:.0%} of the frame; if it is not the tube, give --roi",
              file=sys.stderr)
    for overlap in overlaps:
        print(f"{PROGRAM}: warning: {overlap}", file=sys.stderr)
    ranges = tuple(hsv_range if r.colour == args.colour else r for r in config.hsv.ranges)
    trial = dataclasses.replace(config.hsv, ranges=ranges)
    camera_matrix = camera_matrix_from_fov(image.shape[1], image.shape[0], config.horizontal_fov_rad)
    blobs = [t for t in detect_tubes(image, camera_matrix, trial) if t.colour == args.colour]
    found = ", ".join(f"({t.cx:.0f}, {t.cy:.0f}) {t.area:.0f} px" for t in blobs) or "none"
    print(f"with it, {args.colour} tubes in this frame: {found}")
    if args.dry_run:
        return 0
    try:
        if not args.config.exists():
            atomic_write_text(args.config, source.read_text(encoding="utf-8"))
            print(f"created {args.config} from the shipped defaults")
        kept = write_colour_range(args.config, hsv_range)
    except PerceptionConfigError as error:
        return exit_with(f"{PROGRAM}: error: {error}")
    except OSError as error:
        return exit_with(f"{PROGRAM}: error: {args.config}: cannot write ({error.strerror or error})")
    print(f"wrote {args.config}" + ("" if kept else " (laid out anew: its comments were not kept)"))
    return 0


def _read(path: Path) -> bytes:
    try:
        return read_input_bytes(path, MAX_IMAGE_BYTES)
    except OSError as error:
        raise ImageDecodeError(f"{path}: cannot read ({error.strerror or error})") from None


if __name__ == "__main__":
    sys.exit(main())
