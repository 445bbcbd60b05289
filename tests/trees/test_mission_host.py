"""The mission host's tick notes: an action's start with why it was planned, each
recovery with the condition that fired it, each once."""
from __future__ import annotations

import math

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.harness.scripted_operator import asking
from bt_executor.mission.mission_state import MissionState, RecoveryRecord
from bt_executor.qtable.policy import Policy
from bt_executor.qtable.training import train_offline
from bt_executor.trees.mission_host import MissionHost
from scripted_robot import FakeClock, ScriptedRobot


def test_the_tick_notes_say_why_an_action_started_and_what_fired_each_recovery(parameters):
    policy = Policy(train_offline().q)
    clock = FakeClock()
    host = MissionHost(name="test host", parameters=parameters, policy=policy, steps=policy.plan(),
                       robot=ScriptedRobot(clock, parameters), clock=clock)
    writer = py_trees.blackboard.Client(name="test writer")
    for key in (keys.MISSION_STATE, keys.RECOVERIES):
        writer.register_key(key=key, access=py_trees.common.Access.WRITE)
    assert host.tick_notes() == []

    writer.set(keys.MISSION_STATE, MissionState(active_action=("pink", 3), next_action=("pink", 3)))
    writer.set(keys.RECOVERIES, (RecoveryRecord("Re-search", "Fetch the pink tube", 4.0,
                                                "Approach the pink tube: lost sight of the pink tube for 2.0 s"),))
    first = host.tick_notes()
    again = host.tick_notes()

    assert first == [f"start pink to tag 3 ({policy.plan()[0].why})",
                     "recovery Re-search for Fetch the pink tube, because Approach the pink tube: lost sight of the "
                     "pink tube for 2.0 s"]
    assert first[0].startswith("start pink to tag 3 (Q ") and "green to tag 1" in first[0]
    assert again == []
    assert host.operator is None and host.operator_requests() == []


def test_the_tick_notes_give_each_operator_request_and_its_answer_once(parameters):
    policy = Policy(train_offline().q)
    clock = FakeClock()
    host = MissionHost(name="test host", parameters=asking(parameters), policy=policy, steps=policy.plan(),
                       robot=ScriptedRobot(clock, parameters), clock=clock)
    host.tick_notes()
    host.operator.post(kind="fallen", colour="pink", action="pink to tag 3", step="Ask",
                       where=(math.nan, math.nan), robot=(0.0, 0.0))

    asked = host.tick_notes()
    host.operator.answer("done", by="test")
    answered = host.tick_notes()

    assert asked == ["operator request #1 fallen: stand the pink tube upright where it lies "
                     "(the pink tube not seen yet)"]
    assert answered == ["operator request #1 answered done by test"] and host.tick_notes() == []
