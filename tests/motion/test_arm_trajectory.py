"""Specification of jerk-limited arm motions: limits, sampling, durations and replanning."""
from __future__ import annotations

import math

import pytest
import ruckig
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bt_executor.motion.arm_config import load_arm_config
from bt_executor.motion.arm_trajectory import (
    ArmMotion,
    JointKinematicState,
    MotionPlanningError,
    plan_arm_motion,
    replan_arm_motion,
)
from bt_executor.motion.jerk_limited_profile import POSITION_TOLERANCE
from bt_executor.robot.types import JointStates, JointTrajectory

CONFIG = load_arm_config()
POSES = tuple(CONFIG.poses)
# Round-off allowance: ruckig's samples sit on a velocity or acceleration limit to
# within about 1e-15; positions may pass a bound by the planner's stated tolerance.
TOLERANCE = 1e-9
RANDOM_CASES = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def ruckig_trajectory(start: JointKinematicState, target) -> ruckig.Trajectory:
    """The trajectory ruckig itself computes for the configured limits."""
    dofs = len(CONFIG.joints)
    parameters = ruckig.InputParameter(dofs)
    parameters.current_position = list(start.positions)
    parameters.current_velocity = list(start.velocities)
    parameters.current_acceleration = list(start.accelerations)
    parameters.target_position = list(target)
    parameters.max_velocity = list(CONFIG.max_velocity)
    parameters.max_acceleration = list(CONFIG.max_acceleration)
    parameters.max_jerk = list(CONFIG.max_jerk)
    trajectory = ruckig.Trajectory(dofs)
    assert ruckig.Ruckig(dofs).calculate(parameters, trajectory) == ruckig.Result.Working
    return trajectory


def overshooting_joints(trajectory: ruckig.Trajectory, margin: float = POSITION_TOLERANCE / 2) -> list[str]:
    """Joints whose position, as ruckig itself finds it, passes a limit by more than
    ``margin`` (by default half the planner's tolerance, so round-off cannot decide)."""
    return [
        joint
        for j, joint in enumerate(CONFIG.joints)
        if trajectory.get_first_time_at_position(j, CONFIG.position_min[j] - margin) is not None
        or trajectory.get_first_time_at_position(j, CONFIG.position_max[j] + margin) is not None
    ]


def ruckig_duration(start: JointKinematicState, target) -> float:
    return ruckig_trajectory(start, target).duration


@st.composite
def reachable_joint_state(draw, index: int) -> tuple[float, float, float]:
    """A joint state a jerk-limited motion can be in: bringing its acceleration to zero
    never carries the velocity past the limit (v + a|a|/2j stays within +-max)."""
    low, high = CONFIG.position_min[index], CONFIG.position_max[index]
    v_max, a_max, jerk = CONFIG.max_velocity[index], CONFIG.max_acceleration[index], CONFIG.max_jerk[index]
    position = draw(st.floats(low, high))
    acceleration = draw(st.floats(-a_max, a_max))
    settled_velocity = draw(st.floats(-v_max, v_max))
    velocity = min(max(settled_velocity - acceleration * abs(acceleration) / (2 * jerk), -v_max), v_max)
    return position, velocity, acceleration


@st.composite
def reachable_start(draw) -> JointKinematicState:
    joints = [draw(reachable_joint_state(index)) for index in range(len(CONFIG.joints))]
    return JointKinematicState(*(tuple(values) for values in zip(*joints)))


def assert_within_limits(trajectory: JointTrajectory) -> None:
    for point in trajectory.points:
        for j, joint in enumerate(CONFIG.joints):
            assert CONFIG.position_min[j] - POSITION_TOLERANCE <= point.positions[j] <= CONFIG.position_max[j] + POSITION_TOLERANCE, joint
            assert abs(point.velocities[j]) <= CONFIG.max_velocity[j] + TOLERANCE, joint
            assert abs(point.accelerations[j]) <= CONFIG.max_acceleration[j] + TOLERANCE, joint


def assert_well_formed(motion: ArmMotion, trajectory: JointTrajectory, period: float) -> None:
    times = [point.time_from_start for point in trajectory.points]
    assert trajectory.joint_names == CONFIG.joints
    assert all(later > earlier for earlier, later in zip(times, times[1:]))
    assert times[0] == pytest.approx(min(period, motion.duration))
    assert times[-1] == motion.duration
    assert trajectory.points[-1].positions == motion.target_positions
    assert trajectory.points[-1].velocities == (0.0,) * len(CONFIG.joints)
    assert all(later - earlier <= period + 1e-12 for earlier, later in zip(times, times[1:]))


@pytest.mark.parametrize("pose", POSES)
@RANDOM_CASES
@given(start=reachable_start())
def test_motions_from_random_states_to_every_pose_keep_every_limit(pose, start):
    target = CONFIG.pose(pose)
    try:
        motion = plan_arm_motion(CONFIG, start, target)
    except MotionPlanningError as error:
        # Refused only when ruckig's own motion really leaves a position limit, on that joint.
        assert overshooting_joints(ruckig_trajectory(start, target))[0] == str(error).split(":")[0]
        return
    trajectory = motion.to_joint_trajectory()
    assert_within_limits(trajectory)
    assert_well_formed(motion, trajectory, CONFIG.sample_period)
    assert motion.duration == pytest.approx(ruckig_duration(start, target), rel=1e-12, abs=1e-12)
    # Between the samples too, the accepted motion stays within the limits.
    assert overshooting_joints(motion.profile, margin=2 * POSITION_TOLERANCE) == []


@pytest.mark.parametrize("origin", POSES)
@pytest.mark.parametrize("pose", POSES)
def test_pose_to_pose_motions_match_ruckig_and_end_at_rest_on_the_pose(origin, pose):
    start = JointKinematicState.at_rest(CONFIG.pose(origin))
    motion = plan_arm_motion(CONFIG, start, CONFIG.pose(pose))
    assert motion.duration == pytest.approx(ruckig_duration(start, CONFIG.pose(pose)), rel=1e-12, abs=1e-12)
    if CONFIG.pose(origin) == CONFIG.pose(pose):
        assert motion.duration == 0.0
        return
    trajectory = motion.to_joint_trajectory()
    assert_within_limits(trajectory)
    assert_well_formed(motion, trajectory, CONFIG.sample_period)


def test_the_start_point_is_not_sent_and_points_fall_on_the_sample_grid():
    motion = plan_arm_motion(CONFIG, JointKinematicState.at_rest(CONFIG.pose("stow")), CONFIG.pose("grasp"))
    trajectory = motion.to_joint_trajectory(0.1)
    times = [point.time_from_start for point in trajectory.points]
    assert len(times) == math.ceil(motion.duration / 0.1)
    assert times[:-1] == pytest.approx([0.1 * k for k in range(1, len(times))])
    assert times[0] > 0.0


def test_points_carry_ruckigs_state_at_their_time():
    motion = plan_arm_motion(CONFIG, JointKinematicState.at_rest(CONFIG.pose("stow")), CONFIG.pose("carry"))
    for point in motion.to_joint_trajectory().points[:-1]:
        positions, velocities, accelerations = motion.profile.at_time(point.time_from_start)
        assert point.positions == tuple(positions)
        assert point.velocities == tuple(velocities)
        assert point.accelerations == tuple(accelerations)


def test_a_motion_already_at_its_target_holds_it_one_sample_ahead():
    motion = plan_arm_motion(CONFIG, JointKinematicState.at_rest(CONFIG.pose("grasp")), CONFIG.pose("grasp"))
    assert motion.duration == 0.0
    (point,) = motion.to_joint_trajectory().points
    assert point.time_from_start == CONFIG.sample_period
    assert point.positions == CONFIG.pose("grasp")


def test_state_at_is_clamped_to_the_motion():
    start = JointKinematicState.at_rest(CONFIG.pose("stow"))
    motion = plan_arm_motion(CONFIG, start, CONFIG.pose("lift"))
    assert motion.state_at(-1.0) == motion.state_at(0.0)
    assert motion.state_at(0.0).positions == pytest.approx(start.positions, abs=1e-12)
    assert motion.state_at(motion.duration + 5.0) == JointKinematicState.at_rest(CONFIG.pose("lift"))


def test_a_motion_moves_the_slowest_joints_time_optimally_and_all_joints_together():
    stow, carry = CONFIG.pose("stow"), CONFIG.pose("carry")
    motion = plan_arm_motion(CONFIG, JointKinematicState.at_rest(stow), carry)
    # joint1 travels furthest (1.3 rad): at its limits it needs at least distance / max velocity.
    assert motion.duration >= 1.3 / CONFIG.max_velocity[0]
    halfway = motion.state_at(motion.duration / 2)
    for j in range(len(CONFIG.joints)):
        if stow[j] != carry[j]:
            assert min(stow[j], carry[j]) < halfway.positions[j] < max(stow[j], carry[j])


PLANS = [("stow", "grasp", "stow"), ("pre_grasp", "carry", "place"), ("carry", "stow", "carry"), ("stow", "carry", "grasp")]


@pytest.mark.parametrize(("origin", "first", "second"), PLANS)
@pytest.mark.parametrize("fraction", [0.05, 0.3, 0.5, 0.77, 0.95])
def test_an_interrupted_motion_is_replanned_continuously(origin, first, second, fraction):
    interrupted = plan_arm_motion(CONFIG, JointKinematicState.at_rest(CONFIG.pose(origin)), CONFIG.pose(first))
    elapsed = fraction * interrupted.duration
    replanned = replan_arm_motion(CONFIG, interrupted, elapsed, CONFIG.pose(second))

    at_splice = interrupted.state_at(elapsed)
    assert replanned.start == at_splice
    begins = replanned.state_at(0.0)
    assert begins.positions == pytest.approx(at_splice.positions, abs=1e-12)
    assert begins.velocities == pytest.approx(at_splice.velocities, abs=1e-12)
    assert begins.accelerations == pytest.approx(at_splice.accelerations, abs=1e-12)
    assert replanned.duration == pytest.approx(ruckig_duration(at_splice, CONFIG.pose(second)), rel=1e-12)

    # What the arm is commanded across the splice: the old points up to the interruption,
    # then the new ones. No jump bigger than the limits allow between neighbours.
    period = CONFIG.sample_period
    executed = [(0.0, interrupted.start.positions, interrupted.start.velocities)]
    executed += [(p.time_from_start, p.positions, p.velocities) for p in interrupted.to_joint_trajectory().points if p.time_from_start < elapsed]
    executed.append((elapsed, at_splice.positions, at_splice.velocities))
    executed += [(elapsed + p.time_from_start, p.positions, p.velocities) for p in replanned.to_joint_trajectory().points]
    for (t0, p0, v0), (t1, p1, v1) in zip(executed, executed[1:]):
        dt = t1 - t0
        assert 0.0 < dt <= period + 1e-12
        for j in range(len(CONFIG.joints)):
            assert abs(p1[j] - p0[j]) <= CONFIG.max_velocity[j] * dt + TOLERANCE
            assert abs(v1[j] - v0[j]) <= CONFIG.max_acceleration[j] * dt + TOLERANCE
    assert_within_limits(replanned.to_joint_trajectory())
    assert executed[-1][1] == CONFIG.pose(second)


@pytest.mark.parametrize("fraction", [0.2, 0.5, 0.8])
def test_replanning_to_the_same_target_finishes_when_the_original_would(fraction):
    interrupted = plan_arm_motion(CONFIG, JointKinematicState.at_rest(CONFIG.pose("stow")), CONFIG.pose("carry"))
    elapsed = fraction * interrupted.duration
    replanned = replan_arm_motion(CONFIG, interrupted, elapsed, CONFIG.pose("carry"))
    assert elapsed + replanned.duration == pytest.approx(interrupted.duration, abs=1e-6)


def test_a_target_outside_the_limits_names_the_joint():
    with pytest.raises(MotionPlanningError, match=r"^joint3: target 1\.45 is outside its limits \[-1\.5, 1\.4\]"):
        plan_arm_motion(CONFIG, JointKinematicState.at_rest(CONFIG.pose("stow")), (0.0, 0.0, 1.45, 0.0))


def test_a_start_outside_the_limits_names_the_joint():
    with pytest.raises(MotionPlanningError, match=r"^joint4: start position -1\.8 is outside its limits"):
        plan_arm_motion(CONFIG, JointKinematicState.at_rest((0.0, 0.0, 0.0, -1.8)), CONFIG.pose("stow"))


def test_a_start_that_cannot_brake_before_a_limit_names_the_joint():
    # From 0.9 rad/s the jerk ramp to full deceleration covers 0.1454 rad, braking at
    # 3.7 rad/s^2 a further 0.0420 rad: joint2 would stop at 1.6374, past its 1.5 limit.
    start = JointKinematicState((0.0, 1.45, 0.0, 0.0), (0.0, 0.9, 0.0, 0.0))
    with pytest.raises(MotionPlanningError, match=r"^joint2: starting at 1\.45 moving at 0\.9, the motion would reach 1\.637"):
        plan_arm_motion(CONFIG, start, CONFIG.pose("stow"))


def test_an_overshoot_while_braking_at_constant_deceleration_is_caught():
    # joint3 accelerating towards its 1.4 limit turns round at 1.4241, inside a
    # constant-deceleration segment (ruckig's own position_extrema reports 1.3858 here).
    start = JointKinematicState((0.0, 0.0, 1.125, 0.0), (0.0, 0.0, 0.65, 0.0), (0.0, 0.0, 3.0, 0.0))
    assert overshooting_joints(ruckig_trajectory(start, CONFIG.pose("carry"))) == ["joint3"]
    with pytest.raises(MotionPlanningError, match=r"^joint3: .*would reach 1\.4241"):
        plan_arm_motion(CONFIG, start, CONFIG.pose("carry"))


def test_a_target_of_the_wrong_length_or_not_finite_is_rejected():
    start = JointKinematicState.at_rest(CONFIG.pose("stow"))
    with pytest.raises(MotionPlanningError, match="target: expected 4 values for joint1, joint2, joint3, joint4, got 3"):
        plan_arm_motion(CONFIG, start, (0.0, 0.0, 0.0))
    with pytest.raises(MotionPlanningError, match="joint2: target nan is not a finite number"):
        plan_arm_motion(CONFIG, start, (0.0, float("nan"), 0.0, 0.0))


def test_a_kinematic_state_defaults_to_rest_and_checks_its_lengths():
    assert JointKinematicState((1.0, 2.0)) == JointKinematicState((1.0, 2.0), (0.0, 0.0), (0.0, 0.0))
    assert JointKinematicState.at_rest([1, 2]).positions == (1.0, 2.0)
    with pytest.raises(ValueError, match="2 positions but 1 velocities"):
        JointKinematicState((1.0, 2.0), (0.0,))


def test_a_kinematic_state_reads_joint_states_by_name():
    states = JointStates(
        stamp=3.0,
        positions={"gripper_left_joint": 0.01, "joint4": 0.4, "joint3": 0.3, "joint2": 0.2, "joint1": 0.1},
        velocities={"joint2": -0.5},
    )
    state = JointKinematicState.from_joint_states(states, CONFIG.joints)
    assert state == JointKinematicState((0.1, 0.2, 0.3, 0.4), (0.0, -0.5, 0.0, 0.0))
    with pytest.raises(ValueError, match="no position for joint4"):
        JointKinematicState.from_joint_states(JointStates(stamp=0.0, positions={"joint1": 0.0, "joint2": 0.0, "joint3": 0.0}), CONFIG.joints)


def test_a_non_positive_sample_period_is_rejected():
    motion = plan_arm_motion(CONFIG, JointKinematicState.at_rest(CONFIG.pose("stow")), CONFIG.pose("grasp"))
    with pytest.raises(ValueError, match="sample_period must be positive"):
        motion.to_joint_trajectory(0.0)
