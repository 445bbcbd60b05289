"""Tick sequences of one action's subtrees against the scripted robot: the status of
each step on the success path, on the retry and recovery paths, and on timeouts.

Each trace lists the steps' statuses after every tick, a run of identical ticks
kept once, so a row is one change in what the subtree is doing.
"""
import py_trees
import pytest

from bt_executor.mission.detections import TagTarget, TubeTarget
from bt_executor.mission.mission_state import MissionState
from bt_executor.qtable.policy import Policy
from bt_executor.qtable.training import train_offline
from bt_executor.robot.types import GRIPPER_JOINT
from bt_executor.trees.action_subtree import (
    create_action_subtree, create_back_up_and_turn, create_check_subtree, create_deliver_subtree, create_fetch_subtree,
    create_find_subtree, create_grasp_subtree, create_set_down_subtree,
)
from scripted_robot import GRIPPER_AHEAD, Scene, SceneTag, SceneTube
from tick_harness import Harness


Status = py_trees.common.Status
R, S, F, I = Status.RUNNING, Status.SUCCESS, Status.FAILURE, Status.INVALID


@pytest.fixture(scope="session")
def q_matrix():
    return train_offline().q


FIND = ("Find the pink tube", "Look around at most 15 s", "Look around for the pink tube",
        "Move to a new vantage point")


def test_find_success_path(parameters):
    harness = Harness(create_find_subtree(parameters, TubeTarget("pink")), parameters,
                      Scene(tubes=[SceneTube("pink", 0.0, 1.2)]))

    assert harness.trace(*FIND) == [(R, R, R, I), (S, S, S, I)]
    assert harness.recoveries == ()


def test_find_recovery_path_moves_to_a_new_vantage_point_and_looks_again(parameters):
    scene = Scene()
    harness = Harness(create_find_subtree(parameters, TubeTarget("pink")), parameters, scene)

    def tube_appears_once_moved():
        if harness.status("Move to a new vantage point") == S and not scene.tubes:
            scene.tubes.append(SceneTube("pink", harness.robot.pose.x + 1.0, harness.robot.pose.y + 1.0))

    assert harness.trace(*FIND, each_tick=tube_appears_once_moved) == [
        (R, R, R, I), (R, F, F, I), (R, F, F, R), (R, F, F, S), (R, R, R, S), (S, S, S, S)]
    (record,) = harness.recoveries
    assert (record.kind, record.step) == ("Move to a new vantage point", "Find the pink tube")
    assert record.cause == "Look around for the pink tube: the pink tube not seen in a full turn"


def test_find_timeout_path_stops_the_look_and_recovers(parameters):
    harness = Harness(create_find_subtree(parameters, TubeTarget("pink")), parameters, Scene())
    harness.robot.send_velocity = lambda linear, angular: None  # the base is stuck: the turn never ends

    trace = harness.trace(*FIND, max_ticks=6000)

    assert trace[:3] == [(R, R, R, I), (R, F, I, I), (R, F, I, R)]
    assert harness.recoveries[0].cause == "Look around at most 15 s: timed out after 15 s"
    assert harness.recoveries[0].time == pytest.approx(parameters.mission.timeouts.look_around_s + 0.1, abs=0.06)
    assert trace[-1][0] == F
    # Two vantage moves, back up and turn, then the arena search (its moves time out too).
    assert harness.last_failure.startswith("Find the pink tube: gave up after 5 attempts")
    assert [record.kind for record in harness.recoveries] == [
        "Move to a new vantage point", "Back up and turn", "Move to another vantage point", "Search the arena"]


GRASP = ("Grasp the pink tube", "Open the gripper", "Arm to pre-grasp", "Arm down to grasp", "Close the gripper",
         "Lift just off the floor", "Check the pink tube is held", "Hold the pink tube low until the grasp is sure",
         "Re-grasp")


def _in_front_of_pink(parameters, subtree):
    return Harness(subtree, parameters, Scene(tubes=[SceneTube("pink", GRIPPER_AHEAD, 0.0)]))


def test_grasp_success_path(parameters):
    harness = _in_front_of_pink(parameters, create_grasp_subtree(parameters, "pink"))

    # The lifted tube is in view as the lift ends: the check succeeds on that same tick;
    # then the tube is held low for hold_s before the grasp counts as done.
    assert harness.trace(*GRASP) == [
        (R, S, R, I, I, I, I, I, I), (R, S, S, R, I, I, I, I, I), (R, S, S, S, R, I, I, I, I),
        (R, S, S, S, S, R, I, I, I), (R, S, S, S, S, S, S, R, I), (S, S, S, S, S, S, S, S, I)]
    assert harness.state.gripped == "pink"
    assert harness.robot.joints[GRIPPER_JOINT] == pytest.approx(0.004)
    assert harness.robot.joints["joint2"] == pytest.approx(parameters.arm.pose("low_lift")[1])


def test_grasp_hold_ends_hold_s_after_the_gripper_closed(parameters):
    # The lift and the check count towards the hold: it ends hold_s after the close.
    harness = _in_front_of_pink(parameters, create_grasp_subtree(parameters, "pink"))
    closed, hold_started = [], []

    def note_the_close_and_the_hold_start():
        if harness.status("Close the gripper") == S and not closed:
            closed.append(harness.clock())
        if harness.status("Hold the pink tube low until the grasp is sure") == R and not hold_started:
            hold_started.append(harness.clock())

    harness.trace(*GRASP, each_tick=note_the_close_and_the_hold_start)

    assert hold_started[0] >= closed[0] + 0.4, "the lift takes time, which the hold need not repeat"
    assert harness.clock() - closed[0] == pytest.approx(parameters.mission.gripper.hold_s, abs=0.06)


def test_the_low_hold_turns_to_face_the_tag_seen_before_and_ends_with_the_hold(parameters):
    # Tag 3 is in view at the start, 0.46 rad to the right; the hold turns there and
    # still ends hold_s after the close, the base stopped.
    harness = Harness(create_grasp_subtree(parameters, "pink", then=TagTarget(3)), parameters,
                      Scene(tubes=[SceneTube("pink", GRIPPER_AHEAD, 0.0)], tags=[SceneTag(3, 1.0, -0.5)]))
    closed = []

    def note_the_close():
        if harness.status("Close the gripper") == S and not closed:
            closed.append(harness.clock())

    harness.trace("Grasp the pink tube", "Face tag 3 where it was seen", each_tick=note_the_close)

    assert harness.status("Grasp the pink tube") == S and harness.state.gripped == "pink"
    assert harness.robot.pose.yaw == pytest.approx(-0.46, abs=0.08)
    assert harness.clock() - closed[0] == pytest.approx(parameters.mission.gripper.hold_s, abs=0.06)
    assert harness.robot.last_velocity() == (0.0, 0.0)


def test_grasp_retry_path_re_grasps_after_a_slip_during_the_hold(parameters):
    harness = _in_front_of_pink(parameters, create_grasp_subtree(parameters, "pink"))
    slipped = []

    recentring_arm = []

    def slips_once_while_held_low():
        if harness.status("Re-centre on the pink tube") == R:
            recentring_arm.append(harness.robot.joints["joint2"])
        if harness.status("Hold the pink tube low until the grasp is sure") == R and not slipped:
            slipped.append(harness.clock())
            harness.robot.holding = None
            harness.robot.joints[GRIPPER_JOINT] = -0.01

    assert harness.trace(*GRASP, each_tick=slips_once_while_held_low) == [
        (R, S, R, I, I, I, I, I, I), (R, S, S, R, I, I, I, I, I), (R, S, S, S, R, I, I, I, I),
        (R, S, S, S, S, R, I, I, I), (R, S, S, S, S, S, S, R, I), (R, S, S, S, S, S, S, F, I),
        (R, S, S, S, S, S, S, F, R), (R, S, S, S, S, S, S, F, S),
        # Re-grasped with the arm stowed: it comes down to pre-grasp again.
        (R, S, R, I, I, I, I, I, S), (R, S, S, R, I, I, I, I, S), (R, S, S, S, R, I, I, I, S),
        (R, S, S, S, S, R, I, I, S), (R, S, S, S, S, S, S, R, S),
        (S, S, S, S, S, S, S, S, S)]
    (record,) = harness.recoveries
    assert record.kind == "Re-grasp"
    assert record.cause == "Hold the pink tube low until the grasp is sure: the pink tube slipped from the gripper"
    # The slipped tube stands level with the open fingertips: the re-centre turns with the arm stowed.
    assert recentring_arm and all(joint2 == pytest.approx(parameters.arm.pose("stow")[1], abs=0.03)
                                  for joint2 in recentring_arm)
    assert harness.state.gripped == "pink"


def test_grasp_retry_path_re_grasps_after_closing_empty(parameters):
    harness = _in_front_of_pink(parameters, create_grasp_subtree(parameters, "pink"))
    harness.robot.grasp_succeeds = False

    def fingers_catch_it_on_the_re_grasp():
        if harness.status("Re-grasp") == R:
            harness.robot.grasp_succeeds = True

    assert harness.trace(*GRASP, each_tick=fingers_catch_it_on_the_re_grasp) == [
        (R, S, R, I, I, I, I, I, I), (R, S, S, R, I, I, I, I, I), (R, S, S, S, R, I, I, I, I),
        (R, S, S, S, S, R, I, I, I), (R, S, S, S, S, S, F, I, I),
        (R, S, S, S, S, S, F, I, R), (R, S, S, S, S, S, F, I, S),
        # Re-grasped with the arm stowed: it comes down to pre-grasp again.
        (R, S, R, I, I, I, I, I, S), (R, S, S, R, I, I, I, I, S), (R, S, S, S, R, I, I, I, S),
        (R, S, S, S, S, R, I, I, S), (R, S, S, S, S, S, S, R, S),
        (S, S, S, S, S, S, S, S, S)]
    (record,) = harness.recoveries
    assert record.kind == "Re-grasp"
    assert record.cause == "Check the pink tube is held: the gripper closed empty (opening -0.0100 m)"


def test_grasp_arm_timeout_path_gives_up_after_the_re_grasp(parameters):
    harness = _in_front_of_pink(parameters, create_grasp_subtree(parameters, "pink"))
    harness.robot.arm_speed_factor = 0.0  # the arm does not move at all

    trace = harness.trace(*GRASP)

    assert trace[0] == (R, S, R, I, I, I, I, I, I)
    assert trace[1] == (R, S, F, I, I, I, I, I, I)
    assert trace[-1][0] == F
    assert harness.last_failure == ("Grasp the pink tube: gave up after 2 attempts "
                                    "(Arm to pre-grasp: the arm did not reach pre_grasp in time)")
    # Interrupted, the arm is held where it stands: one point at rest (the JTC rejects an empty trajectory).
    (hold,) = harness.robot.arm_trajectories[-1][1].points
    assert hold.velocities == (0.0,) * len(parameters.arm.joints)


FETCH = ("Fetch the pink tube", "Stow the arm", "Find the pink tube", "Approach the pink tube",
         "Grasp the pink tube", "Arm to carry", "Re-search")


def test_fetch_success_path(parameters):
    harness = Harness(create_fetch_subtree(parameters, "pink"), parameters, Scene(tubes=[SceneTube("pink", 0.8, 0.8)]))

    assert harness.trace(*FETCH) == [
        (R, S, R, I, I, I, I), (R, S, S, R, I, I, I), (R, S, S, S, R, I, I), (R, S, S, S, S, R, I),
        (S, S, S, S, S, S, I)]
    assert harness.state.carrying == "pink"
    assert harness.recoveries == ()


def test_a_fetch_interrupted_during_the_low_hold_holds_low_for_the_rest_before_the_carry(parameters):
    # The safety guard takes over mid-hold (its Selector invalidates the mission
    # branch); ticked again, the fetch keeps the tube low until hold_s after the close.
    harness = Harness(create_fetch_subtree(parameters, "pink"), parameters, Scene(tubes=[SceneTube("pink", 0.8, 0.8)]))
    closed = []

    def note_the_close():
        if harness.status("Close the gripper") == S and not closed:
            closed.append(harness.clock())

    harness.tick_until(lambda: note_the_close() or harness.status(
        "Hold the pink tube low until the grasp is sure") == R)
    harness.tick(10)
    harness.subject.stop(I)
    harness.tick_until(lambda: harness.status("Arm to carry") == R)

    assert harness.clock() - closed[0] == pytest.approx(parameters.mission.gripper.hold_s, abs=0.11)
    assert harness.status("Find the pink tube") == I, "the pick-up did not start again"
    harness.tick_until(lambda: False)
    assert harness.subject.status == S and harness.state.carrying == "pink"


def test_fetch_recovery_path_re_searches_when_sight_is_lost(parameters):
    harness = Harness(create_fetch_subtree(parameters, "pink"), parameters, Scene(tubes=[SceneTube("pink", 1.5, 0.0)]))

    def camera_blinks_during_the_first_approach():
        harness.eyes.blind = harness.status("Approach the pink tube") == R and not harness.recoveries

    trace = harness.trace(*FETCH, each_tick=camera_blinks_during_the_first_approach)

    # Re-search (gripper already open, arm already stowed) is done at once; the task
    # starts again from the look-around.
    assert trace[:5] == [(R, S, R, I, I, I, I), (R, S, S, R, I, I, I), (R, S, S, F, I, I, I),
                         (R, S, S, F, I, I, S), (R, S, R, I, I, I, S)]
    assert trace[-1] == (S, S, S, S, S, S, S)
    (record,) = harness.recoveries
    assert record.kind == "Re-search"
    assert record.cause == "Approach the pink tube: lost sight of the pink tube for 2.0 s"


def test_fetch_recovery_path_re_searches_when_the_base_does_not_move(parameters):
    harness = Harness(create_fetch_subtree(parameters, "pink"), parameters, Scene(tubes=[SceneTube("pink", 1.5, 0.0)]))
    moves = harness.robot.send_velocity

    def wheels_spin_in_place_until_the_first_recovery():
        harness.robot.send_velocity = moves if harness.recoveries else (lambda linear, angular: None)

    trace = harness.trace(*FETCH, each_tick=wheels_spin_in_place_until_the_first_recovery)

    # The approach notices it is not moving long before its timeout; the re-search
    # finds the tube again and the second approach gets there.
    assert trace == [
        (R, S, R, I, I, I, I), (R, S, S, R, I, I, I), (R, S, S, F, I, I, I), (R, S, S, F, I, I, S),
        (R, S, R, I, I, I, S), (R, S, S, R, I, I, S), (R, S, S, S, R, I, S), (R, S, S, S, S, R, S),
        (S, S, S, S, S, S, S)]
    (record,) = harness.recoveries
    assert record.kind == "Re-search"
    assert record.cause == ("Approach the pink tube: blocked on the way to the pink tube: "
                            "commanded forward but not moving")
    assert record.time < parameters.mission.timeouts.approach_s


def test_fetch_escalates_re_search_back_up_and_turn_a_new_vantage_point_then_gives_up(parameters_without_arena_search):
    parameters = parameters_without_arena_search
    harness = Harness(create_fetch_subtree(parameters, "pink"), parameters, Scene())

    trace = harness.trace("Fetch the pink tube", "Find the pink tube", max_ticks=40000)

    assert trace[-1] == (F, F)
    fetch_level = [record for record in harness.recoveries if record.step == "Fetch the pink tube"]
    assert [record.kind for record in fetch_level] == ["Re-search", "Back up and turn", "Move to a new vantage point"]
    not_seen = "Look around for the pink tube: the pink tube not seen in a full turn"
    finds = f"Find the pink tube: gave up after 4 attempts ({not_seen})"
    assert all(record.cause == finds for record in fetch_level)
    assert harness.last_failure == f"Fetch the pink tube: gave up after 4 attempts ({finds})"
    assert harness.robot.joints["joint2"] == pytest.approx(parameters.arm.pose("stow")[1])
    assert harness.robot.last_velocity() == (0.0, 0.0)


DELIVER = ("Deliver while holding the pink tube", "Still holding the pink tube?", "Find tag 3",
           "Line up in front of tag 3", "Approach tag 3", "Arm to place", "Release the pink tube", "Lift the arm clear")


def _carrying_pink(parameters, subtree, state=None):
    harness = Harness(subtree, parameters, Scene(tubes=[SceneTube("pink", GRIPPER_AHEAD, 0.0)],
                                                 tags=[SceneTag(3, 1.2, -0.9)]),
                      state=state or MissionState(carrying="pink"))
    harness.robot.holding = "pink"
    harness.robot.joints[GRIPPER_JOINT] = 0.004
    return harness


def test_deliver_success_path(parameters):
    harness = _carrying_pink(parameters, create_deliver_subtree(parameters, "pink", 3))

    assert harness.trace(*DELIVER) == [
        (R, S, R, I, I, I, I, I), (R, S, S, S, R, I, I, I), (R, S, S, S, S, R, I, I),
        (R, S, S, S, S, S, R, I), (R, S, S, S, S, S, S, R), (S, S, S, S, S, S, S, S)]
    assert harness.state.position_of("pink") == 3 and harness.state.carrying is None
    assert harness.robot.scene.tube("pink").standing


def test_deliver_stops_when_the_tube_slips_in_transport(parameters):
    harness = _carrying_pink(parameters, create_deliver_subtree(parameters, "pink", 3))

    def slips_while_approaching():
        if harness.status("Approach tag 3") == R:
            harness.robot.joints[GRIPPER_JOINT] = -0.01
            harness.robot.holding = None

    trace = harness.trace(*DELIVER, each_tick=slips_while_approaching)

    assert trace == [(R, S, R, I, I, I, I, I), (R, S, S, S, R, I, I, I), (F, F, I, I, I, I, I, I)]
    assert harness.last_failure == "Still holding the pink tube?: the pink tube slipped from the gripper"
    assert harness.state.carrying is None
    assert harness.robot.last_velocity() == (0.0, 0.0)


DELIVER_RECOVERY = ("Deliver the pink tube to tag 3", "Find tag 3", "Line up in front of tag 3", "Approach tag 3",
                    "Arm to place", "Release the pink tube", "Lift the arm clear")


def test_deliver_recovery_path_backs_up_and_turns_when_the_tag_is_lost(parameters):
    harness = _carrying_pink(parameters, create_deliver_subtree(parameters, "pink", 3))

    def camera_blinks_during_the_first_approach():
        harness.eyes.blind = harness.status("Approach tag 3") == R and not harness.recoveries

    trace = harness.trace(*DELIVER_RECOVERY, each_tick=camera_blinks_during_the_first_approach)

    # The failed approach stays on record while the robot backs up and turns; then
    # the task starts again from finding the tag.
    assert trace == [
        (R, R, I, I, I, I, I), (R, S, S, R, I, I, I), (R, S, S, F, I, I, I),
        (R, R, I, I, I, I, I), (R, S, S, R, I, I, I), (R, S, S, S, R, I, I), (R, S, S, S, S, R, I),
        (R, S, S, S, S, S, R), (S, S, S, S, S, S, S)]
    (record,) = harness.recoveries
    assert (record.kind, record.step) == ("Back up and turn", "Deliver the pink tube to tag 3")
    assert record.cause == "Approach tag 3: lost sight of tag 3 for 2.0 s"
    assert harness.state.position_of("pink") == 3


def test_deliver_gives_up_with_the_reason_after_backing_up_and_a_new_vantage_point(parameters):
    harness = _carrying_pink(parameters, create_deliver_subtree(parameters, "pink", 3))

    def arm_stuck_whenever_it_lowers_to_place():
        harness.robot.arm_speed_factor = 0.0 if harness.status("Arm to place") == R else 1.0

    trace = harness.trace(*DELIVER_RECOVERY, each_tick=arm_stuck_whenever_it_lowers_to_place, max_ticks=20000)

    attempt = [(R, R, I, I, I, I, I), (R, S, S, R, I, I, I), (R, S, S, S, R, I, I), (R, S, S, S, F, I, I)]
    assert trace == attempt + attempt + attempt[:3] + [(F, S, S, S, F, I, I)]
    assert [record.kind for record in harness.recoveries] == ["Back up and turn", "Move to a new vantage point"]
    assert harness.last_failure == ("Deliver the pink tube to tag 3: gave up after 3 attempts "
                                    "(Arm to place: the arm did not reach place in time)")
    # Still held: setting it down or giving it up is the action's decision.
    assert harness.robot.holding == "pink"
    assert harness.robot.last_velocity() == (0.0, 0.0)


CHECK = ("Check the pink tube at tag 3", "Back away from tag 3", "Stow the arm", "See the pink tube at tag 3",
         "Compare the world with the plan and re-plan")


def test_check_path_confirms_the_placement_and_plans_the_next_action(parameters, q_matrix):
    harness = Harness(create_check_subtree(parameters, Policy(q_matrix), ("pink", 3)), parameters,
                      Scene(tubes=[SceneTube("pink", 0.45, 0.0)], tags=[SceneTag(3, 0.58, 0.0)]),
                      state=MissionState(positions=(3, 0, 0), changed_at=(0.0, -1.0, -1.0)))

    # Backing away, the camera already sees the tube standing at the tag: the rest is at once.
    assert harness.trace(*CHECK) == [(R, R, I, I, I), (S, S, S, S, S)]
    assert harness.state.is_done("pink", 3)
    assert harness.state.next_action == ("green", 1)


def test_check_path_re_plans_when_the_tube_is_not_at_the_tag(parameters, q_matrix):
    harness = Harness(create_check_subtree(parameters, Policy(q_matrix), ("pink", 3)), parameters,
                      Scene(tags=[SceneTag(3, 0.58, 0.0)]),
                      state=MissionState(positions=(3, 0, 0), changed_at=(0.0, -1.0, -1.0)))

    # Backing away, the camera sees the tag clearly without the tube: the look fails at once.
    assert harness.trace(*CHECK) == [(R, R, I, I, I), (S, S, S, F, S)]
    assert harness.state.positions == (0, 0, 0)
    assert harness.state.next_action == ("pink", 3)
    assert [record.kind for record in harness.recoveries] == ["re-plan"]


ACTION = ("pink to tag 3", "The pink tube seen at tag 3?", "Announce pink to tag 3", "Have the pink tube",
          "The pink tube released at tag 3", "Check the pink tube at tag 3")


def test_action_success_path(parameters, q_matrix):
    harness = Harness(create_action_subtree(parameters, Policy(q_matrix), ("pink", 3)), parameters,
                      Scene(tubes=[SceneTube("pink", 0.8, 0.6)], tags=[SceneTag(3, 1.0, -1.2)]))

    # Once the work is under way the selector (with memory) no longer asks whether it is done.
    assert harness.trace(*ACTION) == [
        (R, F, S, R, I, I), (R, I, S, R, I, I), (R, I, S, S, R, I), (R, I, S, S, S, R), (S, I, S, S, S, S)]
    assert harness.robot.announced == [("pink", 3)]
    assert harness.state.is_done("pink", 3) and harness.state.next_action == ("green", 1)


def test_an_action_already_done_is_skipped(parameters, q_matrix):
    harness = Harness(create_action_subtree(parameters, Policy(q_matrix), ("pink", 3)), parameters,
                      state=MissionState(positions=(3, 0, 0), verified=frozenset({"pink"})))

    assert harness.trace(*ACTION) == [(S, S, I, I, I, I)]
    assert harness.robot.announced == []


GIVE_UP = ("pink to tag 3", "Put the pink tube at tag 3", "Set the pink tube down here",
           "Give up on pink to tag 3, go on with the rest")


def test_giving_up_while_carrying_sets_the_tube_down_first(parameters_without_arena_search, q_matrix):
    # Tag 3 is nowhere to be seen: delivering fails, the action is started over once,
    # fails again and is given up on, with the tube set down rather than dropped.
    parameters = parameters_without_arena_search
    harness = Harness(create_action_subtree(parameters, Policy(q_matrix), ("pink", 3)), parameters,
                      Scene(tubes=[SceneTube("pink", GRIPPER_AHEAD, 0.0)]), state=MissionState(carrying="pink"))
    harness.robot.holding = "pink"
    harness.robot.joints[GRIPPER_JOINT] = 0.004
    opened_at = []

    def note_the_arm_as_the_gripper_opens():
        if harness.robot.holding is None and not opened_at:
            opened_at.append(harness.robot.joints["joint2"])

    trace = harness.trace(*GIVE_UP, max_ticks=20000, each_tick=note_the_arm_as_the_gripper_opens)

    put, set_down, give_up = (tuple(row[index] for row in trace) for index in (1, 2, 3))
    assert put.index(F) <= set_down.index(R) < set_down.index(S) <= give_up.index(S)
    assert R not in give_up and trace[-1][0] == S
    assert opened_at == [pytest.approx(parameters.arm.pose("place")[1], abs=parameters.mission.arm.joint_tolerance)]
    assert harness.robot.scene.tube("pink").standing
    assert harness.state.carrying is None and harness.state.next_action == ("green", 1)
    kinds = [record.kind for record in harness.recoveries]
    assert kinds.count("Start the action over") == 1 and kinds[-1] == "give up"


BACK_UP = ("Back up and turn", "Back up", "Turn away")


def test_back_up_and_turn_backs_up_at_most_max_reverse_then_turns(parameters):
    harness = Harness(create_back_up_and_turn(parameters), parameters)

    assert harness.trace(*BACK_UP) == [(R, R, I), (R, S, R), (S, S, S)]
    assert -harness.robot.pose.x <= parameters.mission.safety.max_reverse + 0.015


def test_back_up_and_turn_ends_soon_when_the_backup_limit_refuses_to_reverse(parameters):
    harness = Harness(create_back_up_and_turn(parameters), parameters)
    harness.robot.backup_room = 0.0

    assert harness.trace(*BACK_UP) == [(R, R, I), (F, F, I)]
    assert harness.clock() <= parameters.mission.safety.backup_blocked_s + 0.1
    assert "backup limit" in harness.last_failure


@pytest.mark.parametrize("gripper, sets_down", [("closed on the tube", True), ("open", False)])
def test_before_giving_up_a_tube_the_gripper_closed_on_is_set_down_carried_or_not(parameters, gripper, sets_down):
    # Randomized seed 3726: green, grasped but twice "not seen in the gripper", was given
    # up on and carried off unknowingly, then dropped from the carry pose.
    harness = Harness(create_set_down_subtree(parameters, "pink"), parameters,
                      Scene(tubes=[SceneTube("pink", GRIPPER_AHEAD, 0.0)]), state=MissionState())
    if sets_down:
        harness.robot.holding = "pink"
        harness.robot.joints[GRIPPER_JOINT] = 0.004

    harness.tick_until(lambda: harness.subject.status == S, max_ticks=4000)

    assert harness.robot.holding is None and harness.robot.scene.tube("pink").standing
    assert bool(harness.robot.arm_trajectories) == sets_down
