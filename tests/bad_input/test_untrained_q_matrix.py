"""An untrained Q-matrix (all zero or all negative: no positive value along its plan)
is refused with exit 2, naming the file, how to train one and the opt-in; with
``--allow-untrained`` the user's explicit choice is honoured."""
import numpy as np
import pytest

from bt_executor.mains import mission_sim_main, render_tree_main
from bt_executor.qtable.q_matrix_io import save_q_matrix

from bad_input_support import refused

UNTRAINED = {"all zero": np.zeros((64, 9)), "all negative": np.full((64, 9), -0.5)}


@pytest.fixture(params=sorted(UNTRAINED))
def untrained(request, tmp_path):
    return save_q_matrix(tmp_path / "q_matrix.txt", UNTRAINED[request.param])


def test_mission_sim_refuses_an_untrained_matrix_before_the_robot_moves(untrained, robots, capsys):
    before = untrained.read_bytes()

    error = refused(mission_sim_main.main, ["--q-matrix", str(untrained)], capsys)

    assert error.startswith(f"mission_sim: no plan: {untrained}: the Q-matrix looks untrained")
    assert "`q_learning --offline --out q_matrix.txt`" in error and "--allow-untrained" in error
    assert robots == []
    assert untrained.read_bytes() == before


def test_mission_sim_runs_an_untrained_matrix_when_asked(untrained, monkeypatch):
    missions = []
    monkeypatch.setattr(mission_sim_main, "_single", lambda args, q_matrix, *rest: missions.append(q_matrix) or 0)

    assert mission_sim_main.main(["--q-matrix", str(untrained), "--allow-untrained"]) == 0

    assert len(missions) == 1 and not (missions[0] > 0).any()


def test_render_tree_refuses_an_untrained_matrix(untrained, tmp_path, capsys):
    out = tmp_path / "tree"

    error = refused(render_tree_main.main, ["--q-matrix", str(untrained), "--out", str(out)], capsys)

    assert error.startswith(f"render_tree: no plan: {untrained}: the Q-matrix looks untrained")
    assert "--allow-untrained" in error and not out.exists()


def test_render_tree_draws_an_untrained_matrix_when_asked(untrained, tmp_path, capsys):
    out = tmp_path / "tree"

    assert render_tree_main.main(["--q-matrix", str(untrained), "--out", str(out), "--format", "dot",
                                  "--allow-untrained"]) == 0

    assert "plan: pink->1, green->2, blue->3" in capsys.readouterr().out
    assert (out / "mission_tree.dot").is_file()
