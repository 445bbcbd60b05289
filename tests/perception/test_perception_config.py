"""The whole perception YAML file loads into one checked record; any bad key is
reported with the file and its dotted name."""
from __future__ import annotations

import math

import pytest
import yaml

from bt_executor.common.paths import config_file
from bt_executor.perception.aruco_tags import DetectorTuning
from bt_executor.perception.config_fields import PerceptionConfigError
from bt_executor.perception.perception_config import load_perception_config


def test_the_shipped_file_holds_the_simulator_tag_size_the_course_ids_and_the_range_window(perception_config):
    assert perception_config.tags.side_m == 0.20
    assert perception_config.tags.accepted_ids == (1, 2, 3)
    assert 0.0 < perception_config.lidar.window_rad < 0.5
    # The cropped 250x250 preview's, not the full sensor's 69 degrees.
    assert perception_config.horizontal_fov_rad == pytest.approx(math.radians(42.0))


def test_the_shipped_file_tunes_the_detector_to_one_7_px_window_a_second_look_and_the_measured_rates(
        perception_config):
    assert perception_config.tags.detector == DetectorTuning(
        adaptive_threshold_window_px=7, min_marker_distance_rate=0.05, min_marker_perimeter_rate=0.1,
        blur_window_px=17, blur_cell_margin_rate=0.3, blur_border_error_rate=0.5, blur_min_streak_px=2.5,
        smear_min_streak_px=3.0, smear_sharpen_streaks_px=(5.0, 8.0), smear_noise_ratio=0.02, smear_window_px=13,
        smear_quad_constant=3.0, smear_fit_streaks_px=(3.0, 7.5), smear_max_fits=3, smear_max_bit_error=0.15,
        smear_max_fit_error=0.15, smear_min_contrast=20.0,
    )


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("lidar:", "lidra:", r"unknown section lidra in the top level; expected colours, blobs, tags, camera, lidar"),
        ("  side_m: 0.20", "  side_m: -0.20", r"tags\.side_m: must be in \[0\.001, 10\] m, got -0\.2"),
        ("  accepted_ids: [1, 2, 3]", "  accepted_ids: [1, 99]", r"tags\.accepted_ids: 99 is outside 0\.\.49"),
        ("  accepted_ids: [1, 2, 3]", "  accepted_ids: []", r"tags\.accepted_ids: expected a non-empty list"),
        ("    min_marker_perimeter_rate:", "    min_marker_perimeter_ratio:",
         r"unknown key min_marker_perimeter_ratio in tags\.detector; expected adaptive_threshold_window_px, "),
        ("    adaptive_threshold_window_px: 7", "    adaptive_threshold_window_px: 1",
         r"tags\.detector\.adaptive_threshold_window_px: 1 is outside 3\.\.99"),
        ("    adaptive_threshold_window_px: 7", "    adaptive_threshold_window_px: 8",
         r"tags\.detector\.adaptive_threshold_window_px: expected an odd number of pixels, got 8"),
        ("    adaptive_threshold_window_px: 7", "    adaptive_threshold_window_px: 7.0",
         r"tags\.detector\.adaptive_threshold_window_px: expected an integer, got 7\.0"),
        ("    blur_window_px: 17", "    blur_window_px: 16",
         r"tags\.detector\.blur_window_px: expected an odd number of pixels, got 16"),
        ("    blur_cell_margin_rate: 0.3", "    blur_cell_margin_rate: 0.6",
         r"tags\.detector\.blur_cell_margin_rate: 0\.6 is outside 0\.\.0\.5"),
        ("    blur_min_streak_px: 2.5", "    blur_min_streak_px: -1",
         r"tags\.detector\.blur_min_streak_px: -1 is outside 0\.\.20"),
        ("    smear_min_streak_px: 3.0", "    smear_min_streak_px: 30",
         r"tags\.detector\.smear_min_streak_px: 30 is outside 0\.\.20"),
        ("    smear_sharpen_streaks_px: [5.0, 8.0]", "    smear_sharpen_streaks_px: [8.0, 5.0]",
         r"tags\.detector\.smear_sharpen_streaks_px: must be \[low, high\] with low <= high"),
        ("    smear_sharpen_streaks_px: [5.0, 8.0]", "    smear_sharpen_streaks_px: [0.0, 8.0]",
         r"tags\.detector\.smear_sharpen_streaks_px: 0 is outside 1\.\.20"),
        ("    smear_noise_ratio: 0.02", "    smear_noise_ratio: 0",
         r"tags\.detector\.smear_noise_ratio: must be positive, got 0"),
        ("    smear_window_px: 13", "    smear_window_px: 12",
         r"tags\.detector\.smear_window_px: expected an odd number of pixels, got 12"),
        ("    smear_fit_streaks_px: [3.0, 7.5]", "    smear_fit_streaks_px: [3.0]",
         r"tags\.detector\.smear_fit_streaks_px: expected 2 numbers, got 1"),
        ("    smear_max_fits: 3", "    smear_max_fits: 2.5",
         r"tags\.detector\.smear_max_fits: expected an integer, got 2\.5"),
        ("    smear_max_bit_error: 0.15", "    smear_max_bit_error: 0.6",
         r"tags\.detector\.smear_max_bit_error: 0\.6 is outside 0\.\.0\.5"),
        ("    smear_min_contrast: 20", "    smear_min_contrast: 300",
         r"tags\.detector\.smear_min_contrast: 300 is outside 0\.\.255"),
        ("    min_marker_distance_rate: 0.05", "    min_marker_distance_rate: 0",
         r"tags\.detector\.min_marker_distance_rate: must be positive, got 0"),
        ("    min_marker_perimeter_rate: 0.1", "    min_marker_perimeter_rate: 5",
         r"tags\.detector\.min_marker_perimeter_rate: 5 is outside 0\.\.4"),
        ("  horizontal_fov_deg: 42.0", "  horizontal_fov_deg: 250", r"camera\.horizontal_fov_deg: 250 is outside"),
        ("  window_rad: 0.0873", "  window_rad: fast", r"lidar\.window_rad: expected a finite number, got 'fast'"),
        ("  trim_percent: 2.0", "  trim_percent: 40", r"calibration\.trim_percent: 40 is outside"),
    ],
)
def test_a_bad_key_is_reported_with_the_file_and_its_name(tmp_path, shipped_yaml_text, old, new, message):
    assert old in shipped_yaml_text
    path = tmp_path / "perception.yaml"
    path.write_text(shipped_yaml_text.replace(old, new, 1))
    with pytest.raises(PerceptionConfigError, match=rf"^{path}: {message}"):
        load_perception_config(path)


def test_a_file_whose_top_level_is_not_a_mapping_is_reported(tmp_path):
    path = tmp_path / "perception.yaml"
    path.write_text("- pink\n- green\n")
    with pytest.raises(PerceptionConfigError, match=rf"^{path}: expected a mapping"):
        load_perception_config(path)


def test_sections_a_file_leaves_out_come_from_the_fallback(tmp_path, perception_config):
    path = tmp_path / "tags_only.yaml"
    path.write_text("tags: {side_m: 0.1, accepted_ids: [4, 5]}\n")
    with pytest.raises(PerceptionConfigError, match=rf"^{path}: [a-z]+: missing"):
        load_perception_config(path)
    merged = load_perception_config(path, fallback=config_file("perception.yaml"))
    assert (merged.tags.side_m, merged.tags.accepted_ids) == (0.1, (4, 5))
    assert merged.tags.detector == perception_config.tags.detector
    assert merged.hsv == perception_config.hsv and merged.lidar == perception_config.lidar


def test_a_tags_section_without_detector_takes_the_tuning_from_the_fallback_only(tmp_path, shipped_yaml_text,
                                                                                  perception_config):
    data = yaml.safe_load(shipped_yaml_text)
    del data["tags"]["detector"]
    path = tmp_path / "perception.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(PerceptionConfigError, match=rf"^{path}: tags\.detector: missing$"):
        load_perception_config(path)
    merged = load_perception_config(path, fallback=config_file("perception.yaml"))
    assert merged.tags.detector == perception_config.tags.detector


def test_a_users_detector_tuning_replaces_the_fallbacks_whole(tmp_path):
    path = tmp_path / "tags_only.yaml"
    path.write_text("tags: {side_m: 0.1, accepted_ids: [4, 5], detector: {adaptive_threshold_window_px: 9}}\n")
    with pytest.raises(PerceptionConfigError, match=rf"^{path}: tags\.detector\.min_marker_distance_rate: missing"):
        load_perception_config(path, fallback=config_file("perception.yaml"))
