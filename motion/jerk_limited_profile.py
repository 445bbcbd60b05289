"""One offline ruckig calculation: a time-optimal, jerk-limited, synchronised motion
from a kinematic state to a target at rest, checked against the joint limits.

ruckig's community edition does not enforce position limits, so the start, the target
and the planned position extrema are checked here, and any failure names the joint.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import ruckig

# How far (rad, or m for the gripper) a start, target or planned position may lie past
# a bound: well above ruckig's round-off, far below anything a joint can resolve, so a
# joint resting on a limit with a hint of outward velocity can still be planned from.
POSITION_TOLERANCE = 1e-6


class MotionPlanningError(ValueError):
    """No motion within the limits exists for this request; the message names the joint."""


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits for a ruckig calculation, ordered as ``joints``."""

    joints: tuple[str, ...]
    position_min: tuple[float, ...]
    position_max: tuple[float, ...]
    max_velocity: tuple[float, ...]
    max_acceleration: tuple[float, ...]
    max_jerk: tuple[float, ...]


def plan_profile(
    limits: JointLimits,
    positions: Sequence[float],
    velocities: Sequence[float],
    accelerations: Sequence[float],
    target_positions: Sequence[float],
) -> ruckig.Trajectory:
    """Plans the motion from a state to ``target_positions`` with zero velocity and acceleration.

    Args:
        limits: the joints and their limits.
        positions, velocities, accelerations: the start state, one value per joint.
        target_positions: where to stop, one value per joint.

    Returns:
        ruckig's trajectory; its ``duration`` is the motion's duration in seconds.

    Raises:
        MotionPlanningError: a value is not finite, the start or target is outside the
            position limits, or the motion would overshoot a limit (naming the joint).
    """
    dofs = len(limits.joints)
    for label, values in (
        ("start position", positions),
        ("start velocity", velocities),
        ("start acceleration", accelerations),
        ("target", target_positions),
    ):
        if len(values) != dofs:
            raise MotionPlanningError(f"{label}: expected {dofs} values for {', '.join(limits.joints)}, got {len(values)}")
        for joint, value in zip(limits.joints, values):
            if not math.isfinite(value):
                raise MotionPlanningError(f"{joint}: {label} {value} is not a finite number")
    _check_within_limits(limits, positions, "start position")
    _check_within_limits(limits, target_positions, "target")

    parameters = ruckig.InputParameter(dofs)
    parameters.current_position = [float(v) for v in positions]
    parameters.current_velocity = [float(v) for v in velocities]
    parameters.current_acceleration = [float(v) for v in accelerations]
    parameters.target_position = [float(v) for v in target_positions]
    parameters.target_velocity = [0.0] * dofs
    parameters.target_acceleration = [0.0] * dofs
    parameters.max_velocity = list(limits.max_velocity)
    parameters.max_acceleration = list(limits.max_acceleration)
    parameters.max_jerk = list(limits.max_jerk)
    trajectory = ruckig.Trajectory(dofs)
    try:
        result = ruckig.Ruckig(dofs).calculate(parameters, trajectory)
    except ruckig.RuckigError as error:
        raise MotionPlanningError(f"ruckig rejected the motion for {', '.join(limits.joints)}: {str(error).strip()}") from None
    if result not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise MotionPlanningError(f"ruckig could not plan the motion for {', '.join(limits.joints)}: {result.name}")
    _check_extrema(limits, trajectory, positions, velocities)
    return trajectory


def _check_within_limits(limits: JointLimits, values: Sequence[float], label: str) -> None:
    for joint, value, low, high in zip(limits.joints, values, limits.position_min, limits.position_max):
        if not low - POSITION_TOLERANCE <= value <= high + POSITION_TOLERANCE:
            raise MotionPlanningError(f"{joint}: {label} {value} is outside its limits [{low}, {high}]")


def _check_extrema(
    limits: JointLimits, trajectory: ruckig.Trajectory, positions: Sequence[float], velocities: Sequence[float]
) -> None:
    for index, profile in enumerate(trajectory.profiles[0]):
        lowest, highest = _position_range(profile)
        low, high = limits.position_min[index], limits.position_max[index]
        if lowest < low - POSITION_TOLERANCE or highest > high + POSITION_TOLERANCE:
            reached = lowest if lowest < low - POSITION_TOLERANCE else highest
            raise MotionPlanningError(
                f"{limits.joints[index]}: starting at {positions[index]} moving at {velocities[index]}, "
                f"the motion would reach {reached}, outside its limits [{low}, {high}]"
            )


def _position_range(profile: ruckig.Profile) -> tuple[float, float]:
    """Returns the lowest and highest position of one joint's profile.

    ruckig 0.19's own ``position_extrema`` misses a turning point inside a segment of
    constant acceleration (zero jerk), as when braking from a velocity away from the
    target, so the extrema are found here from the segments' cubic polynomials.
    """
    segments = []
    for phase in (profile.brake, profile.accel):
        segments += [(phase.t[k], phase.p[k], phase.v[k], phase.a[k], phase.j[k]) for k in range(len(phase.t))]
    segments += [(profile.t[k], profile.p[k], profile.v[k], profile.a[k], profile.j[k]) for k in range(len(profile.t))]
    reached = [profile.pf]
    for duration, p, v, a, j in segments:
        if duration <= 0.0:
            continue
        candidates = [0.0, duration]
        if abs(j) > 1e-12:
            discriminant = a * a - 2.0 * j * v
            if discriminant >= 0.0:
                root = math.sqrt(discriminant)
                candidates += [(-a - root) / j, (-a + root) / j]
        elif abs(a) > 1e-12:
            candidates.append(-v / a)
        reached += [
            p + v * tau + a * tau**2 / 2.0 + j * tau**3 / 6.0 for tau in candidates if 0.0 <= tau <= duration
        ]
    return min(reached), max(reached)
