"""A person at the simulator, for ``mission_sim --operator scripted``.

It answers the tree's operator requests as a helpful person in the lab would: a tube
lying fallen it stands upright where it lies (in the simulator: the harness may touch
the world, the tree never does) and answers ``done``, whatever the request called it
(a tube the search missed may be one lying on the floor); a request about a tube that
stands (not found, a grasp that keeps slipping) it cannot fix and answers ``skip``.
``mission_sim --operator scripted`` runs the tree with ``operator: ask`` and this person.
"""
from __future__ import annotations

from dataclasses import replace

from bt_executor.mission.operator_requests import OperatorDesk
from bt_executor.mission.parameters import Parameters
from bt_executor.sim.world import SimWorld

# The seconds of sim time the person takes to walk over and fix it.
_FIX_S = 5.0


class ScriptedOperator:
    """Answers the open request of ``desk`` once ``_FIX_S`` sim seconds have passed.

    Args:
        desk: the mission host's operator desk.
        world: the simulated world the person reaches into.
    """

    def __init__(self, desk: OperatorDesk, world: SimWorld) -> None:
        self.desk = desk
        self.world = world

    def after_tick(self) -> None:
        """Fixes and answers the open request when its time has come."""
        request = self.desk.open_request
        if request is None or self.world.time - request.time < _FIX_S:
            return
        tube = self.world.tube_states()[request.colour]
        if tube.standing:
            # Stood up already (by a nudge, or an earlier answer), or never down: nothing to fix.
            self.desk.answer("done" if request.kind == "fallen" else "skip", request.request_id, by="scripted")
            return
        self.world.set_tube(request.colour, tube.x, tube.y, standing=True)
        self.desk.answer("done", request.request_id, by="scripted")


def asking(parameters: Parameters) -> Parameters:
    """``parameters`` with ``operator: ask``: a person answers, so the tree asks."""
    return replace(parameters, mission=replace(parameters.mission, operator="ask"))
