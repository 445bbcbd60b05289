"""Jerk-limited arm motions (joint1..joint4) planned with ruckig and sampled into
``JointTrajectory`` records for ``arm_controller/joint_trajectory``.

A motion is planned offline from the arm's current kinematic state to a target at
rest. When a motion is interrupted (a new goal, a recovery), ``replan_arm_motion``
starts the next one from the interrupted motion's state at that moment, so position,
velocity and acceleration stay continuous across the splice.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import ruckig

from bt_executor.motion.arm_config import ArmConfig
from bt_executor.motion.jerk_limited_profile import MotionPlanningError, plan_profile
from bt_executor.robot.types import JointStates, JointTrajectory, TrajectoryPoint


@dataclass(frozen=True)
class JointKinematicState:
    """Positions, velocities and accelerations of a set of joints (one value per joint).

    Velocities and accelerations left out are zeros.
    """

    positions: tuple[float, ...]
    velocities: tuple[float, ...] | None = None
    accelerations: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        positions = tuple(float(v) for v in self.positions)
        object.__setattr__(self, "positions", positions)
        for name in ("velocities", "accelerations"):
            values = getattr(self, name)
            values = (0.0,) * len(positions) if values is None else tuple(float(v) for v in values)
            if len(values) != len(positions):
                raise ValueError(f"JointKinematicState: {len(positions)} positions but {len(values)} {name}")
            object.__setattr__(self, name, values)

    @classmethod
    def at_rest(cls, positions: Sequence[float]) -> JointKinematicState:
        """Returns the state standing still at ``positions``."""
        return cls(tuple(positions))

    @classmethod
    def from_joint_states(cls, joint_states: JointStates, joints: Sequence[str]) -> JointKinematicState:
        """Returns the measured state of ``joints``: reported positions and velocities
        (zero where none is reported), zero accelerations.

        Raises:
            ValueError: a joint is missing from the joint states.
        """
        missing = [joint for joint in joints if joint not in joint_states.positions]
        if missing:
            raise ValueError(f"joint_states: no position for {', '.join(missing)}")
        return cls(
            tuple(joint_states.positions[joint] for joint in joints),
            tuple(joint_states.velocities.get(joint, 0.0) for joint in joints),
        )


@dataclass(frozen=True)
class ArmMotion:
    """A planned arm motion: ruckig's time-optimal profile from ``start`` to ``target_positions``.

    Build one with ``plan_arm_motion`` or ``replan_arm_motion``.
    """

    config: ArmConfig
    start: JointKinematicState
    target_positions: tuple[float, ...]
    profile: ruckig.Trajectory = field(repr=False, compare=False)

    @property
    def duration(self) -> float:
        """Seconds from the start state until the arm rests at the target."""
        return self.profile.duration

    def state_at(self, t: float) -> JointKinematicState:
        """Returns the planned state ``t`` seconds after the start, ``t`` clamped to [0, duration]."""
        if t >= self.duration:
            # At and after the end the arm rests exactly at the target, free of round-off.
            return JointKinematicState.at_rest(self.target_positions)
        positions, velocities, accelerations = self.profile.at_time(max(0.0, t))
        return JointKinematicState(tuple(positions), tuple(velocities), tuple(accelerations))

    def to_joint_trajectory(self, sample_period: float | None = None) -> JointTrajectory:
        """Samples the motion into trajectory points, times relative to "now" (stamp 0).

        Points fall at every ``sample_period`` after the start (the start itself is the
        arm's current state, so it is not sent), and the last point lies exactly at
        ``duration`` with the target, zero velocity and zero acceleration. A motion of
        zero duration (already resting at the target) becomes one point holding the
        target one sample period from now.

        Args:
            sample_period: seconds between points; ``None`` for the configured one.

        Returns:
            The trajectory over ``config.joints``.

        Raises:
            ValueError: ``sample_period`` is not a positive number.
        """
        period = self.config.sample_period if sample_period is None else float(sample_period)
        if not period > 0.0:
            raise ValueError(f"sample_period must be positive, got {sample_period}")
        duration = self.duration
        times = []
        step = 1
        # A sample closer to the end than a microsecond would duplicate the final point.
        while step * period < duration - 1e-6:
            times.append(step * period)
            step += 1
        points = [self._point(t) for t in times]
        points.append(self._point(duration if duration > 0.0 else period))
        return JointTrajectory(joint_names=self.config.joints, points=tuple(points))

    def _point(self, t: float) -> TrajectoryPoint:
        state = self.state_at(t)
        return TrajectoryPoint(
            time_from_start=t,
            positions=state.positions,
            velocities=state.velocities,
            accelerations=state.accelerations,
        )


def plan_arm_motion(config: ArmConfig, start: JointKinematicState, target_positions: Sequence[float]) -> ArmMotion:
    """Plans the time-optimal jerk-limited motion from ``start`` to rest at ``target_positions``.

    Args:
        config: the arm's joints and limits.
        start: the arm's current state (``JointKinematicState.at_rest`` when still).
        target_positions: one position per joint, in ``config.joints`` order (e.g. ``config.pose("grasp")``).

    Returns:
        The planned motion.

    Raises:
        MotionPlanningError (a ValueError): naming the joint whose start or target is outside
            its limits, or which would overshoot a limit while braking from ``start``.
    """
    target = tuple(float(v) for v in target_positions)
    trajectory = plan_profile(
        config, start.positions, start.velocities, start.accelerations, target
    )
    return ArmMotion(config=config, start=start, target_positions=target, profile=trajectory)


def replan_arm_motion(
    config: ArmConfig, interrupted: ArmMotion, elapsed: float, target_positions: Sequence[float]
) -> ArmMotion:
    """Plans a new motion from where an interrupted one is ``elapsed`` seconds after its start.

    Args:
        config: the arm's joints and limits.
        interrupted: the motion being executed.
        elapsed: seconds since ``interrupted`` started (clamped to its duration).
        target_positions: the new target, one position per joint.

    Returns:
        A motion whose start state equals ``interrupted.state_at(elapsed)``.

    Raises:
        MotionPlanningError: as ``plan_arm_motion``.
    """
    return plan_arm_motion(config, interrupted.state_at(elapsed), target_positions)


__all__ = [
    "ArmMotion",
    "JointKinematicState",
    "MotionPlanningError",
    "plan_arm_motion",
    "replan_arm_motion",
]
