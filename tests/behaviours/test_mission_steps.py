"""The mission's bookkeeping: announce once per start, skip what is done, compare what
the camera saw with the plan and re-plan with the policy."""
import pytest

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.mission_steps import (
    AbandonAction, AnnounceAction, CheckWorldAndReplan, HasTubeFor, IsActionDone, IsMissionComplete, IsSeenAtTag,
    NoSubtreeFor, StartMission,
)
from bt_executor.mission.mission_state import MissionState
from bt_executor.qtable.policy import Policy
from bt_executor.qtable.training import train_offline
from bt_executor.robot.types import GRIPPER_JOINT
from scripted_robot import Scene, SceneTag, SceneTube
from tick_harness import Harness, Status


@pytest.fixture(scope="session")
def policy():
    return Policy(train_offline().q)


def test_the_mission_starts_from_the_policy_first_action(parameters, policy):
    harness = Harness(StartMission(name="Start", policy=policy), parameters)

    assert harness.tick() == Status.SUCCESS
    assert harness.state == MissionState(next_action=("pink", 3))
    assert harness.recoveries == ()


def test_an_action_is_announced_once_per_start_and_refused_after_too_many(parameters):
    harness = Harness(AnnounceAction(name="Announce", action=("pink", 3), max_starts=2), parameters)

    harness.tick(3)
    assert harness.robot.announced == [("pink", 3)]
    assert harness.state.active_action == ("pink", 3)

    harness.state = MissionState(starts=((("pink", 3), 2),))
    assert harness.tick() == Status.FAILURE
    assert harness.last_failure == "Announce: pink to tag 3 was started 2 times without success"
    assert harness.robot.announced == [("pink", 3)]


@pytest.mark.parametrize("state, done, has_tube", [
    (MissionState(), False, False),
    (MissionState(carrying="pink"), False, True),
    (MissionState(positions=(3, 0, 0)), False, True),
    (MissionState(positions=(3, 0, 0), verified=frozenset({"pink"})), True, True),
])
def test_conditions_read_the_mission_state(parameters, state, done, has_tube):
    for condition, expected in ((IsActionDone(name="Done?", action=("pink", 3)), done),
                                (HasTubeFor(name="Has?", action=("pink", 3)), has_tube)):
        harness = Harness(condition, parameters, state=state)
        assert harness.tick() == (Status.SUCCESS if expected else Status.FAILURE)
        assert harness.last_failure is None


def test_the_mission_is_complete_only_when_every_placement_was_seen(parameters):
    placed = MissionState(positions=(3, 1, 2), verified=frozenset({"pink", "green"}))
    harness = Harness(IsMissionComplete(name="Complete?"), parameters, state=placed)
    assert harness.tick() == Status.FAILURE

    harness.state = MissionState(positions=(3, 1, 2), verified=frozenset({"pink", "green", "blue"}))
    assert harness.tick() == Status.SUCCESS


def test_a_placement_not_seen_is_undone_and_re_planned(parameters, policy):
    harness = Harness(CheckWorldAndReplan(name="Compare", policy=policy, finished_action=("pink", 3)),
                      parameters, state=MissionState(positions=(3, 0, 0), active_action=("pink", 3)))

    assert harness.tick() == Status.SUCCESS

    assert harness.state.positions == (0, 0, 0)
    assert harness.state.next_action == ("pink", 3)
    assert harness.state.active_action is None
    assert harness.state.replans == 1
    (record,) = harness.recoveries
    assert record.kind == "re-plan" and record.cause == "pink is not seen standing at tag 3 after its release"


def test_a_verified_placement_moves_the_plan_on(parameters, policy):
    harness = Harness(CheckWorldAndReplan(name="Compare", policy=policy, finished_action=("pink", 3)),
                      parameters, state=MissionState(positions=(3, 0, 0), verified=frozenset({"pink"})))

    harness.tick()

    assert harness.state.next_action == ("green", 1)
    assert harness.recoveries == ()


def test_an_action_outside_the_tree_gives_up_with_the_reason(parameters):
    harness = Harness(NoSubtreeFor(name="No subtree", actions=(("pink", 3),)), parameters,
                      state=MissionState(positions=(0, 2, 0), next_action=("pink", 1)))

    assert harness.tick() == Status.FAILURE
    assert harness.last_failure == ("No subtree: the Q-matrix picks pink to tag 1 from (0, 2, 0), "
                                    "which the mission tree has no subtree for")
    harness.state = MissionState(next_action=("pink", 3))
    harness.blackboard.set(keys.LAST_FAILURE, "earlier reason")
    assert harness.tick() == Status.FAILURE
    assert harness.last_failure == "earlier reason"


def test_giving_up_on_an_action_records_why_and_goes_on_with_the_rest(parameters, policy):
    harness = Harness(AbandonAction(name="Give up", policy=policy, action=("pink", 3)), parameters,
                      state=MissionState(next_action=("pink", 3), active_action=("pink", 3)))
    harness.blackboard.set(keys.LAST_FAILURE, "Fetch the pink tube: gave up after 4 attempts (it fell over)")

    assert harness.tick() == Status.SUCCESS

    assert harness.state.abandoned == ((("pink", 3), "Fetch the pink tube: gave up after 4 attempts (it fell over)"),)
    assert harness.state.next_action == ("green", 1) and harness.state.active_action is None
    (record,) = harness.recoveries
    assert (record.kind, record.step) == ("give up", "pink to tag 3")


def test_when_only_abandoned_actions_are_left_the_mission_fails_saying_which(parameters):
    state = MissionState(positions=(0, 1, 2), verified=frozenset({"green", "blue"}), next_action=None,
                         abandoned=((("pink", 3), "it fell over"),))
    harness = Harness(NoSubtreeFor(name="No subtree", actions=(("pink", 3),)), parameters, state=state)

    assert harness.tick() == Status.FAILURE
    assert harness.last_failure == "No subtree: placed what could be placed, but gave up on pink to tag 3 (it fell over)"


def _pink_standing_at_tag_3(parameters):
    scene = Scene(tubes=[SceneTube("pink", 0.78, 0.0)], tags=[SceneTag(3, 0.9, 0.0)])
    return Harness(IsSeenAtTag(name="Pink at tag 3?", parameters=parameters, action=("pink", 3)), parameters, scene)


def test_a_tube_seen_standing_at_its_tag_counts_as_placed_and_is_re_planned_around(parameters):
    harness = _pink_standing_at_tag_3(parameters)
    harness.robot.joints[GRIPPER_JOINT] = parameters.arm.gripper.open

    harness.tick(20)

    assert harness.subject.status == Status.SUCCESS
    assert harness.state.position_of("pink") == 3 and "pink" in harness.state.verified


def test_with_the_gripper_closed_a_tube_seen_at_its_tag_may_be_the_one_in_the_fingers(parameters):
    # Closed on the tube, before the grasp is checked (gripped not yet recorded).
    harness = _pink_standing_at_tag_3(parameters)
    harness.robot.joints[GRIPPER_JOINT] = 0.004

    harness.tick(20)

    assert harness.subject.status == Status.FAILURE
    assert harness.state.position_of("pink") == 0


def test_a_tube_seen_only_where_a_hidden_tag_was_remembered_is_not_taken_as_placed(parameters):
    # Randomized seed 3705: green, nudged beside tag 1, was judged at the tag's remembered spot and never fetched.
    harness = _pink_standing_at_tag_3(parameters)
    harness.robot.joints[GRIPPER_JOINT] = parameters.arm.gripper.open
    scene = harness.robot.scene
    pink, scene.tubes = scene.tubes, []
    harness.tick(3)
    scene.tubes, scene.tags = pink, []

    harness.tick(20)

    assert harness.subject.status == Status.FAILURE
    assert harness.state.position_of("pink") == 0
