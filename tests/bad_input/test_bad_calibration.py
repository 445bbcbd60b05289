"""``calibrate_colour`` with input that would spoil the perception config: a blob of
another colour taken for the tube (refused, exit 1), a range reaching into another
tube's (written with a warning), a read-only config (refused, exit 2, unchanged) and
a region outside the frame (exit 2, as its help says for bad input)."""
import cv2
import numpy as np
import pytest

from bt_executor.common.paths import config_file
from bt_executor.mains.calibrate_colour_main import main
from bt_executor.perception.colour_blobs import load_hsv_config

from bad_input_support import refused


def hsv_bgr(hue, saturation, value):
    return cv2.cvtColor(np.uint8([[[hue, saturation, value]]]), cv2.COLOR_HSV2BGR)[0, 0]


def frame(tmp_path, *blocks):
    """A grey 250x250 PNG with flat blocks ((x, y, w, h), (hue, saturation, value))."""
    image = np.full((250, 250, 3), 120, np.uint8)
    for (x, y, w, h), hsv in blocks:
        image[y:y + h, x:x + w] = hsv_bgr(*hsv)
    path = tmp_path / "frame.png"
    path.write_bytes(cv2.imencode(".png", image)[1].tobytes())
    return path


@pytest.fixture
def room(tmp_path):
    path = tmp_path / "room.yaml"
    path.write_bytes(config_file("perception.yaml").read_bytes())
    return path


ORANGE_DECOY = ((20, 60, 80, 60), (12, 220, 230))
GREEN_TUBE = ((180, 50, 12, 90), (60, 200, 200))


def test_an_orange_decoy_is_not_taken_for_the_green_tube(tmp_path, room, capsys):
    image = frame(tmp_path, ORANGE_DECOY, GREEN_TUBE)
    before = room.read_bytes()

    assert main([str(image), "--colour", "green", "--config", str(room)]) == 1

    error = capsys.readouterr().err
    assert error.startswith(f"calibrate_colour: error: {image}: the largest saturated blob (80x60 at (20, 60)) "
                            "has hue 12, which is not green (hue 28..90); give --roi around the green tube")
    assert error.count("\n") == 1
    assert room.read_bytes() == before


def test_with_a_region_around_the_tube_the_green_range_is_written(tmp_path, room, capsys):
    image = frame(tmp_path, ORANGE_DECOY, GREEN_TUBE)

    assert main([str(image), "--colour", "green", "--config", str(room), "--roi", "170,40,30,110"]) == 0

    green = load_hsv_config(room).range_for("green")
    assert green.hue[0] <= 60 <= green.hue[1]
    assert "warning" not in capsys.readouterr().err


def test_a_range_reaching_into_another_tubes_is_written_with_a_warning(tmp_path, room, capsys):
    image = frame(tmp_path, ((100, 50, 12, 90), (88, 200, 200)))  # a blue tube leaning to cyan

    assert main([str(image), "--colour", "blue", "--config", str(room)]) == 0

    blue = load_hsv_config(room).range_for("blue")
    assert blue.hue[0] <= 85  # reaches into green's [38, 85]
    error = capsys.readouterr().err
    assert f"calibrate_colour: warning: the blue hue [{blue.hue[0]}, {blue.hue[1]}] overlaps green's [38, 85]" in error
    assert "recalibrate green" in error


def test_a_read_only_config_is_refused_and_left_as_it_was(tmp_path, room, capsys):
    image = frame(tmp_path, GREEN_TUBE)
    room.chmod(0o444)
    before = (room.read_bytes(), room.stat().st_ino)

    error = refused(main, [str(image), "--colour", "green", "--config", str(room)], capsys)

    assert f"calibrate_colour: error: {room}: cannot write (the file is read-only" in error
    assert (room.read_bytes(), room.stat().st_ino) == before  # not replaced through a rename
    assert room.stat().st_mode & 0o777 == 0o444
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frame.png", "room.yaml"]


def test_a_region_outside_the_frame_is_bad_input(tmp_path, room, capsys):
    image = frame(tmp_path, GREEN_TUBE)
    before = room.read_bytes()

    error = refused(main, [str(image), "--colour", "green", "--config", str(room), "--roi", "200,0,100,10"], capsys)

    assert error.startswith(f"calibrate_colour: error: {image}: --roi: region 200,0,100,10 reaches outside "
                            "the 250x250 frame")
    assert room.read_bytes() == before
