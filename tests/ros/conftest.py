"""Fixtures of the ROS tests: a trained Q-matrix file, a ROS domain of the test's own."""
import pytest

from bt_executor.harness.mission_over_dds import reserved_domain
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.training import train_offline


@pytest.fixture(scope="session")
def q_matrix_file(tmp_path_factory):
    """A Q-matrix trained offline, saved once for every test that runs the executor."""
    return save_q_matrix(tmp_path_factory.mktemp("q") / "q_matrix.txt", train_offline().q)


@pytest.fixture
def domain():
    """A ROS domain no other test of this machine uses while this one runs."""
    with reserved_domain() as reserved:
        yield reserved
