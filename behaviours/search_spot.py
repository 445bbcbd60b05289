"""Move to the next spot of a systematic search of the arena, so a search can look
again from where it has not looked yet."""
from __future__ import annotations

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.base_motion import BaseMotionBehaviour
from bt_executor.mission.arena_search import ArenaSearchController
from bt_executor.mission.parameters import Parameters


class MoveToSearchSpot(BaseMotionBehaviour):
    """Turns towards the reachable spot farthest from every place a look-around has
    turned at, then drives there (``ArenaSearchController`` chooses).

    Fails when the arena is covered (no spot adds ``search.arena_min_gain`` of
    distance), the move takes too long, or without odometry.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
    """

    def __init__(self, name: str, parameters: Parameters) -> None:
        super().__init__(name=name, parameters=parameters, reads=(keys.LOOKED_FROM,))
        self.controller = ArenaSearchController(parameters=parameters, latency=self.latency)

    def initialise(self) -> None:
        super().initialise()
        self.controller.reset(self.now(), self.read(keys.LOOKED_FROM) or ())

    def update(self) -> py_trees.common.Status:
        seen = self.observe()
        if seen is None:
            return self.fail("no odometry to move by")
        return self.act(self.controller.step(seen))
