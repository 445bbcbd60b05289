"""The scripted operator: after a person's few seconds it stands a lying tube upright
in the simulator and answers done, and skips what it cannot fix; with it a mission
whose tube was knocked over succeeds, and the report lists the request."""
from __future__ import annotations

import math

import pytest

from bt_executor.harness.mission_runner import run_mission
from bt_executor.harness.scripted_operator import ScriptedOperator, asking
from bt_executor.mission.operator_requests import OperatorDesk
from bt_executor.mission.parameters import load_parameters
from bt_executor.qtable.training import train_offline
from bt_executor.sim.robot_adapter import SimRobot
from bt_executor.sim.world import SimWorld


def _knock_over(world: SimWorld, colour: str = "pink") -> None:
    tube = world.tube_states()[colour]
    world.set_tube(colour, tube.x, tube.y, standing=False)


def _post(desk: OperatorDesk, kind: str):
    return desk.post(kind=kind, colour="pink", action="pink to tag 3", step="Ask", where=(math.nan, math.nan),
                     robot=(0.0, 0.0))


def test_a_lying_tube_is_stood_up_where_it_lies_and_answered_done_after_a_few_seconds():
    world = SimWorld(seed=0)
    _knock_over(world)
    lying = world.tube_states()["pink"]
    desk = OperatorDesk(lambda: world.time)
    person = ScriptedOperator(desk, world)
    _post(desk, "not_found")

    person.after_tick()
    assert desk.open_request is not None and not world.tube_states()["pink"].standing
    world.step(5.0)
    person.after_tick()

    stood = world.tube_states()["pink"]
    assert stood.standing and (stood.x, stood.y) == (lying.x, lying.y)
    assert desk.history()[0]["answer"]["answer"] == "done" and desk.history()[0]["answer"]["by"] == "scripted"


@pytest.mark.parametrize("kind, answer", [("slipping", "skip"), ("not_found", "skip"), ("fallen", "done")])
def test_a_standing_tube_is_nothing_to_fix(kind, answer):
    world = SimWorld(seed=0)
    desk = OperatorDesk(lambda: world.time)
    _post(desk, kind)
    world.step(5.0)

    ScriptedOperator(desk, world).after_tick()

    assert desk.history()[0]["answer"]["answer"] == answer


@pytest.mark.slow
def test_a_mission_with_a_tube_knocked_over_succeeds_with_the_scripted_operator_and_lists_the_request():
    def knocked(world: SimWorld) -> SimRobot:
        _knock_over(world)
        return SimRobot(world)

    run = run_mission(0, train_offline().q, parameters=asking(load_parameters()), robot_factory=knocked,
                      operator=ScriptedOperator)

    report = run.report.as_dict()
    assert report["success"], report["failure_reason"]
    (request,) = report["operator_requests"]
    assert (request["colour"], request["action"], request["answer"]["answer"]) == ("pink", "pink to tag 3", "done")
    assert [step["action"] for step in report["plan_why"]] == ["pink to tag 3", "green to tag 1", "blue to tag 2"]
