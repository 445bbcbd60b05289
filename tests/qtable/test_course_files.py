"""The shipped matrices/ files are the course's files, and a user's own folder loads."""
from pathlib import Path

import numpy as np
import pytest

from bt_executor.common.paths import matrices_dir
from bt_executor.qtable import course_files


def test_shipped_files_equal_what_the_rules_generate():
    for name, table in course_files.generated_tables().items():
        text = (matrices_dir() / name).read_text()
        expected = "".join(" ".join(str(int(v)) for v in row) + "\n" for row in table)
        assert text == expected, name


def test_a_users_matrices_folder_loads_into_the_same_task(tmp_path):
    course_files.write_course_files(tmp_path)
    task = course_files.load_task_model(tmp_path)
    assert task.valid.sum() == 63
    assert np.array_equal(task.action_matrix, course_files.generated_tables()["action_matrix.txt"])


def test_course_files_with_a_trailing_space_still_load(tmp_path):
    course_files.write_course_files(tmp_path)
    path = tmp_path / "actions.txt"
    path.write_text("".join(line + " \n" for line in path.read_text().splitlines()))
    assert course_files.load_task_model(tmp_path).valid.sum() == 63


def test_a_missing_file_is_named(tmp_path):
    course_files.write_course_files(tmp_path)
    (tmp_path / "states.txt").unlink()
    with pytest.raises(course_files.CourseFileError, match="states.txt: file not found"):
        course_files.load_task_model(tmp_path)


def test_a_bad_row_names_file_and_line(tmp_path):
    course_files.write_course_files(tmp_path)
    lines = (tmp_path / "action_matrix.txt").read_text().splitlines()
    lines[4] = lines[4].replace("-1", "x", 1)
    (tmp_path / "action_matrix.txt").write_text("\n".join(lines) + "\n")
    with pytest.raises(course_files.CourseFileError, match=r"action_matrix.txt line 5: 'x' is not an integer"):
        course_files.load_task_model(tmp_path)


def test_actions_out_of_course_order_are_rejected(tmp_path):
    course_files.write_course_files(tmp_path)
    lines = (tmp_path / "actions.txt").read_text().splitlines()
    lines[0], lines[1] = lines[1], lines[0]
    (tmp_path / "actions.txt").write_text("\n".join(lines) + "\n")
    with pytest.raises(course_files.CourseFileError, match="actions.txt line 1"):
        course_files.load_task_model(Path(tmp_path))
