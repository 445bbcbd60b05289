"""Small messages and exit codes: each bad value is refused with exit 2 by a message
naming the option or file and saying what is wanted, and writes nothing; a byte order
mark is no bad input."""
import pytest

from bt_executor.common.paths import config_file, matrices_dir
from bt_executor.mains import mission_sim_main, q_learning_main, render_tree_main
from bt_executor.qtable import course_files

from bad_input_support import refused


def last_error_line(capsys):
    return capsys.readouterr().err.splitlines()[-1]


@pytest.mark.parametrize("argv, message", [
    (["--seed", "-1"], "q_learning: error: argument --seed: must be 0 or more, got -1"),
    (["--max-episodes", "-5"], "q_learning: error: argument --max-episodes: must be 1 or more, got -5"),
    (["--max-episodes", "many"], "q_learning: error: argument --max-episodes: 'many' is not a whole number"),
    (["--goal", ""], "q_learning: error: argument --goal: goal is empty; give a tag for each colour, "
                     "e.g. pink:3,green:1,blue:2"),
])
def test_q_learning_names_the_option_and_exits_2(tmp_path, capsys, argv, message):
    out = tmp_path / "q.txt"

    assert q_learning_main.main(["--offline", "--out", str(out), *argv]) == 2

    assert last_error_line(capsys) == message
    assert not out.exists()


def test_an_action_matrix_allowing_no_action_names_the_file(tmp_path, capsys):
    course_files.write_course_files(tmp_path)
    matrix = tmp_path / course_files.ACTION_MATRIX_FILE
    matrix.write_text("".join(" ".join(["-1"] * 64) + "\n" for _ in range(64)))
    before = matrix.read_bytes()
    out = tmp_path / "q.txt"

    error = refused(q_learning_main.main, ["--offline", "--matrices", str(tmp_path), "--out", str(out)], capsys)

    assert error.startswith(f"q_learning: error: {matrix}: no sequence of actions leads from state (0, 0, 0) "
                            "to every object at a tag")
    assert "high <= 0" not in error and not out.exists()
    assert matrix.read_bytes() == before


def test_the_shipped_matrices_still_load():
    assert course_files.load_task_model(matrices_dir()).valid.sum() == 63


@pytest.mark.parametrize("written", ["1.0e6", "1e6"])
def test_a_number_yaml_reads_as_text_is_explained(tmp_path, q_path, robots, capsys, written):
    text = config_file("mission.yaml").read_text()
    assert "tick_rate_hz: 20.0\n" in text
    mission = tmp_path / "mission.yaml"
    mission.write_text(text.replace("tick_rate_hz: 20.0\n", f"tick_rate_hz: {written}\n"))

    error = refused(mission_sim_main.main, ["--q-matrix", str(q_path), "--mission-config", str(mission)], capsys)

    assert f"{mission}: tick_rate_hz: expected a finite number, got '{written}' (YAML 1.1 reads {written} as text: " \
           "write 1.0e+6 or 1000000.0)" in error
    assert robots == []


def test_a_q_matrix_with_a_byte_order_mark_is_accepted(tmp_path, q_path, capsys):
    bom = tmp_path / "bom.txt"
    bom.write_bytes(b"\xef\xbb\xbf" + q_path.read_bytes())

    assert render_tree_main.main(["--q-matrix", str(bom), "--out", str(tmp_path / "tree"), "--format", "dot"]) == 0

    assert "plan: pink->3, green->1, blue->2" in capsys.readouterr().out
