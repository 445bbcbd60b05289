"""Asking the operator: the robot stopped and the arm held while the request is open;
done succeeds, skip gives the action up, abort fails the mission on the next tick."""
from __future__ import annotations

import pytest

from bt_executor.behaviours.ask_operator import AskOperator, OperatorNotAborted
from bt_executor.behaviours.mission_behaviour import SetupError
from bt_executor.mission.mission_state import MissionState
from bt_executor.mission.operator_requests import OperatorDesk
from bt_executor.qtable.policy import Policy
from bt_executor.qtable.training import train_offline
from scripted_robot import Scene, SceneTube
from tick_harness import Harness, Status


@pytest.fixture(scope="module")
def policy():
    return Policy(train_offline().q)


def _harness(parameters, policy, kind="fallen", with_desk=True):
    ask = AskOperator(name="Ask to stand the pink tube up", parameters=parameters, policy=policy,
                      action=("pink", 3), kind=kind)
    made = {}
    # The desk reads the harness's fake clock, made with the harness.
    desk = OperatorDesk(lambda: made["harness"].clock()) if with_desk else None
    made["harness"] = Harness(ask, parameters, Scene(tubes=[SceneTube("pink", 1.0, 0.2)]),
                              state=MissionState(active_action=("pink", 3), next_action=("pink", 3)), operator=desk)
    return made["harness"], desk


def test_without_a_desk_the_ask_refuses_to_be_set_up(parameters, policy):
    with pytest.raises(SetupError, match="needs setup\\(operator=...\\) with operator: ask"):
        _harness(parameters, policy, with_desk=False)


def test_the_robot_waits_stopped_with_the_arm_held_until_done(parameters, policy):
    harness, desk = _harness(parameters, policy)
    harness.robot.velocity = (0.2, 0.1)

    statuses = [harness.tick() for _ in range(40)]

    assert set(statuses) == {Status.RUNNING}
    request = desk.open_request
    assert request.kind == "fallen" and request.colour == "pink" and request.action == "pink to tag 3"
    assert request.where_text.startswith("last seen at x 1.")
    assert harness.robot.velocity_commands and all(cmd[1:] == (0.0, 0.0) for cmd in harness.robot.velocity_commands)
    assert len(harness.robot.arm_trajectories) == 1  # held where it was, once
    desk.answer("done")
    assert harness.tick() == Status.SUCCESS
    assert desk.history()[0]["answer"]["answer"] == "done"


def test_skip_gives_the_action_up_and_picks_the_next(parameters, policy):
    harness, desk = _harness(parameters, policy, kind="not_found")
    harness.tick()
    desk.answer("skip")

    assert harness.tick() == Status.RUNNING  # held still until the action selector moves on
    state = harness.state
    assert state.abandoned == ((("pink", 3), "the operator answered skip to request #1 (not_found)"),)
    assert state.active_action is None and state.next_action is not None and state.next_action[0] != "pink"
    assert harness.recoveries[-1].kind == "give up"


def test_abort_fails_the_mission_on_the_next_tick_saying_why(parameters, policy):
    harness, desk = _harness(parameters, policy, kind="slipping")
    guard = OperatorNotAborted(name="Not aborted by the operator?")
    guard.setup(clock=harness.clock)
    guard.tick_once()
    assert guard.status == Status.SUCCESS
    harness.tick()
    desk.answer("abort")

    assert harness.tick() == Status.RUNNING
    guard.tick_once()

    assert guard.status == Status.FAILURE
    assert guard.feedback_message.startswith("the operator answered abort to request #1: #1 slipping: "
                                             "put the pink tube upright in front of the open gripper")
    assert harness.robot.velocity_commands[-1][1:] == (0.0, 0.0)


def test_after_a_safety_stop_the_same_request_stands_and_an_answer_given_meanwhile_counts(parameters, policy):
    harness, desk = _harness(parameters, policy)
    harness.tick(3)
    harness.subject.stop(Status.INVALID)  # as the safety guard preempts it
    desk.answer("done")

    assert harness.tick() == Status.SUCCESS
    assert len(desk.history()) == 1
