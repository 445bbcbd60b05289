"""LookAround: turns until the target shows in consecutive frames, towards where it
was last seen, and fails after a full turn without it."""
import pytest

from bt_executor.behaviours.look_around import LookAround
from bt_executor.mission.detections import TagTarget, TubeTarget
from bt_executor.robot.pose_history import Pose2D
from scripted_robot import Scene, SceneTag, SceneTube
from tick_harness import Harness, Status


def test_turns_until_the_tube_is_in_view_and_stops(parameters):
    scene = Scene(tubes=[SceneTube("pink", 0.0, 1.5)])
    harness = Harness(LookAround(name="Look", parameters=parameters, target=TubeTarget("pink")), parameters, scene)

    ticks = harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    # The tube is 90 degrees to the left: found once it is inside the 0.6 rad half field of view.
    assert 1.57 - 0.6 - 0.15 <= harness.robot.pose.yaw <= 1.57 - 0.6 + 0.3
    assert ticks < 40
    assert harness.robot.last_velocity() == (0.0, 0.0)


def test_turns_towards_where_the_target_was_last_seen(parameters):
    scene = Scene(tags=[SceneTag(2, 1.0, -0.5)])
    harness = Harness(LookAround(name="Look", parameters=parameters, target=TagTarget(2)), parameters, scene)
    harness.tick_until(lambda: False)
    assert harness.subject.status == Status.SUCCESS

    # Turned away to the left, the tag is now behind on the right: the shorter way is clockwise.
    harness.robot.pose = Pose2D(0.0, 0.0, 1.5)
    harness.tick()

    assert harness.subject.status == Status.RUNNING
    assert harness.robot.last_velocity()[1] < 0.0


def test_fails_after_a_full_turn_without_the_target(parameters):
    harness = Harness(LookAround(name="Look for pink", parameters=parameters, target=TubeTarget("pink")),
                      parameters, Scene())

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.FAILURE
    assert harness.last_failure == "Look for pink: the pink tube not seen in a full turn"
    assert harness.robot.last_velocity() == (0.0, 0.0)
    turned = sum(abs(angular) * 0.05 for _t, _l, angular in harness.robot.velocity_commands)
    assert turned == pytest.approx(parameters.mission.search.turn_angle, abs=0.2)


def test_a_lying_tube_does_not_count(parameters):
    scene = Scene(tubes=[SceneTube("pink", 1.0, 0.0, standing=False)])
    harness = Harness(LookAround(name="Look", parameters=parameters, target=TubeTarget("pink")), parameters, scene)

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.FAILURE
