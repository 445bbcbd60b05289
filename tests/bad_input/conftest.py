"""Shared fixtures for the bad-input specifications: a trained Q-matrix file, and
robots that remember every command so a test can tell whether one was left moving."""
import py_trees
import pytest

from bt_executor.harness import mission_runner
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.training import train_offline

from bad_input_support import CommandLog


@pytest.fixture(scope="session")
def trained_q():
    return train_offline().q


@pytest.fixture(scope="session")
def q_path(tmp_path_factory, trained_q):
    return save_q_matrix(tmp_path_factory.mktemp("q") / "q_matrix.txt", trained_q)


@pytest.fixture
def robots(monkeypatch):
    """Every robot mission_sim builds is a CommandLog; the list of them is returned."""
    py_trees.blackboard.Blackboard.clear()
    CommandLog.instances = []
    monkeypatch.setattr(mission_runner, "SimRobot", CommandLog)
    return CommandLog.instances
