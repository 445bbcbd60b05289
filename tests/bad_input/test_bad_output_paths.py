"""Output paths: a folder given with a trailing slash is a folder, a symbolic link is
written through, two inputs never write one output, and a path that cannot be written
is refused before the work starts, naming the option; nothing the user had is lost."""
import cv2
import numpy as np

from bt_executor import detect_image_main, q_learning_main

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
