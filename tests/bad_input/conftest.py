"""Shared fixtures for the bad-input specifications: a trained Q-matrix file, and a
robot that remembers every command so a test can tell whether it was left moving."""
import py_trees
import pytest

from bt_executor import mission_runner
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.training import train_offline
from bt_executor.sim.robot_adapter import SimRobot


class CommandLog(SimRobot):
    """A SimRobot that keeps the commands it was sent; ``instances`` lists every one built."""

    instances: list["CommandLog"] = []

    def __init__(self, world):
        super().__init__(world)
        self.velocities = []
        self.trajectories = []
        CommandLog.instances.append(self)

    def send_velocity(self, linear, angular):
        self.velocities.append((linear, angular))
        super().send_velocity(linear, angular)

    def send_arm_trajectory(self, trajectory):
        self.trajectories.append(trajectory)
        super().send_arm_trajectory(trajectory)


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


def refused(main, argv, capsys):
    """Runs a CLI ``main`` expecting exit code 2; returns its one-line error."""
    code = main(argv)
    captured = capsys.readouterr()
    assert code == 2, captured
    assert captured.err.count("\n") == 1 and "Traceback" not in captured.err, captured.err
    return captured.err
