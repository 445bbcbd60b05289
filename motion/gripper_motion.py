"""Jerk-limited gripper motions (one joint, metres) planned with ruckig.

The gripper controller takes a position goal, not a trajectory, so the plan serves to
know how long the gripper needs to get there (a goal's timeout) and where it should be
meanwhile.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import ruckig

from bt_executor.motion.arm_config import ArmConfig, GripperConfig
from bt_executor.motion.jerk_limited_profile import JointLimits, plan_profile


@dataclass(frozen=True)
class GripperKinematicState:
    """Gripper opening (m), its rate (m/s) and acceleration (m/s^2)."""

    position: float
    velocity: float
    acceleration: float


@dataclass(frozen=True)
class GripperMotion:
    """A planned gripper motion from rest at ``start_position`` to rest at ``target_position``."""

    start_position: float
    target_position: float
    profile: ruckig.Trajectory = field(repr=False, compare=False)

    @property
    def duration(self) -> float:
        """Seconds the gripper needs at its limits to reach the target."""
        return self.profile.duration

    def state_at(self, t: float) -> GripperKinematicState:
        """Returns the planned state ``t`` seconds after the start, ``t`` clamped to [0, duration]."""
        if t >= self.duration:
            return GripperKinematicState(self.target_position, 0.0, 0.0)
        positions, velocities, accelerations = self.profile.at_time(max(0.0, t))
        return GripperKinematicState(positions[0], velocities[0], accelerations[0])


def gripper_joint_limits(gripper: GripperConfig) -> JointLimits:
    """Returns the gripper's limits in the form the ruckig planner takes."""
    return JointLimits(
        joints=(gripper.joint,),
        position_min=(gripper.position_min,),
        position_max=(gripper.position_max,),
        max_velocity=(gripper.max_velocity,),
        max_acceleration=(gripper.max_acceleration,),
        max_jerk=(gripper.max_jerk,),
    )


def plan_gripper_motion(config: ArmConfig, start_position: float, target_position: float) -> GripperMotion:
    """Plans the time-optimal jerk-limited gripper motion between two openings, at rest at both ends.

    Args:
        config: the arm configuration (its ``gripper`` section is used).
        start_position: the current opening, m.
        target_position: the goal opening, m (e.g. ``config.gripper.open``).

    Returns:
        The planned motion.

    Raises:
        MotionPlanningError (a ValueError): naming the gripper joint when a position is
            outside its limits or not finite.
    """
    start, target = float(start_position), float(target_position)
    trajectory = plan_profile(gripper_joint_limits(config.gripper), (start,), (0.0,), (0.0,), (target,))
    return GripperMotion(start_position=start, target_position=target, profile=trajectory)
