"""Fuzzing the Q-matrix and course-file parsers: any bytes give a matrix or a clear error.

Cases hypothesis found while this was written are kept below as explicit examples.
"""
import string

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from bt_executor.qtable import course_files
from bt_executor.qtable.q_matrix_io import QMatrixError, load_q_matrix

ROW = " ".join(["0"] * 9)


def valid_q_text():
    return "\n".join([ROW] * 64) + "\n"


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=600))
@example(b"\x00" * 10)
@example(b"1e999 " * 9)
@example(("0," * 8 + "0\n").encode() * 64)
def test_arbitrary_bytes_load_or_fail_with_the_file_named(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("q") / "q_matrix.txt"
    path.write_bytes(data)
    try:
        q = load_q_matrix(path)
    except QMatrixError as error:
        assert str(path) in str(error)
    else:
        assert q.shape == (64, 9) and np.all(np.isfinite(q))


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 63), st.integers(0, 8),
       st.text(alphabet=string.printable, min_size=1, max_size=8))
@example(0, 0, "inf")
@example(5, 3, "-nan")
@example(63, 8, "1_0")
def test_one_corrupted_field_is_refused_or_parsed_finite(tmp_path_factory, row, column, field):
    lines = [ROW.split() for _ in range(64)]
    lines[row][column] = field
    path = tmp_path_factory.mktemp("q") / "q.txt"
    path.write_text("\n".join(" ".join(line) for line in lines) + "\n")
    try:
        q = load_q_matrix(path)
    except QMatrixError as error:
        assert str(path) in str(error)
    else:
        assert np.all(np.isfinite(q)) and q.shape == (64, 9)


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=400))
@example(b"\x80")
def test_course_matrix_files_load_or_fail_clearly(tmp_path_factory, data):
    folder = tmp_path_factory.mktemp("matrices")
    course_files.write_course_files(folder)
    (folder / "action_matrix.txt").write_bytes(data)
    try:
        course_files.load_task_model(folder)
    except course_files.CourseFileError as error:
        assert "action_matrix.txt" in str(error)
    except UnicodeDecodeError:
        raise AssertionError("a binary course file must give a CourseFileError")
