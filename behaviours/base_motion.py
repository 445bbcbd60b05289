"""The base of behaviours that drive the base: shaped commands every tick, a stop on exit.

The Create 3 stops by itself without fresh commands, so a moving behaviour sends one
on every tick, shaped within the base's speed and acceleration limits, and records
it on the blackboard (the safety guard judges the direction of travel from it).
``terminate`` sends a zero command whatever the reason the behaviour ends.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.mission_behaviour import MissionBehaviour
from bt_executor.mission.base_control import BaseObservation, ControlStep, Outcome, drive_speed, turn_rate
from bt_executor.mission.floor_obstacles import FloorObstacles
from bt_executor.mission.hazards import recent_hazard
from bt_executor.mission.parameters import Parameters
from bt_executor.motion.base_velocity import BaseVelocityShaper
from bt_executor.motion.loop_latency import LoopLatency
from bt_executor.perception.lidar_range import range_at_bearing
from bt_executor.robot.pose_history import OdometryHistory, Pose2D, pose_of
from bt_executor.robot.types import LaserScan


@dataclass(frozen=True)
class BaseCommand:
    """The last velocity command sent to the base and when.

    Args:
        linear: m/s, forward positive.
        angular: rad/s, counter-clockwise positive.
        stamp: the tree's clock when it was sent.
        close_approach: sent by a deliberate approach to a tube or a board, which
            stops at its own short range (the obstacle guard leaves it alone).
    """

    linear: float
    angular: float
    stamp: float
    close_approach: bool = False


class BaseMotionBehaviour(MissionBehaviour):
    """A behaviour that moves the base.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        reads: further blackboard keys to read (odometry and the scan always are).
        writes: further blackboard keys to write.
        close_approach: mark commands as a deliberate approach (see ``BaseCommand``).
    """

    def __init__(self, name: str, parameters: Parameters, reads: tuple[str, ...] = (),
                 writes: tuple[str, ...] = (), close_approach: bool = False) -> None:
        super().__init__(name=name, reads=(keys.ODOMETRY_HISTORY, keys.SCAN, keys.FLOOR_OBSTACLES, *reads),
                         writes=(keys.BASE_COMMAND, *writes), needs_robot=True)
        self.parameters = parameters
        self.close_approach = close_approach
        self.shaper = BaseVelocityShaper(parameters.base)
        control = parameters.mission.motion_control
        self.latency = LoopLatency(memory_s=control.latency_memory_s, max_gain_latency=control.max_gain_latency)
        self._last_sent: float | None = None

    def initialise(self) -> None:
        """Ramps from the measured velocity, so a new behaviour does not jerk the base."""
        odometry = self.odometry_history().latest() if self.odometry_history() else None
        if odometry is not None:
            self.shaper.reset(odometry.linear, odometry.angular)
        else:
            self.shaper.reset()
        self._last_sent = None

    def terminate(self, new_status: py_trees.common.Status) -> None:
        """Stops the base, whether the behaviour finished, failed or was interrupted."""
        if self.robot is not None:
            self.stop_base()

    def drive(self, linear: float, angular: float) -> tuple[float, float]:
        """Sends the shaped command for a wanted velocity and records it.

        Returns:
            The (linear, angular) command actually sent.
        """
        now = self.now()
        dt = self.parameters.mission.tick_period if self._last_sent is None else now - self._last_sent
        if dt <= 0.0:
            dt = self.parameters.mission.tick_period
        self._observe_latency(now, dt)
        command = self.shaper.shape(linear, angular, dt)
        self._send(command, now)
        return command

    def stop_base(self) -> None:
        """Sends a zero command at once (no ramp) and records it."""
        self._send(self.shaper.stop_command(), self.now())

    def _send(self, command: tuple[float, float], now: float) -> None:
        self.robot.send_velocity(command[0], command[1])
        self._last_sent = now
        self.write(keys.BASE_COMMAND, BaseCommand(command[0], command[1], now, self.close_approach))

    def _observe_latency(self, now: float, command_gap: float) -> None:
        odometry = self.odometry_history().latest() if self.odometry_history() else None
        if odometry is not None:
            self.latency.observe(now, now - odometry.stamp, command_gap)

    def turn_rate(self, error: float, top_speed: float) -> float:
        """The signed turn rate that closes ``error`` radians (``base_control.turn_rate``)."""
        return turn_rate(error, top_speed, self.parameters.mission.motion_control, self.latency)

    def drive_speed(self, remaining: float, top_speed: float) -> float:
        """The signed speed that closes ``remaining`` metres (``base_control.drive_speed``)."""
        return drive_speed(remaining, top_speed, self.parameters.mission.motion_control, self.latency)

    def observe(self, detections: bool = False, hazards: bool = False) -> BaseObservation | None:
        """What a base controller needs this tick, or ``None`` before any odometry.

        Args:
            detections: include the newest frame's (the behaviour must read ``keys.DETECTIONS``).
            hazards: include the backup limit (the behaviour must read ``keys.HAZARDS``).
        """
        history, pose = self.odometry_history(), self.pose_now()
        if pose is None:
            return None
        return BaseObservation(
            now=self.now(), pose=pose, history=history, scan=self.read(keys.SCAN),
            last_linear=self.shaper.last_command[0], at_rest=self.at_rest(),
            scan_front_angle=self.parameters.geometry.scan_front_angle,
            detections=self.read(keys.DETECTIONS) if detections else None,
            backup_limit=self.backup_limit_reported() if hazards else False,
            floor_points=self._floor_points(pose))

    def _floor_points(self, pose: Pose2D) -> np.ndarray:
        obstacles: FloorObstacles | None = self.read(keys.FLOOR_OBSTACLES)
        return np.empty((0, 2)) if obstacles is None else obstacles.points(pose, self.now())

    def act(self, step: ControlStep) -> py_trees.common.Status:
        """Sends what a controller asked for and returns the leaf's status."""
        if step.outcome is Outcome.FAILED:
            return self.fail(step.message)
        if step.stop:
            self.stop_base()
        if step.velocity is not None:
            self.drive(*step.velocity)
        if step.message is not None:
            self.feedback_message = step.message
        return (py_trees.common.Status.SUCCESS if step.outcome is Outcome.SUCCEEDED
                else py_trees.common.Status.RUNNING)

    def odometry_history(self) -> OdometryHistory | None:
        """The odometry history the data gathering keeps, or ``None`` before any odometry."""
        return self.read(keys.ODOMETRY_HISTORY)

    def pose_now(self) -> Pose2D | None:
        """The newest odometry pose, or ``None`` before any odometry."""
        history = self.odometry_history()
        latest = history.latest() if history is not None else None
        return None if latest is None else pose_of(latest)

    def at_rest(self) -> bool:
        """Whether the newest odometry shows the base still: slower than the speeds
        that count as travel (``mission.safety``); ``False`` before any odometry."""
        history = self.odometry_history()
        latest = history.latest() if history is not None else None
        safety = self.parameters.mission.safety
        return (latest is not None and abs(latest.linear) <= safety.moving_speed
                and abs(latest.angular) <= safety.turning_speed)

    def backup_limit_reported(self) -> bool:
        """Whether the base reports its backup limit (the Create 3 reverses no further
        until it has driven forward); the behaviour must read ``keys.HAZARDS``."""
        return recent_hazard(self.read(keys.HAZARDS), ("backup_limit",), self.now(),
                             self.parameters.mission.safety.hazard_age_s) is not None

    def range_towards(self, bearing_rad: float, window_rad: float) -> float:
        """The lidar range at a robot-frame bearing, corrected for the distance driven
        since the scan was taken; ``math.inf`` without a scan, a reading or odometry."""
        seen = self.observe()
        if seen is None:
            scan: LaserScan | None = self.read(keys.SCAN)
            return math.inf if scan is None else range_at_bearing(
                scan, bearing_rad, window_rad, self.parameters.geometry.scan_front_angle)
        return seen.range_towards(bearing_rad, window_rad)
