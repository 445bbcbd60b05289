"""MoveArmToPose: one real ruckig trajectory from the measured joint states, watched
until the pose is reached; held where it is (one point, at rest) when interrupted, and
planned afresh from where the arm is when started again."""
import pytest

from bt_executor.behaviours.arm_motion import MoveArmToPose
from bt_executor.motion.arm_trajectory import JointKinematicState, plan_arm_motion
from bt_executor.robot.types import ARM_JOINTS
from tick_harness import TICK, Harness, Status


def assert_holds(trajectory, joints):
    """One point at rest where ``joints`` are, a little after now."""
    (point,) = trajectory.points
    assert trajectory.joint_names == ARM_JOINTS and point.time_from_start > 0.0
    assert point.positions == pytest.approx([joints[joint] for joint in ARM_JOINTS])
    assert point.velocities == (0.0,) * len(ARM_JOINTS)


def _harness(parameters, pose="pre_grasp"):
    return Harness(MoveArmToPose(name="Arm to pre-grasp", parameters=parameters, pose=pose), parameters)


def test_sends_one_ruckig_trajectory_and_succeeds_when_the_pose_is_reached(parameters):
    harness = _harness(parameters)

    assert harness.tick() == Status.RUNNING
    assert len(harness.robot.arm_trajectories) == 1
    _sent_at, trajectory = harness.robot.arm_trajectories[0]
    expected = plan_arm_motion(parameters.arm, JointKinematicState.at_rest(parameters.arm.pose("stow")),
                               parameters.arm.pose("pre_grasp"))
    times = [point.time_from_start for point in trajectory.points]
    assert trajectory.joint_names == ARM_JOINTS
    assert all(later > earlier for earlier, later in zip(times, times[1:]))
    assert times[-1] == pytest.approx(expected.duration)
    assert trajectory.points[-1].positions == pytest.approx(parameters.arm.pose("pre_grasp"))

    ticks = harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    # Within the joint tolerance a little before ruckig's end, never long after it.
    assert 0.8 * expected.duration <= ticks * TICK <= expected.duration + 2 * TICK
    assert len(harness.robot.arm_trajectories) == 1


def test_fails_with_the_reason_when_the_arm_does_not_get_there_in_time(parameters):
    harness = _harness(parameters)
    harness.robot.arm_speed_factor = 0.2

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.FAILURE
    assert harness.last_failure == "Arm to pre-grasp: the arm did not reach pre_grasp in time"
    assert_holds(harness.robot.arm_trajectories[-1][1], harness.robot.joints)


def test_interrupted_it_stops_the_arm_and_restarted_it_replans_from_where_the_arm_is(parameters):
    harness = _harness(parameters)
    harness.tick(10)
    where = {joint: harness.robot.joints[joint] for joint in ARM_JOINTS}

    harness.subject.stop(Status.INVALID)

    assert_holds(harness.robot.arm_trajectories[-1][1], where)
    harness.tick()
    replanned = harness.robot.arm_trajectories[-1][1]
    assert len(harness.robot.arm_trajectories) == 3
    first = replanned.points[0].positions
    period = parameters.arm.sample_period
    assert all(abs(first[i] - where[joint]) <= parameters.arm.max_velocity[i] * (period + TICK)
               for i, joint in enumerate(ARM_JOINTS))
    assert replanned.points[-1].positions == pytest.approx(parameters.arm.pose("pre_grasp"))


def test_already_at_the_pose_it_succeeds_without_moving(parameters):
    harness = _harness(parameters, pose="stow")

    assert harness.tick() == Status.SUCCESS
    assert harness.robot.arm_trajectories == []


def test_started_before_any_joint_states_it_waits_for_them_then_plans_from_them(parameters):
    harness = _harness(parameters)
    joint_states = harness.robot.latest_joint_states
    harness.robot.latest_joint_states = lambda: None

    assert harness.tick(5) == Status.RUNNING
    assert harness.robot.arm_trajectories == []
    assert harness.subject.feedback_message == "waiting for the first joint states"

    harness.robot.latest_joint_states = joint_states
    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    assert len(harness.robot.arm_trajectories) == 1
