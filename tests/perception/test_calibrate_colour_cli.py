"""``calibrate_colour`` retunes one colour from a frame in one command: the range is
written into the YAML file and the tube it was taken from is then found."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

import frame_factory as ff
from frame_factory import CAMERA_FOV_RAD
from bt_executor.mains.calibrate_colour_main import main
from bt_executor.perception.colour_blobs import detect_tubes, load_hsv_config


@pytest.fixture()
def red_leaning_pink_frame(tmp_path):
    """A frame whose pink tube, under this room's light, reads as hue 174: outside the shipped range."""
    rng = np.random.default_rng(8)
    scene = ff.SceneRenderer(250, 250, CAMERA_FOV_RAD, rng)
    scene.paint_background()
    box = scene.place_cylinder(ff.hsv_to_bgr(174, 190, 220), ff.TUBE_DIAMETER_M, ff.TUBE_HEIGHT_M, 0.8, shiny=False)
    path = tmp_path / "frame.png"
    path.write_bytes(cv2.imencode(".png", np.clip(scene.canvas, 0, 255).astype(np.uint8))[1].tobytes())
    return path, box, scene.camera_matrix


def test_calibrating_makes_the_tube_found_and_keeps_the_rest_of_the_file(red_leaning_pink_frame, tmp_path,
                                                                          perception_config, capsys):
    path, box, camera_matrix = red_leaning_pink_frame
    image = cv2.imread(str(path))
    assert [t for t in detect_tubes(image, camera_matrix, perception_config.hsv) if t.colour == "pink"] == []
    room = tmp_path / "room.yaml"
    assert main([str(path), "--colour", "pink", "--config", str(room)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("pink: {hue: [")
    assert f"created {room} from the shipped defaults" in out and f"wrote {room}" in out
    calibrated = load_hsv_config(room)
    assert calibrated.range_for("green") == perception_config.hsv.range_for("green")
    (tube,) = [t for t in detect_tubes(image, camera_matrix, calibrated) if t.colour == "pink"]
    assert box[0] <= tube.cx <= box[2]


def test_a_dry_run_prints_the_suggestion_and_writes_nothing(red_leaning_pink_frame, tmp_path, capsys):
    path, _, _ = red_leaning_pink_frame
    room = tmp_path / "room.yaml"
    assert main([str(path), "--colour", "pink", "--config", str(room), "--dry-run"]) == 0
    assert "with it, pink tubes in this frame: (" in capsys.readouterr().out
    assert not room.exists()


def test_a_region_with_no_colour_in_it_is_an_error_and_changes_nothing(red_leaning_pink_frame, tmp_path,
                                                                        shipped_yaml_text, capsys):
    path, _, _ = red_leaning_pink_frame
    room = tmp_path / "room.yaml"
    room.write_text(shipped_yaml_text)
    assert main([str(path), "--colour", "pink", "--config", str(room), "--roi", "0,0,20,20"]) == 1
    assert capsys.readouterr().err.startswith(f"calibrate_colour: error: {path}: no pixels with saturation")
    assert room.read_text() == shipped_yaml_text


def test_bad_arguments_are_refused_with_a_usage_error(red_leaning_pink_frame, tmp_path, capsys):
    path, _, _ = red_leaning_pink_frame
    with pytest.raises(SystemExit) as stopped:
        main([str(path), "--colour", "pink", "--roi", "1,2,3"])
    assert stopped.value.code == 2
    assert "--roi: region '1,2,3' is not four integers" in capsys.readouterr().err
    assert main([str(tmp_path / "none.png"), "--colour", "blue", "--config", str(tmp_path / "r.yaml")]) == 2
    assert "none.png: cannot read" in capsys.readouterr().err
    unwritable = tmp_path / "no" / "such" / "folder.yaml"
    assert main([str(path), "--colour", "pink", "--config", str(unwritable)]) == 2
    assert f"calibrate_colour: error: {unwritable}: cannot write (No such file or directory)" in capsys.readouterr().err


def test_a_blob_covering_much_of_the_frame_is_flagged_as_likely_not_a_tube(tmp_path, capsys):
    image = np.full((250, 250, 3), 120, np.uint8)
    image[100:] = ff.hsv_to_bgr(150, 110, 140)  # a pink carpet: the tube's hue, far larger than a tube
    path = tmp_path / "floor.png"
    path.write_bytes(cv2.imencode(".png", image)[1].tobytes())
    assert main([str(path), "--colour", "pink", "--config", str(tmp_path / "room.yaml"), "--dry-run"]) == 0
    assert "warning: that blob covers 60% of the frame; if it is not the tube, give --roi" in capsys.readouterr().err
