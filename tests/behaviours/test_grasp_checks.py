"""VerifyGrasp, HoldGrasp, StillHolding and ReleaseTube: a grasp judged by gripper and
camera, held low until it is sure, a slip noticed in transport, a release recorded in
the mission state."""
from dataclasses import replace

import pytest

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.grasp_checks import (
    HoldGrasp, IsGripping, IsNotFallen, NoteGraspView, RecordCarrying, ReleaseTube, StillHolding, VerifyGrasp,
)
from bt_executor.mission.mission_state import MissionState
from bt_executor.robot.types import GRIPPER_JOINT
from scripted_robot import GRIPPER_AHEAD, Scene, SceneTube
from tick_harness import Harness, Status


def _holding(parameters, colour="pink"):
    scene = Scene(tubes=[SceneTube(colour, GRIPPER_AHEAD, 0.0)])
    harness = Harness(VerifyGrasp(name="Check pink held", parameters=parameters, colour="pink"), parameters, scene)
    harness.robot.holding = colour
    harness.robot.joints[GRIPPER_JOINT] = 0.004
    harness.robot.joints["joint1"] = 0.0
    return harness


def test_a_stalled_gripper_with_the_lifted_tube_in_view_holds_it(parameters):
    harness = _holding(parameters)

    assert harness.tick() == Status.SUCCESS
    assert harness.state.gripped == "pink" and harness.state.carrying is None


def test_a_gripper_closed_past_the_tube_is_empty(parameters):
    harness = _holding(parameters)
    harness.robot.joints[GRIPPER_JOINT] = -0.01

    assert harness.tick() == Status.FAILURE
    assert harness.last_failure == "Check pink held: the gripper closed empty (opening -0.0100 m)"
    assert harness.state.gripped is None


def test_a_tube_still_standing_on_the_floor_is_not_held(parameters):
    # The fingers stalled, but the camera sees the tube's top at the horizon: not lifted.
    harness = _holding(parameters)
    harness.robot.holding = None

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.FAILURE
    assert harness.last_failure == "Check pink held: the pink tube is not seen in the gripper"


def _top_in_view(harness):
    (tube,) = harness.eyes.see().tubes
    return tube.bbox[1]


def test_a_tube_whose_top_rose_with_the_lift_is_held(parameters):
    # Seen before the lift 20 px lower: it rose, whatever the horizon says.
    harness = _holding(parameters)
    harness.blackboard.set(keys.GRASP_VIEW, _top_in_view(harness) + 20)

    assert harness.tick() == Status.SUCCESS


def test_a_thin_lifted_tube_in_a_dim_room_is_held(parameters):
    # Randomized seed 3726: a 4 cm tube, its mask thinned by dim light, showed 11-12 px
    # by 128 (1150 px) and went unseen at a 1500 px minimum, twice.
    harness = _holding(parameters)
    see = harness.eyes.see

    def thin():
        frame = see()
        (tube,) = frame.tubes
        x, y, _width, height = tube.bbox
        return replace(frame, tubes=(replace(tube, bbox=(x, y, 11, height), area=11.0 * height),))

    harness.eyes.see = thin
    assert 11 * thin().tubes[0].bbox[3] < 1500

    assert harness.tick() == Status.SUCCESS


def test_a_tube_that_did_not_rise_with_the_lift_is_not_held_even_above_the_horizon(parameters):
    # The fingers slid up the tube: its top shows where it showed before the lift.
    harness = _holding(parameters)
    harness.blackboard.set(keys.GRASP_VIEW, _top_in_view(harness) + 2)

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.FAILURE
    assert harness.last_failure == "Check pink held: the pink tube is not seen in the gripper"


def test_the_view_before_the_lift_notes_the_tubes_top_row_or_nothing(parameters):
    scene = Scene(tubes=[SceneTube("pink", GRIPPER_AHEAD, 0.0)])
    harness = Harness(NoteGraspView(name="Note pink", parameters=parameters, colour="pink"), parameters, scene)

    assert harness.tick() == Status.SUCCESS
    assert harness.blackboard.get(keys.GRASP_VIEW) == _top_in_view(harness)

    harness.robot.scene.tubes.clear()
    harness.tick(2)
    assert harness.blackboard.get(keys.GRASP_VIEW) is None


def _holding_low(parameters):
    harness = Harness(HoldGrasp(name="Hold pink low", parameters=parameters, colour="pink"), parameters,
                      state=MissionState(gripped="pink"))
    harness.robot.holding = "pink"
    harness.robot.joints[GRIPPER_JOINT] = 0.004
    return harness


def test_a_held_tube_that_keeps_the_fingers_stalled_for_hold_s_is_sure(parameters):
    harness = _holding_low(parameters)
    hold_s = parameters.mission.gripper.hold_s

    assert harness.tick() == Status.RUNNING
    started = harness.clock()
    harness.tick_until(lambda: harness.subject.status != Status.RUNNING)

    assert harness.subject.status == Status.SUCCESS
    assert harness.clock() - started == pytest.approx(hold_s, abs=0.06)
    assert harness.state.gripped == "pink"


def test_the_hold_counts_from_when_the_gripper_closed_on_the_tube(parameters):
    # The lift and the check after the close held the tube low already: a close that
    # ended 3 s ago leaves hold_s - 3 s to hold.
    harness = _holding_low(parameters)
    harness.blackboard.set(keys.GRIPPER_CLOSED_AT, harness.clock() - 3.0)
    hold_s = parameters.mission.gripper.hold_s

    assert harness.tick() == Status.RUNNING
    started = harness.clock()
    harness.tick_until(lambda: harness.subject.status != Status.RUNNING)

    assert harness.subject.status == Status.SUCCESS
    assert harness.clock() - started == pytest.approx(hold_s - 3.0, abs=0.06)


def test_a_tube_slipping_out_during_the_hold_fails_it_and_leaves_the_gripper_empty(parameters):
    harness = _holding_low(parameters)
    assert harness.tick() == Status.RUNNING

    harness.robot.holding = None
    harness.robot.joints[GRIPPER_JOINT] = -0.01

    assert harness.tick() == Status.FAILURE
    assert harness.last_failure == "Hold pink low: the pink tube slipped from the gripper"
    assert harness.state.gripped is None


def test_a_verified_grip_is_remembered_while_the_gripper_still_stalls(parameters):
    harness = Harness(IsGripping(name="Gripping pink?", parameters=parameters, colour="pink"), parameters,
                      state=MissionState(gripped="pink"))
    harness.robot.joints[GRIPPER_JOINT] = 0.004
    assert harness.tick() == Status.SUCCESS

    harness.robot.joints[GRIPPER_JOINT] = -0.01
    assert harness.tick() == Status.FAILURE
    assert harness.last_failure is None


def test_in_the_carry_pose_a_gripped_tube_becomes_carried_unless_it_slipped(parameters):
    harness = Harness(RecordCarrying(name="Carry pink", parameters=parameters, colour="pink"), parameters,
                      state=MissionState(gripped="pink"))
    harness.robot.joints[GRIPPER_JOINT] = 0.004
    assert harness.tick() == Status.SUCCESS
    assert (harness.state.gripped, harness.state.carrying) == (None, "pink")

    harness.state = MissionState(gripped="pink")
    harness.robot.joints[GRIPPER_JOINT] = -0.01
    assert harness.tick() == Status.FAILURE
    assert harness.last_failure == "Carry pink: the pink tube slipped from the gripper"
    assert (harness.state.gripped, harness.state.carrying) == (None, None)


def test_a_slip_in_transport_fails_the_watch_and_drops_the_tube_from_the_state(parameters):
    harness = Harness(StillHolding(name="Still holding pink?", parameters=parameters, colour="pink"), parameters,
                      state=MissionState(carrying="pink"))
    harness.robot.joints[GRIPPER_JOINT] = 0.004
    assert harness.tick() == Status.SUCCESS

    harness.robot.joints[GRIPPER_JOINT] = -0.01

    assert harness.tick() == Status.FAILURE
    assert harness.last_failure == "Still holding pink?: the pink tube slipped from the gripper"
    assert harness.state.carrying is None


def test_watching_is_moot_when_not_carrying_that_tube(parameters):
    harness = Harness(StillHolding(name="Still holding pink?", parameters=parameters, colour="pink"), parameters,
                      state=MissionState(carrying=None))
    harness.robot.joints[GRIPPER_JOINT] = -0.01

    assert harness.tick() == Status.SUCCESS


def test_a_release_records_the_tube_at_the_tag_unverified_then_opens(parameters):
    state = replace(MissionState(carrying="pink", verified=frozenset({"pink"})))
    harness = Harness(ReleaseTube(name="Release pink", parameters=parameters, colour="pink", tag=3), parameters,
                      state=state)
    harness.robot.joints[GRIPPER_JOINT] = 0.004

    assert harness.tick() == Status.RUNNING
    assert harness.state.carrying is None
    assert harness.state.position_of("pink") == 3
    assert "pink" not in harness.state.verified
    assert harness.state.changed_since("pink") == pytest.approx(harness.clock())
    assert harness.robot.gripper_goals[-1][1] == parameters.arm.gripper.open
    harness.tick_until(lambda: False)
    assert harness.subject.status == Status.SUCCESS


def test_a_tube_seen_lying_in_enough_frames_is_fallen_and_cannot_be_fetched(parameters):
    scene = Scene(tubes=[SceneTube("pink", 1.0, 0.0)])
    harness = Harness(IsNotFallen(name="Not fallen?", parameters=parameters, colour="pink"), parameters, scene)
    frame_ticks = 2  # FakeEyes takes a frame every 1/15 s, the tree ticks every 1/20 s
    harness.tick(frame_ticks)  # seen standing first: it falls where it stood
    scene.tubes[0].standing = False

    statuses = [harness.tick() for _ in range(parameters.mission.tubes.fallen_frames * frame_ticks)]

    assert statuses[0] == Status.SUCCESS and statuses[-1] == Status.FAILURE
    assert harness.last_failure == "Not fallen?: the pink tube lies fallen over on the floor; it cannot be grasped"
    scene.tubes[0].standing = True
    harness.tick(2)
    assert harness.subject.status == Status.SUCCESS
