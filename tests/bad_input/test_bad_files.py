"""A path that is not a regular file (a FIFO would block the reader for ever, a device
such as /dev/zero never ends), or a file far larger than any config or matrix, is
refused with one line naming the file, exit 2, by every reader of user files; a binary
file is named too."""
import os

import pytest

from bt_executor.mains import calibrate_colour_main, detect_image_main, mission_sim_main, q_learning_main

from bad_input_support import refused


@pytest.fixture
def fifo(tmp_path):
    path = tmp_path / "pipe.txt"
    os.mkfifo(path)
    return path


@pytest.fixture
def huge(tmp_path):
    path = tmp_path / "huge.txt"
    with path.open("wb") as stream:
        stream.truncate(2 << 20)  # sparse: costs no disk
    return path


def special_files(fifo, huge):
    return {"fifo": (fifo, "not a regular file (a FIFO)"),
            "device": ("/dev/zero", "not a regular file (a character device)"),
            "folder": (fifo.parent, "not a regular file (a folder)"),
            "huge": (huge, "larger than the 1 MiB accepted")}


@pytest.mark.parametrize("kind", ["fifo", "device", "folder", "huge"])
def test_mission_sim_refuses_a_q_matrix_that_is_not_a_sane_regular_file(fifo, huge, robots, capsys, kind):
    path, reason = special_files(fifo, huge)[kind]

    error = refused(mission_sim_main.main, ["--q-matrix", str(path)], capsys)

    assert error.startswith(f"mission_sim: bad input: {path}: Q-matrix file cannot be read") and reason in error
    assert robots == []


@pytest.mark.parametrize("option", ["--mission-config", "--hsv"])
@pytest.mark.parametrize("kind", ["fifo", "device", "huge"])
def test_mission_sim_refuses_a_config_that_is_not_a_sane_regular_file(fifo, huge, q_path, robots, capsys,
                                                                     option, kind):
    path, reason = special_files(fifo, huge)[kind]

    error = refused(mission_sim_main.main, ["--q-matrix", str(q_path), option, str(path)], capsys)

    assert str(path) in error and reason in error
    assert robots == []


def test_a_binary_mission_config_is_named(tmp_path, q_path, robots, capsys):
    binary = tmp_path / "mission.yaml"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe")

    error = refused(mission_sim_main.main, ["--q-matrix", str(q_path), "--mission-config", str(binary)], capsys)

    assert f"{binary}: not UTF-8 text" in error
    assert robots == []


@pytest.mark.parametrize("kind", ["fifo", "device", "huge"])
def test_q_learning_refuses_a_course_matrix_that_is_not_a_sane_regular_file(tmp_path, fifo, huge, capsys, kind):
    path, reason = special_files(fifo, huge)[kind]
    matrices = tmp_path / "matrices"
    matrices.mkdir()
    (matrices / "actions.txt").symlink_to(path)
    out = tmp_path / "q.txt"

    error = refused(q_learning_main.main, ["--offline", "--matrices", str(matrices), "--out", str(out)], capsys)

    assert str(matrices / "actions.txt") in error and reason in error
    assert not out.exists()


@pytest.mark.parametrize("kind", ["fifo", "device"])
def test_detect_image_and_calibrate_colour_refuse_a_frame_that_is_not_a_regular_file(tmp_path, fifo, huge,
                                                                                     capsys, kind):
    path, reason = special_files(fifo, huge)[kind]
    config = tmp_path / "room.yaml"

    assert detect_image_main.main([str(path)]) == 1  # its help: an unreadable frame is skipped, exit 1
    assert f"detect_image: error: {path}: cannot read ({reason})" in capsys.readouterr().err
    error = refused(calibrate_colour_main.main, [str(path), "--colour", "pink", "--config", str(config)], capsys)
    assert str(path) in error and reason in error
    assert not config.exists()
