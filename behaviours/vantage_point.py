"""Move to a new vantage point, so a search can look again from somewhere else."""
from __future__ import annotations

import py_trees

from bt_executor.behaviours.base_motion import BaseMotionBehaviour
from bt_executor.mission.parameters import Parameters
from bt_executor.mission.vantage_control import VantageController


class MoveToVantagePoint(BaseMotionBehaviour):
    """Turns towards the most open direction not leading back to an earlier vantage
    point, then drives a little along it (``VantageController`` chooses).

    Fails when no direction has room for even a short move, the move takes too long,
    or without odometry.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
    """

    def __init__(self, name: str, parameters: Parameters) -> None:
        super().__init__(name=name, parameters=parameters)
        self.controller = VantageController(parameters=parameters, latency=self.latency)

    def initialise(self) -> None:
        super().initialise()
        self.controller.reset(self.now())

    def update(self) -> py_trees.common.Status:
        seen = self.observe()
        if seen is None:
            return self.fail("no odometry to move by")
        return self.act(self.controller.step(seen))
