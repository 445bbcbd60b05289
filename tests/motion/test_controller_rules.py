"""The Jazzy JointTrajectoryController's rules, worded as it logs them, our stricter
rules for what the executor sends, and which aborted gripper goal is a grasp."""
import pytest

from bt_executor.motion.arm_config import load_arm_config
from bt_executor.motion.arm_trajectory import JointKinematicState, plan_arm_motion
from bt_executor.motion.controller_rules import EMPTY, ON_AN_OBJECT, aborted_close, jtc_rejection, trajectory_problems
from bt_executor.robot.types import ARM_JOINTS, JointTrajectory, TrajectoryPoint

STILL = (0.0,) * 4


def _point(t, positions=(0.0, -0.7, -0.35, 0.0), velocities=STILL):
    return TrajectoryPoint(t, positions, velocities, ())


@pytest.mark.parametrize("trajectory, reason", [
    (JointTrajectory(ARM_JOINTS, ()), "Empty trajectory received."),
    (JointTrajectory((), (_point(1.0, ()),)), "Empty joint names on incoming trajectory."),
    (JointTrajectory(("joint1", "joint5"), (_point(1.0, (0, 0), (0, 0)),)),
     "Incoming joint joint5 doesn't match the controller's joints."),
    (JointTrajectory(ARM_JOINTS, (_point(1.0, velocities=(0.0, 0.2, 0.0, 0.0)),)),
     "Velocity of last trajectory point of joint joint2 is not zero: 0.200000000000000"),
    (JointTrajectory(ARM_JOINTS, (_point(1.0), _point(1.0))),
     "Time between points 0 and 1 is not strictly increasing, it is 1.000000 and 1.000000 respectively"),
    (JointTrajectory(ARM_JOINTS, (_point(1.0, (0.0, 0.0, 0.0)),)),
     "Mismatch between joint_names size (4) and positions (3) at point #0."),
])
def test_what_the_controller_rejects_it_rejects_with_its_own_words(trajectory, reason):
    assert jtc_rejection(trajectory, ARM_JOINTS) == reason


def test_partial_goals_pass_as_robotis_configures_the_controller_but_not_when_refused():
    partial = JointTrajectory(("joint1",), (TrajectoryPoint(1.0, (0.3,), (), ()),))
    assert jtc_rejection(partial, ARM_JOINTS) is None
    assert jtc_rejection(partial, ARM_JOINTS, allow_partial_joints_goal=False) == \
        "Joints on incoming trajectory don't match the controller joints."


def test_a_planned_motion_passes_every_rule_and_limit_and_a_bad_one_is_named():
    arm = load_arm_config()
    motion = plan_arm_motion(arm, JointKinematicState.at_rest(arm.pose("stow")), arm.pose("carry"))
    assert trajectory_problems(motion.to_joint_trajectory(), arm) == []
    bad = JointTrajectory(ARM_JOINTS, (_point(0.0, (0.0, 1.6, 0.0, 0.0), (0.0, 5.0, 0.0, 0.0)),
                                       _point(1.0)))
    assert trajectory_problems(bad, arm) == ["first point at 0 s: it must lie after now",
                                             "point 0: joint2 at 1.6000 is outside [-1.5, 1.5]",
                                             "point 0: joint2 velocity 5.0000 exceeds 0.9"]


@pytest.mark.parametrize("goal, position, stalled, meaning", [
    (-0.01, 0.004, True, ON_AN_OBJECT),     # closed on a tube
    (-0.01, 0.004, False, ON_AN_OBJECT),    # short of a closing goal by more than the tolerance
    (-0.01, 0.0005, True, ON_AN_OBJECT),    # a thin object, off the stop by more than the tolerance
    (-0.03, -0.011, True, EMPTY),           # a goal beyond the limit stalled at the closed stop
    (-0.01, -0.008, True, EMPTY),           # stalled within the tolerance of the closed stop
    (-0.03, -0.011, False, None),           # aborted at the stop without a stall: a failure
    (0.019, 0.005, True, None),             # an opening that stalled is a failure
    (-0.01, -0.01, False, None),            # at the goal: not a stall
])
def test_an_aborted_close_is_a_grasp_off_the_closed_stop_and_empty_on_it(goal, position, stalled, meaning):
    assert aborted_close(goal, position, stalled, closed_limit=-0.011) == meaning
