"""Tube segmentation: HSV ranges from YAML (errors name the file and key), cleaned
masks, a minimum size, one detection per tube with its colour, box, area, and bearing
positive to the left; red, orange, brown, white and black objects are not tubes."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import frame_factory as ff
from frame_factory import CAMERA_FOV_RAD
from bt_executor.perception.camera_model import bearing_from_pixel, camera_matrix_from_fov
from bt_executor.perception.colour_blobs import HsvRange, detect_tubes, load_hsv_config
from bt_executor.perception.config_fields import PerceptionConfigError


@pytest.fixture(scope="session")
def hsv(perception_config):
    return perception_config.hsv


def _flat_frame(width: int = 250, height: int = 250, grey: int = 128) -> np.ndarray:
    return np.full((height, width, 3), grey, np.uint8)


# --- the configuration file ---------------------------------------------------


def test_the_shipped_file_has_a_range_for_each_tube_colour(hsv):
    assert [r.colour for r in hsv.ranges] == ["pink", "green", "blue"]


def test_a_hue_range_with_low_above_high_wraps_through_180():
    wrapping = HsvRange("pink", (170, 10), (0, 255), (0, 255))
    hues = np.array([0, 5, 10, 11, 100, 169, 170, 179])
    assert wrapping.hue_wraps
    assert wrapping.contains_hue(hues).tolist() == [True, True, True, False, False, False, True, True]


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("pink: {hue: [140, 171]", "pink: {hue: [140, 190]", r"colours\.pink\.hue: 190 is outside 0\.\.180"),
        ("saturation: [95, 255], value: [50, 255]}\n  blue",
         "saturation: [95, 300], value: [50, 255]}\n  blue", r"colours\.green\.saturation: 300 is outside 0\.\.255"),
        ("  blue: {", "  purple: {", r"unknown colour purple in colours"),
        ("value: [50, 255]}\n\n", "value: [-5, 255]}\n\n", r"colours\.blue\.value: -5 is outside 0\.\.255"),
        ("saturation: [80, 255]", "saturation: [200, 100]", r"colours\.pink\.saturation: low 200 is above high 100"),
        ("min_area_fraction:", "min_area_fractoin:", r"unknown key min_area_fractoin in blobs"),
        ("pink: {hue: [140, 171]", "pink: {hue: 140", r"colours\.pink\.hue: expected a pair"),
    ],
)
def test_a_bad_value_is_reported_with_the_file_and_the_key(tmp_path, shipped_yaml_text, old, new, message):
    assert old in shipped_yaml_text
    path = tmp_path / "room.yaml"
    path.write_text(shipped_yaml_text.replace(old, new, 1))
    with pytest.raises(PerceptionConfigError, match=rf"^{path}: .*{message}"):
        load_hsv_config(path)


def test_a_missing_colour_is_reported(tmp_path, shipped_yaml_text):
    path = tmp_path / "room.yaml"
    lines = [line for line in shipped_yaml_text.splitlines() if not line.startswith("  green:")]
    path.write_text("\n".join(lines))
    with pytest.raises(PerceptionConfigError, match=rf"^{path}: colours\.green: missing"):
        load_hsv_config(path)


def test_a_missing_or_broken_file_is_reported_by_name(tmp_path):
    with pytest.raises(PerceptionConfigError, match=rf"^{tmp_path / 'nope.yaml'}: file not found"):
        load_hsv_config(tmp_path / "nope.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text("colours: {pink: [\n")
    with pytest.raises(PerceptionConfigError, match=rf"^{broken}: not valid YAML"):
        load_hsv_config(broken)


# --- blobs on drawn frames ----------------------------------------------------


def test_a_solid_tube_gives_its_exact_box_area_centroid_and_bearing(hsv):
    image = _flat_frame()
    image[40:140, 60:74] = ff.hsv_to_bgr(160, 200, 220)  # pink, 14 x 100 px
    k = camera_matrix_from_fov(250, 250, CAMERA_FOV_RAD)
    (tube,) = detect_tubes(image, k, hsv)
    assert tube.colour == "pink"
    assert tube.bbox == (60, 40, 14, 100)
    assert tube.area == 1400 - 4  # the opening's cross-shaped kernel rounds off the four corners
    assert (tube.cx, tube.cy) == pytest.approx((66.5, 89.5))
    assert tube.bearing_rad == pytest.approx(bearing_from_pixel(66.5, k))
    assert tube.bearing_rad > 0.0  # left of the image centre


def test_blobs_smaller_than_the_minimum_share_of_the_frame_are_dropped(hsv):
    image = _flat_frame()
    image[40:45, 60:65] = ff.hsv_to_bgr(60, 200, 200)  # 25 px of green
    image[100:130, 150:154] = ff.hsv_to_bgr(110, 200, 200)  # 120 px of blue
    k = camera_matrix_from_fov(250, 250, CAMERA_FOV_RAD)
    assert [t.colour for t in detect_tubes(image, k, hsv)] == ["blue"]
    assert hsv.min_area_fraction * 250 * 250 > 25


def test_detections_come_largest_first(hsv):
    image = _flat_frame()
    image[20:60, 20:30] = ff.hsv_to_bgr(60, 200, 200)
    image[20:200, 100:120] = ff.hsv_to_bgr(110, 200, 200)
    image[20:120, 200:215] = ff.hsv_to_bgr(160, 200, 220)
    tubes = detect_tubes(image, camera_matrix_from_fov(250, 250, CAMERA_FOV_RAD), hsv)
    assert [t.colour for t in tubes] == ["blue", "pink", "green"]


def test_a_red_object_is_pink_only_when_pinks_range_is_made_to_wrap_past_180(hsv):
    image = _flat_frame()
    image[40:140, 100:120] = ff.hsv_to_bgr(177, 210, 220)
    k = camera_matrix_from_fov(250, 250, CAMERA_FOV_RAD)
    assert detect_tubes(image, k, hsv) == []
    wrapping = HsvRange("pink", (165, 5), (80, 255), (50, 255))
    ranges = tuple(wrapping if r.colour == "pink" else r for r in hsv.ranges)
    widened = dataclasses.replace(hsv, ranges=ranges)
    assert [t.colour for t in detect_tubes(image, k, widened)] == ["pink"]


def test_a_frame_that_is_not_an_image_is_refused(hsv):
    with pytest.raises(ValueError, match="HxWx3 uint8"):
        detect_tubes(np.zeros((10, 10), np.uint8), np.eye(3), hsv)


# --- rendered tubes -----------------------------------------------------------


@pytest.mark.parametrize("colour", ["pink", "green", "blue"])
@pytest.mark.parametrize("brightness", [0.6, 1.0, 1.4])
def test_a_rendered_tube_is_found_once_in_dim_and_bright_light(hsv, colour, brightness):
    rng = np.random.default_rng(hash((colour, brightness)) % 2**32)
    nuisance = ff.Nuisance(brightness=brightness, noise_sigma=3.0, jpeg_quality=40)
    frame = ff.single_tube_frame(colour, 1.2, 250, 250, CAMERA_FOV_RAD, rng, nuisance=nuisance)
    (truth,) = frame.tubes
    tubes = detect_tubes(frame.image, frame.camera_matrix, hsv)
    assert [t.colour for t in tubes] == [colour]
    assert truth.contains(tubes[0].cx, tubes[0].cy, slack=0.0)
    true_bearing = bearing_from_pixel((truth.box[0] + truth.box[2]) / 2, frame.camera_matrix)
    assert tubes[0].bearing_rad == pytest.approx(true_bearing, abs=0.01)


def test_a_near_tube_split_by_its_highlight_is_one_detection(hsv):
    for seed in range(6):
        rng = np.random.default_rng(seed)
        scene = ff.SceneRenderer(640, 480, CAMERA_FOV_RAD, rng)
        scene.paint_background()
        box = scene.place_cylinder(ff.hsv_to_bgr(160, 200, 230), ff.TUBE_DIAMETER_M, ff.TUBE_HEIGHT_M, 0.35, shiny=True)
        assert box is not None
        image = scene.picture(ff.Nuisance(jpeg_quality=40))
        tubes = detect_tubes(image, scene.camera_matrix, hsv)
        assert len(tubes) == 1, f"seed {seed}: {tubes}"


def test_two_tubes_of_one_colour_apart_stay_two(hsv):
    image = _flat_frame()
    image[60:160, 50:60] = ff.hsv_to_bgr(60, 200, 200)
    image[70:170, 90:100] = ff.hsv_to_bgr(60, 200, 200)  # same size, 3 widths apart, lower
    tubes = detect_tubes(image, camera_matrix_from_fov(250, 250, CAMERA_FOV_RAD), hsv)
    assert len(tubes) == 2


def test_a_standing_tube_joined_to_a_flat_thing_of_its_colour_behind_it_is_told_apart(hsv):
    # Randomized seed 3640: a tube in front of the pink decoy made one 65x117 px blob.
    image = _flat_frame()
    image[60:177, 110:128] = ff.hsv_to_bgr(160, 200, 220)  # the tube, 18 x 117 px
    image[125:143, 100:175] = ff.hsv_to_bgr(160, 200, 220)  # the decoy behind it, 75 x 18 px

    tubes = detect_tubes(image, camera_matrix_from_fov(250, 250, CAMERA_FOV_RAD), hsv)

    left, tube, right = sorted(tubes, key=lambda t: t.bbox[0])
    assert tube.bbox == (110, 60, 18, 117)
    # The closing rounds the corners where the decoy meets the tube by a row or so.
    for piece, (x, width) in ((left, (100, 10)), (right, (128, 47))):
        assert piece.bbox[0] == x and piece.bbox[2] == width and abs(piece.bbox[1] - 125) <= 2 and piece.bbox[3] <= 22


@pytest.mark.parametrize("box", [(100, 125, 90, 20), (100, 60, 18, 117)], ids=["lying across", "standing"])
def test_a_blob_without_a_narrow_run_of_full_columns_stays_whole(hsv, box):
    x, y, w, h = box
    image = _flat_frame()
    image[y:y + h, x:x + w] = ff.hsv_to_bgr(160, 200, 220)

    (tube,) = detect_tubes(image, camera_matrix_from_fov(250, 250, CAMERA_FOV_RAD), hsv)

    assert tube.bbox == box


def test_red_orange_brown_white_and_black_objects_are_not_tubes(hsv):
    rng = np.random.default_rng(3)
    for _ in range(20):
        scene = ff.SceneRenderer(250, 250, CAMERA_FOV_RAD, rng)
        scene.paint_background()
        for name in ff.DISTRACTOR_HSV:
            hue, saturation, value = (rng.uniform(*bounds) for bounds in ff.DISTRACTOR_HSV[name])
            scene.place_cylinder(ff.hsv_to_bgr(hue, saturation, value), 0.06, 0.25, rng.uniform(0.4, 2.0),
                                 shiny=True)
        image = scene.picture(ff.random_nuisance(rng, scene.camera_matrix))
        assert detect_tubes(image, scene.camera_matrix, hsv) == []
