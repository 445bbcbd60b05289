"""Files are replaced whole: a reader sees the old content or the new one."""
import os

import pytest

from bt_executor.common.atomic_files import atomic_write_bytes, atomic_write_text


def test_files_are_replaced_whole_and_keep_their_permissions(tmp_path):
    path = tmp_path / "perception.yaml"
    path.write_text("old\n")
    path.chmod(0o600)
    atomic_write_text(path, "new\n")
    assert path.read_text() == "new\n"
    assert path.stat().st_mode & 0o777 == 0o600
    assert [p.name for p in tmp_path.iterdir()] == ["perception.yaml"]


def test_a_new_file_gets_the_mode_the_umask_gives(tmp_path):
    mask = os.umask(0o022)
    try:
        path = atomic_write_bytes(tmp_path / "tree.dot", b"digraph {}")
    finally:
        os.umask(mask)
    assert path.read_bytes() == b"digraph {}"
    assert path.stat().st_mode & 0o777 == 0o644


def test_a_missing_folder_is_an_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        atomic_write_text(tmp_path / "no" / "such" / "folder.yaml", "x")


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "q_matrix.txt"
    path.write_text("old\n")
    with pytest.raises(TypeError):
        atomic_write_bytes(path, "not bytes")
    assert path.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["q_matrix.txt"]


def test_a_symbolic_link_is_written_through_and_stays_a_link(tmp_path):
    target = tmp_path / "real.txt"
    target.write_text("old\n")
    target.chmod(0o640)
    link = tmp_path / "link.txt"
    link.symlink_to(target)
    assert atomic_write_text(link, "new\n") == link
    assert link.is_symlink() and target.read_text() == "new\n"
    assert target.stat().st_mode & 0o777 == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.txt", "real.txt"]
