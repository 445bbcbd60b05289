"""A colour range suggested from the tube in a frame covers that tube, wraps through
180 when its hue does, and is written into the YAML file in place of one line."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import frame_factory as ff
from frame_factory import CAMERA_FOV_RAD
from bt_executor.perception.camera_model import camera_matrix_from_fov
from bt_executor.perception.colour_blobs import HsvConfig, HsvRange, detect_tubes, load_hsv_config
from bt_executor.perception.config_fields import PerceptionConfigError
from bt_executor.perception.hsv_calibration import (
    CalibrationError,
    WrongColourError,
    check_suggestion,
    parse_roi,
    suggest_hsv_range,
    write_colour_range,
)


def _frame_with(*objects: tuple[tuple[int, int, int, int], tuple[float, float, float]]) -> np.ndarray:
    """A grey frame with shaded upright blocks: ((x, y, w, h), (hue, saturation, value))."""
    image = np.full((250, 250, 3), 120, np.uint8)
    for (x, y, w, h), (hue, saturation, value) in objects:
        for column in range(w):
            shade = 0.6 + 0.4 * np.sin(np.pi * (column + 0.5) / w)  # a cylinder, lit from the front
            image[y : y + h, x + column] = ff.hsv_to_bgr(hue, saturation, value * shade)
    rng = np.random.default_rng(0)
    return np.clip(image + rng.normal(0, 2, image.shape), 0, 255).astype(np.uint8)


def _with_range(config: HsvConfig, new: HsvRange) -> HsvConfig:
    return dataclasses.replace(config, ranges=tuple(new if r.colour == new.colour else r for r in config.ranges))


def test_the_suggestion_covers_the_tube_it_was_taken_from(perception_config):
    image = _frame_with(((100, 50, 16, 120), (62, 180, 200)))
    suggested, sample = suggest_hsv_range(image, "green", perception_config.calibration)
    assert sample.bbox == (100, 50, 16, 120)
    assert suggested.hue[0] <= 62 <= suggested.hue[1] and suggested.hue[1] - suggested.hue[0] < 20
    assert suggested.saturation[0] < 180 and suggested.value[0] < 0.6 * 200
    k = camera_matrix_from_fov(250, 250, CAMERA_FOV_RAD)
    (tube,) = detect_tubes(image, k, _with_range(perception_config.hsv, suggested))
    assert tube.bbox[2:] == (16, 120)


def test_a_tube_whose_hue_straddles_180_gets_a_wrapping_range(perception_config):
    image = _frame_with(((60, 40, 6, 100), (177, 200, 220)), ((66, 40, 6, 100), (1, 200, 220)))
    suggested, _ = suggest_hsv_range(image, "pink", perception_config.calibration)
    assert suggested.hue_wraps
    assert suggested.contains_hue(np.array([176, 178, 179, 0, 1, 3])).all()
    assert not suggested.contains_hue(np.array([150, 20])).any()


def test_a_pink_straddling_180_is_pink_and_an_orange_blob_is_not_blue(perception_config):
    pink_image = _frame_with(((60, 40, 6, 100), (177, 200, 220)), ((66, 40, 6, 100), (1, 200, 220)))
    pink, sample = suggest_hsv_range(pink_image, "pink", perception_config.calibration)
    assert check_suggestion(pink, sample, perception_config.hsv.ranges) == []
    orange_image = _frame_with(((20, 60, 80, 60), (15, 220, 230)))
    orange, sample = suggest_hsv_range(orange_image, "blue", perception_config.calibration)
    with pytest.raises(WrongColourError, match=r"has hue 15, which is not blue \(hue 85..135\)"):
        check_suggestion(orange, sample, perception_config.hsv.ranges)


def test_the_largest_saturated_blob_wins_unless_a_region_is_given(perception_config):
    image = _frame_with(((20, 60, 80, 60), (15, 220, 230)), ((180, 50, 10, 90), (108, 200, 200)))
    orange, _ = suggest_hsv_range(image, "blue", perception_config.calibration)
    assert orange.hue[0] <= 15 <= orange.hue[1]
    blue, sample = suggest_hsv_range(image, "blue", perception_config.calibration, roi=(170, 40, 30, 110))
    assert blue.hue[0] <= 108 <= blue.hue[1] and sample.bbox == (180, 50, 10, 90)


def test_a_region_outside_the_frame_or_without_colour_is_an_error(perception_config):
    image = _frame_with()
    with pytest.raises(CalibrationError, match="reaches outside the 250x250 frame"):
        suggest_hsv_range(image, "pink", perception_config.calibration, roi=(200, 0, 100, 10))
    with pytest.raises(CalibrationError, match="no pixels with saturation"):
        suggest_hsv_range(image, "pink", perception_config.calibration)


@pytest.mark.parametrize("text", ["1,2,3", "a,b,c,d", "1,2,0,4", "-1,2,3,4", "1,2,3,4,5"])
def test_a_malformed_region_is_refused(text):
    with pytest.raises(ValueError, match="region"):
        parse_roi(text)


def test_parse_roi_reads_x_y_w_h():
    assert parse_roi("10,20,30,40") == (10, 20, 30, 40)


def test_writing_a_range_changes_one_line_and_keeps_the_comments(tmp_path, shipped_yaml_text):
    path = tmp_path / "room.yaml"
    path.write_text(shipped_yaml_text)
    new = HsvRange("blue", (95, 121), (110, 255), (60, 255))
    assert write_colour_range(path, new) is True
    before, after = shipped_yaml_text.splitlines(), path.read_text().splitlines()
    changed = [(a, b) for a, b in zip(before, after) if a != b]
    assert len(before) == len(after) and len(changed) == 1
    assert changed[0][1] == "  blue: {hue: [95, 121], saturation: [110, 255], value: [60, 255]}"
    assert load_hsv_config(path).range_for("blue") == new


def test_a_file_laid_out_in_blocks_is_rewritten_whole(tmp_path, shipped_yaml_text, perception_config):
    path = tmp_path / "room.yaml"
    block_style = shipped_yaml_text.replace(
        "  green: {hue: [38, 85], saturation: [95, 255], value: [50, 255]}",
        "  green:\n    hue: [38, 85]\n    saturation: [95, 255]\n    value: [50, 255]",
    )
    assert block_style != shipped_yaml_text
    path.write_text(block_style)
    new = HsvRange("green", (40, 80), (100, 255), (55, 255))
    assert write_colour_range(path, new) is False
    reloaded = load_hsv_config(path)
    assert reloaded.range_for("green") == new
    assert reloaded.range_for("pink") == perception_config.hsv.range_for("pink")


def test_a_range_the_file_cannot_hold_leaves_the_file_untouched(tmp_path, shipped_yaml_text):
    path = tmp_path / "room.yaml"
    path.write_text(shipped_yaml_text)
    with pytest.raises(PerceptionConfigError, match=r"colours\.pink\.hue: 200 is outside"):
        write_colour_range(path, HsvRange("pink", (150, 200), (80, 255), (50, 255)))
    assert path.read_text() == shipped_yaml_text
