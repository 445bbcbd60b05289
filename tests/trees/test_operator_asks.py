"""Where the fetch asks a person (operator: ask): a fallen tube, stood up and answered
done, is fetched; without an operator the subtree has no ask at all."""
from __future__ import annotations

from dataclasses import replace

import py_trees
import pytest

from bt_executor.behaviours.mission_behaviour import MissionBehaviour
from bt_executor.harness.scripted_operator import asking
from bt_executor.mission.mission_state import MissionState
from bt_executor.mission.operator_requests import OperatorDesk
from bt_executor.qtable.policy import Policy
from bt_executor.qtable.training import train_offline
from bt_executor.trees.action_subtree import create_action_subtree, create_fetch_subtree
from bt_executor.trees.mission_tree import create_mission_tree
from bt_executor.trees.operator_asks import OperatorAsks, give_up_kind
from scripted_robot import Scene, SceneTube
from tick_harness import Harness

Status = py_trees.common.Status


@pytest.fixture(scope="module")
def policy():
    return Policy(train_offline().q)


def _names(root) -> list[str]:
    return [node.name for node in root.iterate()]


def test_without_an_operator_no_ask_is_built(parameters, policy):
    assert parameters.mission.operator == "none"
    names = _names(create_mission_tree(parameters, policy)) + _names(create_action_subtree(parameters, policy,
                                                                                           ("pink", 3)))
    assert not [name for name in names if "Ask" in name or "operator" in name or name.endswith(", else ask")]


def test_with_an_operator_each_action_asks_at_two_places_and_the_mission_checks_for_an_abort(parameters, policy):
    ask = asking(parameters)

    names = _names(create_action_subtree(ask, policy, ("pink", 3)))

    assert [name for name in names if name.startswith("Ask")] == [
        "Ask to stand the pink tube up", "Ask for help with the pink tube"]
    assert "Not aborted by the operator?" in _names(create_mission_tree(ask, policy))


def test_a_fallen_tube_is_asked_about_and_fetched_once_stood_up(parameters_without_arena_search, policy):
    ask = asking(parameters_without_arena_search)
    made = {}
    desk = OperatorDesk(lambda: made["harness"].clock())
    scene = Scene(tubes=[SceneTube("pink", 0.8, 0.0)])
    fetch = create_fetch_subtree(ask, "pink", OperatorAsks(ask, policy, ("pink", 3)))
    harness = made["harness"] = Harness(fetch, ask, scene, operator=desk,
                                        state=MissionState(active_action=("pink", 3), next_action=("pink", 3)))
    # Seen standing, the tube falls where it stood (a lying blob elsewhere could be
    # anything of its colour): the approach loses it, the fetch starts over, and the
    # camera having seen it lying there, the person is asked to stand it up.
    harness.tick(2)
    scene.tubes[0].standing = False
    harness.tick_until(lambda: desk.open_request is not None, max_ticks=20000)
    waited = harness.robot.velocity_commands[-1]
    harness.tick(20)
    assert desk.open_request.kind == "fallen" and desk.open_request.step == "Ask to stand the pink tube up"
    assert harness.status("Ask to stand the pink tube up") == Status.RUNNING
    assert harness.robot.velocity_commands[-1][1:] == (0.0, 0.0) and waited[1:] == (0.0, 0.0)

    scene.tubes[0].standing = True
    desk.answer("done", by="test")
    harness.tick_until(lambda: False, max_ticks=6000)

    assert harness.subject.status == Status.SUCCESS and harness.state.carrying == "pink"
    assert [entry["answer"]["answer"] for entry in desk.history()] == ["done"]


@pytest.mark.parametrize("reason, kind", [
    ("The pink tube not seen fallen over?: the pink tube lies fallen over on the floor; it cannot be grasped", "fallen"),
    ("Still holding the pink tube?: the pink tube slipped from the gripper", "slipping"),
    ("Look around for the pink tube: the pink tube not seen in a full turn", "not_found"),
    ("Approach the pink tube: lost sight of the pink tube for 2.0 s", "not_found"),
    ("Find tag 3: gave up after 4 attempts (Look around for tag 3: timed out)", None),
])
def test_a_give_up_is_asked_about_only_for_what_a_person_can_fix(reason, kind):
    assert give_up_kind(reason) == kind


class _GivesUp(MissionBehaviour):
    """Fails with ``reason`` the first ``times`` runs, then succeeds."""

    def __init__(self, reason: str, times: int) -> None:
        super().__init__(name="Fetch the pink tube")
        self.reason, self.times, self.runs = reason, times, 0

    def update(self) -> py_trees.common.Status:
        self.runs += 1
        return self.fail(self.reason) if self.runs <= self.times else Status.SUCCESS


@pytest.mark.parametrize("reason, asked", [
    ("Carry the pink tube: the pink tube slipped from the gripper", True),
    ("Find tag 3: gave up after 4 attempts (Look around for tag 3: timed out)", False),
])
def test_only_a_give_up_a_person_can_fix_is_asked_about_and_done_tries_again(parameters, policy, reason, asked):
    made = {}
    desk = OperatorDesk(lambda: made["harness"].clock())
    task = _GivesUp(reason, times=1)
    wrapped = OperatorAsks(asking(parameters), policy, ("pink", 3)).before_giving_up(task, "Ask for help")
    harness = made["harness"] = Harness(wrapped, parameters, operator=desk,
                                        state=MissionState(active_action=("pink", 3), next_action=("pink", 3)))

    first = harness.tick()

    if not asked:
        assert first == Status.FAILURE and desk.history() == [] and harness.last_failure.endswith(reason)
        return
    assert first == Status.RUNNING and harness.tick() == Status.RUNNING and desk.open_request.kind == "slipping"
    assert [(r.kind, r.cause) for r in harness.recoveries] == [("Ask for help", f"Fetch the pink tube: {reason}")]
    desk.answer("done")
    assert harness.tick() == Status.RUNNING and harness.tick() == Status.SUCCESS and task.runs == 2
