"""CommandGripper: one goal; done when the opening is reached, or (closing) when the
fingers stalled on a tube; opening fails when the gripper does not open in time."""
import pytest

from bt_executor.behaviours.gripper_command import CommandGripper
from bt_executor.motion.gripper_motion import plan_gripper_motion
from bt_executor.robot.types import GRIPPER_JOINT
from scripted_robot import Scene, SceneTube
from tick_harness import TICK, Harness, Status


def test_closing_on_nothing_reaches_the_closed_position(parameters):
    harness = Harness(CommandGripper(name="Close", parameters=parameters, goal="close"), parameters)

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    assert harness.robot.gripper_goals == [(pytest.approx(TICK), parameters.arm.gripper.close)]
    assert harness.robot.joints[GRIPPER_JOINT] == pytest.approx(parameters.arm.gripper.close, abs=0.002)


def test_closing_on_a_tube_succeeds_once_the_fingers_stall(parameters):
    harness = Harness(CommandGripper(name="Close", parameters=parameters, goal="close"), parameters,
                      Scene(tubes=[SceneTube("pink", 0.339, 0.0)]))

    ticks = harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    assert harness.robot.joints[GRIPPER_JOINT] == pytest.approx(0.004)
    duration = plan_gripper_motion(parameters.arm, parameters.arm.gripper.open, parameters.arm.gripper.close).duration
    assert ticks * TICK >= duration


def test_opening_fails_when_the_gripper_does_not_open(parameters):
    harness = Harness(CommandGripper(name="Open", parameters=parameters, goal="open"), parameters)
    harness.robot.joints[GRIPPER_JOINT] = parameters.arm.gripper.close
    harness.robot.send_gripper = lambda position, effort: None

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.FAILURE
    assert harness.last_failure.startswith("Open: the gripper did not open")


def test_an_unknown_goal_is_refused(parameters):
    with pytest.raises(ValueError, match="'open' or 'close'"):
        CommandGripper(name="Squeeze", parameters=parameters, goal="squeeze")
