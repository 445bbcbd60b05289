"""Output paths: a folder given with a trailing slash is a folder, a symbolic link is
written through, two inputs never write one output, and a path that cannot be written
is refused before the work starts, naming the option; nothing the user had is lost."""
import cv2
import numpy as np
import pytest

from bt_executor.harness.mission_over_dds import reserved_domain
from bt_executor.mains import detect_image_main, executor_main, mission_sim_main, q_learning_main

from bad_input_support import refused


def test_q_learning_out_with_a_trailing_slash_writes_into_that_folder(tmp_path, capsys):
    out = tmp_path / "outdir"

    assert q_learning_main.main(["--offline", "--out", f"{out}/"]) == 0

    assert out.is_dir() and (out / "q_matrix.txt").is_file()
    assert f"saved {out / 'q_matrix.txt'}" in capsys.readouterr().out


def test_q_learning_out_naming_an_existing_folder_writes_into_it_and_keeps_the_rest(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("mine\n")

    assert q_learning_main.main(["--offline", "--out", str(tmp_path)]) == 0

    assert (tmp_path / "q_matrix.txt").is_file() and (tmp_path / "notes.txt").read_text() == "mine\n"


def test_q_learning_out_through_a_symbolic_link_updates_its_target_and_keeps_the_link(tmp_path, capsys):
    target = tmp_path / "store" / "q_matrix.txt"
    target.parent.mkdir()
    target.write_text("old\n")
    link = tmp_path / "link.txt"
    link.symlink_to(target)

    assert q_learning_main.main(["--offline", "--out", str(link)]) == 0

    assert link.is_symlink() and link.resolve() == target
    assert target.read_text() != "old\n" and len(target.read_text().splitlines()) == 64
    assert sorted(p.name for p in target.parent.iterdir()) == ["q_matrix.txt"]



def _frame(path, value):
    path.parent.mkdir(parents=True, exist_ok=True)
    assert cv2.imwrite(str(path), np.full((40, 60, 3), value, np.uint8))
    return str(path)


def test_detect_image_refuses_two_frames_that_would_share_one_annotation_naming_both(tmp_path, capsys):
    first, second = _frame(tmp_path / "a" / "frame.jpg", 40), _frame(tmp_path / "b" / "frame.png", 200)
    annotations = tmp_path / "ann"
    annotations.mkdir()
    earlier = annotations / "frame_annotated.png"
    earlier.write_bytes(b"an earlier annotation")

    error = refused(detect_image_main.main, [first, second, "--annotate", str(annotations)], capsys)

    assert error == (f"detect_image: error: {first} and {second} would both be annotated as {earlier}; annotate "
                     f"them in separate runs with different --annotate folders, or rename one\n")
    assert [p.name for p in annotations.iterdir()] == ["frame_annotated.png"]
    assert earlier.read_bytes() == b"an earlier annotation"


def test_detect_image_annotates_one_frame_given_twice_once(tmp_path, capsys):
    frame = _frame(tmp_path / "frame.png", 90)

    assert detect_image_main.main([frame, frame, "--annotate", str(tmp_path / "ann")]) == 0

    assert [p.name for p in (tmp_path / "ann").iterdir()] == ["frame_annotated.png"]


def test_mission_sim_out_with_frames_no_report_wrote_is_refused_before_the_mission_and_they_stay(
        tmp_path, q_path, robots, capsys):
    out = tmp_path / "p"
    holiday = out / "frames" / "holiday.png"
    holiday.parent.mkdir(parents=True)
    holiday.write_bytes(b"the user's picture")

    error = refused(mission_sim_main.main, ["--q-matrix", str(q_path), "--out", str(out)], capsys)

    assert error == (f"mission_sim: bad input: --out {out}: {holiday} was not written by a mission report and a "
                     f"new report could replace it (1 such file(s) in {holiday.parent}); choose a new or empty "
                     f"folder\n")
    assert robots == [] and holiday.read_bytes() == b"the user's picture"
    assert sorted(p.name for p in out.rglob("*")) == ["frames", "holiday.png"]


@pytest.mark.parametrize("extra", [[], ["--campaign", "200"]], ids=["mission", "campaign"])
def test_mission_sim_out_that_is_a_file_is_refused_before_any_mission(tmp_path, q_path, robots, capsys, extra):
    blocker = tmp_path / "results"
    blocker.write_text("mine\n")

    error = refused(mission_sim_main.main, [*extra, "--q-matrix", str(q_path), "--out", str(blocker)], capsys)

    assert error == f"mission_sim: bad input: --out {blocker} is a file, not a folder\n"
    assert robots == [] and blocker.read_text() == "mine\n"


@pytest.mark.parametrize("option, path, expected", [
    ("--out", "/proc/nope/out", "--out /proc/nope/out: cannot write there ("),
    ("--record", "/proc/nope/run.mcap", "--record /proc/nope/run.mcap: cannot write in /proc/nope ("),
])
def test_mission_sim_output_that_cannot_be_written_is_refused_before_the_mission(q_path, robots, capsys, option,
                                                                                 path, expected):
    error = refused(mission_sim_main.main, ["--q-matrix", str(q_path), option, path], capsys)

    assert error.startswith(f"mission_sim: bad input: {expected}")
    assert robots == []


def test_bt_executor_report_path_that_cannot_be_written_exits_2_naming_the_parameter(q_path, monkeypatch, capsys):
    with reserved_domain() as domain:
        monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
        error = refused(executor_main.main, ["--ros-args", "-p", f"q_matrix_path:={q_path}",
                                             "-p", "report_path:=/proc/nope/r.json"], capsys)

    assert error.startswith("bt_executor: error: parameter bt_executor.report_path /proc/nope/r.json: cannot "
                            "write in /proc/nope (")


def test_bt_executor_report_path_that_is_a_folder_exits_2_naming_the_parameter(tmp_path, q_path, monkeypatch,
                                                                               capsys):
    with reserved_domain() as domain:
        monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
        error = refused(executor_main.main, ["--ros-args", "-p", f"q_matrix_path:={q_path}",
                                             "-p", f"report_path:={tmp_path}"], capsys)

    assert error == f"bt_executor: error: parameter bt_executor.report_path {tmp_path} is a folder, not a file\n"
