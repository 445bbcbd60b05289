"""FaceWhereSeen: turns towards where the target was last seen, and always succeeds,
stopped, so the hold it runs beside decides."""
import math

import pytest

from bt_executor.behaviours.face_remembered import FaceWhereSeen
from bt_executor.mission.detections import TagTarget
from scripted_robot import Scene, SceneTag
from tick_harness import Harness, Status


def test_it_turns_to_face_where_the_tag_was_seen_and_stops(parameters):
    # Tag 2 is in view on the first tick (0.46 rad to the right), which the subject
    # then turns to face.
    harness = Harness(FaceWhereSeen(name="Face tag 2", parameters=parameters, target=TagTarget(2)), parameters,
                      Scene(tags=[SceneTag(2, 1.0, -0.5)]))

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    assert harness.robot.pose.yaw == pytest.approx(math.atan2(-0.5, 1.0),
                                                   abs=parameters.mission.motion_control.turn_tolerance + 0.02)
    assert harness.robot.last_velocity() == (0.0, 0.0)


def test_a_target_never_seen_leaves_the_robot_as_it_is(parameters):
    harness = Harness(FaceWhereSeen(name="Face tag 2", parameters=parameters, target=TagTarget(2)), parameters)

    assert harness.tick() == Status.SUCCESS
    assert harness.subject.feedback_message == "nothing remembered to face"
    assert harness.robot.pose.yaw == 0.0


def test_something_within_the_arms_reach_on_the_way_stops_the_turn(parameters):
    harness = Harness(FaceWhereSeen(name="Face tag 2", parameters=parameters, target=TagTarget(2)), parameters,
                      Scene(tags=[SceneTag(2, 1.0, -0.5)]))
    harness.robot.scene.wall_range = 0.4  # everything around is within the low arm's reach

    assert harness.tick() == Status.SUCCESS
    assert harness.subject.feedback_message.startswith("not turning with the arm low")
    assert harness.robot.pose.yaw == 0.0
