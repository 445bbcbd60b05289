"""Specification of jerk-limited gripper motions (their durations size the gripper goal timeouts)."""
from __future__ import annotations

import pytest
import ruckig
from hypothesis import given, settings
from hypothesis import strategies as st

from bt_executor.motion.arm_config import load_arm_config
from bt_executor.motion.gripper_motion import GripperKinematicState, plan_gripper_motion
from bt_executor.motion.jerk_limited_profile import POSITION_TOLERANCE, MotionPlanningError

CONFIG = load_arm_config()
GRIPPER = CONFIG.gripper
OPENINGS = st.floats(GRIPPER.position_min, GRIPPER.position_max)


def ruckig_duration(start: float, target: float) -> float:
    parameters = ruckig.InputParameter(1)
    parameters.current_position = [start]
    parameters.target_position = [target]
    parameters.max_velocity = [GRIPPER.max_velocity]
    parameters.max_acceleration = [GRIPPER.max_acceleration]
    parameters.max_jerk = [GRIPPER.max_jerk]
    trajectory = ruckig.Trajectory(1)
    assert ruckig.Ruckig(1).calculate(parameters, trajectory) == ruckig.Result.Working
    return trajectory.duration


@settings(max_examples=60, deadline=None)
@given(start=OPENINGS, target=OPENINGS)
def test_gripper_motions_match_ruckig_and_keep_the_gripper_limits(start, target):
    motion = plan_gripper_motion(CONFIG, start, target)
    assert motion.duration == pytest.approx(ruckig_duration(start, target), rel=1e-12, abs=1e-12)
    for k in range(51):
        state = motion.state_at(motion.duration * k / 50)
        assert GRIPPER.position_min - POSITION_TOLERANCE <= state.position <= GRIPPER.position_max + POSITION_TOLERANCE
        assert abs(state.velocity) <= GRIPPER.max_velocity + 1e-12
        assert abs(state.acceleration) <= GRIPPER.max_acceleration + 1e-12
    assert motion.state_at(motion.duration) == GripperKinematicState(target, 0.0, 0.0)


def test_closing_takes_as_long_as_opening_and_at_least_the_travel_at_full_speed():
    closing = plan_gripper_motion(CONFIG, GRIPPER.open, GRIPPER.close)
    opening = plan_gripper_motion(CONFIG, GRIPPER.close, GRIPPER.open)
    assert closing.duration == pytest.approx(opening.duration, rel=1e-12)
    assert closing.duration > (GRIPPER.open - GRIPPER.close) / GRIPPER.max_velocity


def test_a_gripper_motion_moves_monotonically_from_start_to_target():
    motion = plan_gripper_motion(CONFIG, GRIPPER.open, GRIPPER.close)
    positions = [motion.state_at(motion.duration * k / 40).position for k in range(41)]
    assert positions[0] == pytest.approx(GRIPPER.open, abs=1e-12)
    assert all(later <= earlier for earlier, later in zip(positions, positions[1:]))
    assert motion.state_at(-1.0) == motion.state_at(0.0)
    assert motion.state_at(motion.duration + 1.0).position == GRIPPER.close


def test_a_gripper_target_outside_its_limits_names_the_gripper_joint():
    with pytest.raises(MotionPlanningError, match=r"^gripper_left_joint: target 0\.03 is outside its limits \[-0\.011, 0\.02\]"):
        plan_gripper_motion(CONFIG, GRIPPER.open, 0.03)
    with pytest.raises(MotionPlanningError, match=r"^gripper_left_joint: start position -0\.02 is outside its limits"):
        plan_gripper_motion(CONFIG, -0.02, GRIPPER.open)
