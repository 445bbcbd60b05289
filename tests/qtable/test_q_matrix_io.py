"""q_matrix.txt loads in the formats earlier solutions wrote and rejects bad files clearly."""
import numpy as np
import pytest

from bt_executor.qtable.q_matrix_io import QMatrixError, load_q_matrix, save_q_matrix
from bt_executor.qtable.training import train_offline


@pytest.fixture(scope="session")
def q():
    return train_offline(seed=0).q


def test_save_then_load_round_trips_exactly(tmp_path, q):
    path = save_q_matrix(tmp_path / "q_matrix.txt", q)
    assert np.array_equal(load_q_matrix(path), q)
    assert len(path.read_text().splitlines()) == 64


def test_numpy_savetxt_and_csv_formats_load(tmp_path, q):
    np.savetxt(tmp_path / "spaces.txt", q)
    np.savetxt(tmp_path / "commas.txt", q, delimiter=",")
    np.savetxt(tmp_path / "comma_space.txt", q, delimiter=", ", fmt="%.3f")
    assert np.allclose(load_q_matrix(tmp_path / "spaces.txt"), q)
    assert np.allclose(load_q_matrix(tmp_path / "commas.txt"), q)
    assert np.allclose(load_q_matrix(tmp_path / "comma_space.txt"), q, atol=1e-3)


def test_a_byte_order_mark_is_not_part_of_the_first_value(tmp_path, q):
    # Windows editors (Notepad's "UTF-8 with BOM") start the file with U+FEFF.
    path = tmp_path / "bom.txt"
    path.write_bytes(b"\xef\xbb\xbf" + save_q_matrix(tmp_path / "plain.txt", q).read_bytes())
    before = path.read_bytes()

    assert np.array_equal(load_q_matrix(path), q)
    assert path.read_bytes() == before


def write_rows(path, rows):
    path.write_text("\n".join(rows) + "\n")
    return path


@pytest.mark.parametrize("mutate, message", [
    (lambda rows: rows[:63], "expected 64 rows"),
    (lambda rows: rows[:4] + [rows[4] + " 1"] + rows[5:], r"line 5: expected 9 values .* found 10"),
    (lambda rows: rows[:2] + [rows[2].replace("0", "nan", 1)] + rows[3:], r"line 3 column \d: 'nan' is not a finite"),
    (lambda rows: rows[:6] + [rows[6].replace("0", "abc", 1)] + rows[7:], r"line 7 column \d: 'abc' is not a number"),
])
def test_bad_contents_name_file_and_line(tmp_path, q, mutate, message):
    rows = [" ".join("0" if v == 0 else str(v) for v in row) for row in q]
    path = write_rows(tmp_path / "q_matrix.txt", mutate(rows))
    with pytest.raises(QMatrixError, match=message) as caught:
        load_q_matrix(path)
    assert str(path) in str(caught.value)


def test_an_empty_file_is_named(tmp_path):
    (tmp_path / "q.txt").write_text("\n\n")
    with pytest.raises(QMatrixError, match="q.txt: Q-matrix file is empty"):
        load_q_matrix(tmp_path / "q.txt")


def test_a_missing_file_is_named(tmp_path):
    with pytest.raises(QMatrixError, match="nowhere.txt: Q-matrix file not found"):
        load_q_matrix(tmp_path / "nowhere.txt")


def test_a_binary_file_is_refused_with_its_name(tmp_path):
    (tmp_path / "q.bin").write_bytes(b"\xff\xfe\x00\x01" * 10)
    with pytest.raises(QMatrixError, match="q.bin"):
        load_q_matrix(tmp_path / "q.bin")


def test_saving_replaces_atomically_and_leaves_no_temporary(tmp_path, q):
    path = tmp_path / "q_matrix.txt"
    save_q_matrix(path, np.zeros((64, 9)))
    save_q_matrix(path, q)
    assert np.array_equal(load_q_matrix(path), q)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["q_matrix.txt"]


def test_saving_refuses_a_wrong_shape_and_keeps_the_old_file(tmp_path, q):
    path = save_q_matrix(tmp_path / "q_matrix.txt", q)
    with pytest.raises(ValueError, match="64x9"):
        save_q_matrix(path, np.zeros((64, 8)))
    assert np.array_equal(load_q_matrix(path), q)
