"""The rules ros2_controllers (Jazzy) apply to what the arm and the gripper are sent.

``jtc_rejection`` is the JointTrajectoryController's check of an incoming trajectory
(``validate_trajectory_msg``): the first broken rule, worded as the controller logs
it, or ``None`` when the controller takes the trajectory. A rejected trajectory
changes nothing: the arm keeps following the previous one. ``trajectory_problems``
adds our own rules for what the executor sends (every joint named, times positive,
positions and velocities within the arm's limits). ``aborted_close`` reads a
GripperActionController result: with ``allow_stalling: false`` a goal that stalls
ends ABORTED at the stall position, which is what closing on a tube looks like; a
stall within the goal tolerance of the closed limit is a gripper that closed empty.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Optional

from bt_executor.motion.arm_config import ArmConfig
from bt_executor.robot.types import JointTrajectory

# The controller compares the last point's velocities with float's epsilon.
_ZERO_VELOCITY = 1.1920929e-07
# GripperActionController's default goal_tolerance (m), which ROBOTIS' OMX configuration keeps.
GRIPPER_GOAL_TOLERANCE = 0.01


def jtc_rejection(trajectory: JointTrajectory, controller_joints: Sequence[str],
                  allow_partial_joints_goal: bool = True,
                  allow_nonzero_velocity_at_trajectory_end: bool = False) -> Optional[str]:
    """Returns why the JointTrajectoryController rejects ``trajectory``, or ``None``.

    Args:
        trajectory: the trajectory as received (stamp 0: start now).
        controller_joints: the controller's ``joints`` parameter.
        allow_partial_joints_goal: the controller's parameter (ROBOTIS' OMX configuration sets it true).
        allow_nonzero_velocity_at_trajectory_end: the controller's parameter (false by default).
    """
    names, points = tuple(trajectory.joint_names), trajectory.points
    if not allow_partial_joints_goal and len(names) != len(controller_joints):
        return "Joints on incoming trajectory don't match the controller joints."
    if not names:
        return "Empty joint names on incoming trajectory."
    if not points:
        return "Empty trajectory received."
    for name in names:
        if name not in controller_joints:
            return f"Incoming joint {name} doesn't match the controller's joints."
    if not allow_nonzero_velocity_at_trajectory_end:
        for name, velocity in zip(names, points[-1].velocities):
            if abs(velocity) > _ZERO_VELOCITY:
                return f"Velocity of last trajectory point of joint {name} is not zero: {velocity:.15f}"
    previous = 0.0
    for index, point in enumerate(points):
        if index > 0 and point.time_from_start <= previous:
            return (f"Time between points {index - 1} and {index} is not strictly increasing, it is "
                    f"{previous:f} and {point.time_from_start:f} respectively")
        previous = point.time_from_start
        for field, values, may_be_empty in (("positions", point.positions, False),
                                            ("velocities", point.velocities, True),
                                            ("accelerations", point.accelerations, True)):
            if not (may_be_empty and not values) and len(values) != len(names):
                return (f"Mismatch between joint_names size ({len(names)}) and {field} ({len(values)}) "
                        f"at point #{index}.")
    return None


def trajectory_problems(trajectory: JointTrajectory, arm: ArmConfig) -> list[str]:
    """Returns what is wrong with a trajectory the executor means to send (empty: nothing).

    Beyond the controller's own rules (as if partial goals were refused, since ours
    name every joint), the first point lies after "now" and every position and
    velocity is within ``arm``'s limits (the URDF's positions, velocities below its
    4.8 rad/s).
    """
    rejection = jtc_rejection(trajectory, arm.joints, allow_partial_joints_goal=False)
    if rejection is not None:
        return [rejection]
    problems = []
    if trajectory.points[0].time_from_start <= 0.0:
        problems.append(f"first point at {trajectory.points[0].time_from_start:g} s: it must lie after now")
    limits = {joint: (low, high, speed) for joint, low, high, speed in
              zip(arm.joints, arm.position_min, arm.position_max, arm.max_velocity)}
    for index, point in enumerate(trajectory.points):
        for name, position in zip(trajectory.joint_names, point.positions):
            low, high, _ = limits[name]
            if not low <= position <= high:
                problems.append(f"point {index}: {name} at {position:.4f} is outside [{low:g}, {high:g}]")
        for name, velocity in zip(trajectory.joint_names, point.velocities):
            speed = limits[name][2]
            if abs(velocity) > speed * (1.0 + 1e-9):
                problems.append(f"point {index}: {name} velocity {velocity:.4f} exceeds {speed:g}")
    return problems


ON_AN_OBJECT, EMPTY = "on an object", "empty"


def aborted_close(goal_position: float, result_position: float, stalled: bool,
                  closed_limit: float) -> Optional[str]:
    """What an ABORTED gripper goal means: ``ON_AN_OBJECT`` for a closing goal that
    stalled short of its position on something (a grasp), ``EMPTY`` for one that
    stalled against the gripper's own closed stop (a goal beyond the joint's limit),
    ``None`` for a gripper that failed.

    Args:
        goal_position: the goal's position (m; smaller is more closed).
        result_position: the result's position, where the fingers stopped.
        stalled: the result's ``stalled`` flag.
        closed_limit: the gripper joint's closed limit (arm.yaml's ``position_min``).
    """
    if result_position <= goal_position:
        return None
    if result_position - closed_limit <= GRIPPER_GOAL_TOLERANCE:
        return EMPTY if stalled else None
    if stalled or result_position - goal_position > GRIPPER_GOAL_TOLERANCE:
        return ON_AN_OBJECT
    return None
