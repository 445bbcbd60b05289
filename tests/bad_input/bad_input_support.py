"""Helpers of the bad-input specifications: a robot that remembers every command it
was sent, and a runner for a CLI that is expected to refuse its input."""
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


def refused(main, argv, capsys):
    """Runs a CLI ``main`` expecting exit code 2; returns its one-line error."""
    code = main(argv)
    captured = capsys.readouterr()
    assert code == 2, captured
    assert captured.err.count("\n") == 1 and "Traceback" not in captured.err, captured.err
    return captured.err
