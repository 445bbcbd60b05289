"""``detect_image`` on saved frames: one line per file (JSON with --json), annotated
frames with --annotate, and a one-line error for a file it cannot read while the
others are still processed."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

import frame_factory as ff
from bt_executor.common.paths import config_file
from bt_executor.mains.detect_image_main import main
from bt_executor.perception.perception_config import load_perception_config


@pytest.fixture(scope="module")
def frames(tmp_path_factory) -> list[tuple[Path, ff.Frame]]:
    """Three saved preview frames, each with at least one tag and one tube, seen as
    through the real preview's field of view (the one detect_image assumes)."""
    folder = tmp_path_factory.mktemp("frames")
    rng = np.random.default_rng(33)
    preview_fov = load_perception_config(config_file("perception.yaml")).horizontal_fov_rad
    saved = []
    while len(saved) < 3:
        frame = ff.random_scene(rng, 250, 250, preview_fov, tag_distance_m=(0.5, 1.5),
                                nuisance=ff.Nuisance(noise_sigma=2.0, jpeg_quality=80))
        if frame.tags and frame.tubes:
            path = folder / f"frame_{len(saved)}.jpg"
            path.write_bytes(frame.jpeg)
            saved.append((path, frame))
    return saved


def test_json_lines_report_the_tubes_and_tags_of_each_file(frames, capsys):
    assert main(["--json"] + [str(path) for path, _ in frames]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == len(frames)
    for line, (path, frame) in zip(lines, frames):
        record = json.loads(line)
        assert record["file"] == str(path)
        assert sorted(t["id"] for t in record["tags"]) == sorted(t.tag_id for t in frame.tags)
        assert sorted(o["colour"] for o in record["objects"]) == sorted(t.colour for t in frame.tubes)
        for tag in record["tags"]:
            assert set(tag) == {"id", "cx", "cy", "corners", "bearing_rad", "distance_m"}
            assert len(tag["corners"]) == 4
            truth = next(t for t in frame.tags if t.tag_id == tag["id"])
            assert tag["distance_m"] == pytest.approx(truth.distance_m, rel=0.1)
        for tube in record["objects"]:
            assert set(tube) == {"colour", "cx", "cy", "area", "bbox", "bearing_rad"}
            assert len(tube["bbox"]) == 4 and tube["area"] > 0


def test_an_unreadable_file_gets_one_error_line_and_the_others_are_processed(frames, tmp_path, capsys):
    corrupt = tmp_path / "corrupt.jpg"
    corrupt.write_bytes(frames[0][0].read_bytes()[:300])
    missing = tmp_path / "missing.jpg"
    names = [str(frames[0][0]), str(missing), str(corrupt), str(frames[1][0])]
    assert main(["--json"] + names) == 1
    captured = capsys.readouterr()
    assert [json.loads(line)["file"] for line in captured.out.splitlines()] == [names[0], names[3]]
    errors = captured.err.splitlines()
    assert errors == [
        f"detect_image: error: {missing}: cannot read (No such file or directory)",
        f"detect_image: error: {corrupt}: truncated JPEG (300 bytes, no end-of-image marker)",
    ]


def test_the_default_output_is_one_readable_line_per_file(frames, capsys):
    path, frame = frames[0]
    assert main([str(path)]) == 0
    (line,) = capsys.readouterr().out.splitlines()
    assert line.startswith(f"{path}: ")
    for tag in frame.tags:
        assert f"tag {tag.tag_id} at " in line
    for tube in frame.tubes:
        assert f"{tube.colour} at (" in line


def test_annotate_writes_each_frame_with_its_detections_drawn(frames, tmp_path, capsys):
    out = tmp_path / "annotated"
    assert main(["--annotate", str(out)] + [str(path) for path, _ in frames]) == 0
    for path, frame in frames:
        drawn = cv2.imread(str(out / f"{path.stem}_annotated.png"))
        assert drawn is not None and drawn.shape == frame.image.shape
        changed = np.any(drawn != frame.image, axis=2)
        x0, y0, x1, y1 = (int(v) for v in frame.tubes[0].box)
        assert changed[max(y0 - 3, 0) : y1 + 3, max(x0 - 3, 0) : x1 + 3].any()
        assert changed.mean() < 0.2  # boxes and labels, not a repainted frame


def test_a_config_holding_only_colours_takes_the_rest_from_the_shipped_file(frames, tmp_path, capsys):
    config = tmp_path / "hsv.yaml"
    config.write_text("colours:\n  pink: {hue: [0, 1], saturation: [255, 255], value: [255, 255]}\n"
                      "  green: {hue: [0, 1], saturation: [255, 255], value: [255, 255]}\n"
                      "  blue: {hue: [0, 1], saturation: [255, 255], value: [255, 255]}\n")
    path, frame = frames[0]
    assert main(["--json", "--config", str(config), str(path)]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["objects"] == []  # the file's ranges, which match nothing here
    assert sorted(t["id"] for t in record["tags"]) == sorted(t.tag_id for t in frame.tags)  # shipped tag settings


def test_a_bad_config_stops_the_tool_with_its_name(frames, tmp_path, capsys):
    config = tmp_path / "room.yaml"
    config.write_text("colours: {pink: {hue: [0, 200], saturation: [0, 255], value: [0, 255]}}\n")
    assert main(["--config", str(config), str(frames[0][0])]) == 2
    assert capsys.readouterr().err.startswith(f"detect_image: error: {config}: ")


def test_the_installed_command_runs(frames):
    command = Path(sys.executable).parent / "detect_image"
    result = subprocess.run([str(command), "--json", str(frames[0][0])], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["file"] == str(frames[0][0])
