"""The OpenMANIPULATOR-X arm: forward kinematics to the gripper centre and a joint
trajectory follower that behaves like ros2_control's JointTrajectoryController (points
followed in time, a new trajectory replaces the old one, one the controller would reject
changes nothing), within the joint limits.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

from bt_executor.motion.controller_rules import jtc_rejection
from bt_executor.robot.geometry import ArmMount
from bt_executor.robot.types import ARM_JOINTS, JointTrajectory
from bt_executor.sim.config import SimArmConfig


@dataclass(frozen=True)
class GripperPose:
    """Gripper centre in the robot frame (x forward, y left, z up from the floor) and the
    horizontal direction the arm points in."""

    x: float
    y: float
    z: float
    heading: float


def gripper_pose(positions: np.ndarray | tuple[float, ...], arm: ArmMount) -> GripperPose:
    """Forward kinematics of joint1..joint4 to the gripper centre.

    Args:
        positions: joint1..joint4 in rad; positive joint2..4 pitch the arm forward/down.
        arm: where the arm sits on the robot, and its links.

    Returns:
        The gripper centre in the robot frame.
    """
    q1, q2, q3, q4 = (float(q) for q in positions)
    reach = arm.link2_forward * math.cos(q2) + arm.link2_up * math.sin(q2)
    z = arm.base_height + arm.joint2_height + arm.link2_up * math.cos(q2) - arm.link2_forward * math.sin(q2)
    pitch = q2 + q3
    reach += arm.link3 * math.cos(pitch)
    z -= arm.link3 * math.sin(pitch)
    pitch += q4
    reach += arm.link4 * math.cos(pitch)
    z -= arm.link4 * math.sin(pitch)
    return GripperPose(x=arm.base_forward + reach * math.cos(q1), y=reach * math.sin(q1), z=z, heading=q1)


class ArmModel:
    """Joint positions of joint1..joint4 following the latest trajectory.

    Args:
        config: arm geometry, limits and start pose.
        offsets: each joint's zero as built, off from its encoder's (a randomized world's):
            the links stand at the reported positions plus these, which the joint states
            do not show.
    """

    def __init__(self, config: SimArmConfig, offsets: tuple[float, ...] | None = None):
        self._config = config
        self._offsets = None if offsets is None else np.array(offsets, dtype=float)
        self._low = np.array(config.limits.position_min, dtype=float)
        self._high = np.array(config.limits.position_max, dtype=float)
        self._max_velocity = np.array(config.limits.max_velocity, dtype=float)
        self.positions = np.clip(np.array(config.start_positions, dtype=float), self._low, self._high)
        self.velocities = np.zeros(len(ARM_JOINTS))
        self._times: list[float] = []
        self._knots: list[np.ndarray] = []
        self._knot_velocities: list[np.ndarray] | None = None
        self._hold = self.positions.copy()
        self._gripper_at: tuple[np.ndarray, GripperPose] | None = None

    def command(self, trajectory: JointTrajectory, now: float) -> None:
        """Replaces the trajectory being followed, starting now.

        As ROBOTIS' OMX configuration has it (``allow_partial_joints_goal: true``), a
        joint left out holds where it is. Positions outside the limits are clamped.

        Args:
            trajectory: the trajectory, checked by the controller's rules.
            now: the current time.

        Raises:
            ValueError: the controller's reason for rejecting it (the arm's motion is unchanged).
        """
        rejection = jtc_rejection(trajectory, ARM_JOINTS)
        if rejection is not None:
            raise ValueError(rejection)
        names = tuple(trajectory.joint_names)
        given = [names.index(joint) if joint in names else None for joint in ARM_JOINTS]

        def ordered(values, held: np.ndarray) -> np.ndarray:
            return np.array([held[j] if i is None else values[i] for j, i in enumerate(given)], dtype=float)

        times = [now]
        knots = [self.positions.copy()]
        with_velocities = all(len(p.velocities) == len(names) for p in trajectory.points)
        velocities = [self.velocities.copy()]
        still = np.zeros(len(ARM_JOINTS))
        for point in trajectory.points:
            position = np.clip(ordered(point.positions, self.positions), self._low, self._high)
            velocity = ordered(point.velocities, still) if with_velocities else still
            if point.time_from_start <= 0.0:
                knots[0], velocities[0] = position, velocity
                continue
            times.append(now + point.time_from_start)
            knots.append(position)
            velocities.append(velocity)
        self._times, self._knots = times, knots
        self._knot_velocities = velocities if with_velocities else None
        self._hold = knots[-1]

    def setpoint(self, now: float) -> np.ndarray:
        """The commanded joint positions at time ``now``."""
        times = self._times
        if not times or now >= times[-1]:
            return self._hold
        if now <= times[0]:
            return self._knots[0]
        i = bisect.bisect_right(times, now) - 1
        t0, t1 = times[i], times[i + 1]
        h = t1 - t0
        u = (now - t0) / h
        p0, p1 = self._knots[i], self._knots[i + 1]
        if self._knot_velocities is None:
            return p0 + (p1 - p0) * u
        v0, v1 = self._knot_velocities[i], self._knot_velocities[i + 1]
        u2, u3 = u * u, u * u * u
        return ((2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * h * v0
                + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * h * v1)

    def step(self, dt: float, now: float) -> None:
        """Moves the joints towards the setpoint at ``now + dt`` within their velocity limits."""
        if self._at_rest(now + dt):
            return
        target = np.clip(self.setpoint(now + dt), self._low, self._high)
        limit = self._max_velocity * dt
        move = np.clip(target - self.positions, -limit, limit)
        self.positions = self.positions + move
        self.velocities = move / dt

    def gripper(self) -> GripperPose:
        """The gripper centre for the current joint positions."""
        if self._gripper_at is None or not np.array_equal(self._gripper_at[0], self.positions):
            links = self.positions if self._offsets is None else self.positions + self._offsets
            self._gripper_at = (self.positions.copy(), gripper_pose(links, self._config.mount))
        return self._gripper_at[1]

    def _at_rest(self, then: float) -> bool:
        # Past the trajectory's end, settled on the hold position, a step changes nothing:
        # most of a mission's physics steps find the arm so.
        return ((not self._times or then >= self._times[-1]) and not self.velocities.any()
                and np.array_equal(self.positions, np.clip(self._hold, self._low, self._high)))
