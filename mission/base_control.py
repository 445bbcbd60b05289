"""What a base controller sees on a tick and what it asks for.

A base controller (``ApproachController``, ``LineUpController``,
``VantageController``) is plain logic: ``step(observation) -> ControlStep``. Its
py_trees leaf reads the blackboard into a ``BaseObservation``, and shapes, sends
and reports the ``ControlStep`` (the way a Nav2 BT node hands the work to a
server). Nothing here knows the blackboard or the robot, so a controller is tested
tick by tick on plain values.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from bt_executor.mission.detections import FrameDetections
from bt_executor.mission.mission_config import MotionControlConfig
from bt_executor.mission.path_check import scan_points
from bt_executor.motion.loop_latency import LoopLatency
from bt_executor.perception.lidar_range import range_at_bearing
from bt_executor.robot.pose_history import OdometryHistory, Pose2D, forward_travel
from bt_executor.robot.types import LaserScan


class Outcome(enum.Enum):
    """Where a controller stands after a step (its leaf's status)."""

    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"


@dataclass(frozen=True)
class ControlStep:
    """What a controller asks for on one tick.

    Args:
        outcome: running, done, or failed (``message`` then says why).
        message: what it is doing, in words; ``None`` leaves the last one standing.
        velocity: the wanted (linear m/s, angular rad/s), which the leaf shapes
            within the base's limits before sending it.
        stop: send a zero command at once, without a ramp.
    """

    outcome: Outcome
    message: str | None = None
    velocity: tuple[float, float] | None = None
    stop: bool = False

    @classmethod
    def drive(cls, linear: float, angular: float, message: str | None = None) -> ControlStep:
        """Running, with a wanted velocity."""
        return cls(Outcome.RUNNING, message, velocity=(linear, angular))

    @classmethod
    def hold(cls, message: str | None = None) -> ControlStep:
        """Running, with the base stopped at once."""
        return cls(Outcome.RUNNING, message, stop=True)

    @classmethod
    def done(cls, message: str, stop: bool = False) -> ControlStep:
        """Succeeded (stopping the base at once when ``stop``)."""
        return cls(Outcome.SUCCEEDED, message, stop=stop)

    @classmethod
    def failed(cls, reason: str) -> ControlStep:
        """Failed, for ``reason``."""
        return cls(Outcome.FAILED, reason)


@dataclass(frozen=True)
class BaseObservation:
    """What a base controller knows on a tick.

    Args:
        now: the tree's clock, seconds.
        pose: the newest odometry pose.
        history: the recent odometry, to correct a scan for the travel since it.
        scan: the newest lidar scan, or ``None`` before any.
        last_linear: the forward speed last commanded (after shaping), m/s.
        at_rest: whether the newest odometry shows the base still.
        scan_front_angle: the scan-frame angle of the robot's front.
        detections: the newest frame's detections, for controllers that read them.
        backup_limit: whether the base reports its backup limit, for those that read hazards.
        floor_points: what is in the way below the lidar (``FloorObstacles``), robot frame, Nx2.
    """

    now: float
    pose: Pose2D
    history: OdometryHistory
    scan: LaserScan | None
    last_linear: float
    at_rest: bool
    scan_front_angle: float
    detections: FrameDetections | None = None
    backup_limit: bool = False
    floor_points: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))

    def obstacle_points(self, spike_gap: float) -> np.ndarray:
        """The scan's points without lone spikes (``scan_points``) and the remembered
        floor obstacles, robot frame, Nx2; only the latter without a scan."""
        if self.scan is None:
            return self.floor_points
        return np.vstack((scan_points(self.scan, self.scan_front_angle, spike_gap), self.floor_points))

    def range_towards(self, bearing_rad: float, window_rad: float) -> float:
        """The lidar range at a robot-frame bearing, corrected for the distance driven
        since the scan was taken; ``math.inf`` without a scan or a reading."""
        if self.scan is None:
            return math.inf
        measured = range_at_bearing(self.scan, bearing_rad, window_rad, self.scan_front_angle)
        if not math.isfinite(measured):
            return measured
        then = self.history.pose_at(self.scan.stamp)
        if then is None:
            return measured
        return measured - forward_travel(then, self.pose) * math.cos(bearing_rad)


def turn_rate(error: float, top_speed: float, control: MotionControlConfig, latency: LoopLatency) -> float:
    """The signed turn rate that closes ``error`` radians: proportional to it, at
    least the minimum turn speed and at most ``top_speed``; a slow loop lowers the
    gain and the minimum (``LoopLatency``)."""
    return _proportional(error, top_speed, control.heading_gain, control.min_turn_speed, control.turn_tolerance,
                         latency)


def drive_speed(remaining: float, top_speed: float, control: MotionControlConfig, latency: LoopLatency) -> float:
    """The signed speed that closes ``remaining`` metres: proportional to it, at
    least the minimum drive speed and at most ``top_speed``; a slow loop lowers the
    gain and the minimum (``LoopLatency``)."""
    return _proportional(remaining, top_speed, control.distance_gain, control.min_drive_speed,
                         control.drive_tolerance, latency)


def _proportional(error: float, top_speed: float, gain: float, least: float, tolerance: float,
                  latency: LoopLatency) -> float:
    least = latency.creep_speed(least, tolerance)
    return math.copysign(max(least, min(top_speed, latency.gain(gain) * abs(error))), error)
