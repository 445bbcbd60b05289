"""A missing, truncated or NaN Q-matrix, or one whose policy never reaches a terminal
state, is refused with one line naming the file and the problem, before the robot moves."""
import numpy as np
import pytest

from bt_executor.mains import mission_sim_main
from bt_executor.qtable.planner import PlanError
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.world_model import action_index, state_index

from bad_input_support import refused


def test_a_missing_q_matrix_is_named(tmp_path, robots, capsys):
    missing = tmp_path / "nowhere" / "q_matrix.txt"

    error = refused(mission_sim_main.main, ["--seed", "0", "--q-matrix", str(missing)], capsys)

    assert str(missing) in error and "not found" in error
    assert robots == []  # the mission never started


def test_a_truncated_q_matrix_names_the_row_count(tmp_path, q_path, robots, capsys):
    truncated = tmp_path / "truncated.txt"
    truncated.write_text("".join(q_path.read_text().splitlines(keepends=True)[:40]))

    error = refused(mission_sim_main.main, ["--q-matrix", str(truncated)], capsys)

    assert str(truncated) in error and "64 rows" in error and "40" in error
    assert robots == []


def test_a_q_matrix_cut_mid_line_names_the_line(tmp_path, q_path, robots, capsys):
    cut = tmp_path / "cut.txt"
    lines = q_path.read_text().splitlines()
    cut.write_text("\n".join(lines[:32]) + "\n" + " ".join(lines[32].split()[:3]))

    error = refused(mission_sim_main.main, ["--q-matrix", str(cut)], capsys)

    assert str(cut) in error and "line 33" in error and "found 3" in error
    assert robots == []


def test_a_nan_in_the_q_matrix_names_line_and_column(tmp_path, q_path, robots, capsys):
    lines = q_path.read_text().splitlines()
    fields = lines[4].split()
    fields[6] = "nan"
    lines[4] = " ".join(fields)
    poisoned = tmp_path / "nan.txt"
    poisoned.write_text("\n".join(lines) + "\n")

    error = refused(mission_sim_main.main, ["--q-matrix", str(poisoned)], capsys)

    assert str(poisoned) in error and "line 5 column 7" in error and "finite" in error
    assert robots == []


def never_terminal(trained_q):
    """After pink goes to tag 3 the matrix prefers moving pink again (not a valid action)."""
    q = np.array(trained_q, copy=True)
    q[state_index((3, 0, 0)), action_index("pink", 1)] = 1000.0
    return q


def test_a_policy_that_never_reaches_a_terminal_state_is_refused(tmp_path, trained_q, robots, capsys):
    path = save_q_matrix(tmp_path / "loops.txt", never_terminal(trained_q))

    error = refused(mission_sim_main.main, ["--q-matrix", str(path)], capsys)

    assert error.startswith("mission_sim: no plan: ") and str(path) in error
    assert "(3, 0, 0)" in error and "pink->1" in error and "never reaches a terminal state" in error
    assert robots == []


def test_the_runner_refuses_that_policy_before_any_command(trained_q, robots):
    from bt_executor.harness.mission_runner import run_mission

    with pytest.raises(PlanError, match="never reaches a terminal state"):
        run_mission(0, never_terminal(trained_q))

    assert all(robot.velocities == [] and robot.trajectories == [] for robot in robots)
