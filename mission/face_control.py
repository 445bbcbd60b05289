"""Turn to face where a landmark was last seen while the arm holds a tube low.

Just after a grasp the tube is held low in front of the robot until the grasp is
sure (``HoldGrasp``). Turning meanwhile towards the tag the tube goes to saves the
search that turn after the lift; but the low gripper and tube sweep an arc as wide
as the arm's reach, so the turn goes on only while nothing is within that reach
across the angle still to turn.
"""
from __future__ import annotations

import math

import numpy as np

from bt_executor.mission.base_control import BaseObservation, ControlStep, turn_rate
from bt_executor.mission.parameters import Parameters
from bt_executor.motion.loop_latency import LoopLatency
from bt_executor.robot.pose_history import wrap_angle


def sweep_blocked(points: np.ndarray, turn: float, reach: float, margin: float) -> bool:
    """Whether a point (robot frame, Nx2) lies within ``reach`` of the centre in the
    sector a turn by ``turn`` radians sweeps from straight ahead, widened by
    ``margin`` either side."""
    if len(points) == 0:
        return False
    near = points[np.hypot(points[:, 0], points[:, 1]) < reach]
    # Angles measured from the sector's trailing edge, in the direction of the turn.
    side = 1.0 if turn >= 0.0 else -1.0
    from_edge = np.mod(side * np.arctan2(near[:, 1], near[:, 0]) + margin, 2.0 * math.pi)
    return bool(np.any(from_edge <= abs(turn) + 2.0 * margin))


class FaceController:
    """Turns in place to face a heading in the odometry frame, while the low arm's
    sweep is clear; done when facing it, or at once (stopped) when the sweep is not
    clear or there is nothing to face.

    Args:
        parameters: the mission's parameters (``face_while_holding``, the search's
            turn speed, the motion control's tolerance, the lidar's spike gap).
        latency: the leaf's loop latency, which caps the turn's gain.
    """

    def __init__(self, parameters: Parameters, latency: LoopLatency) -> None:
        self.parameters = parameters
        self.latency = latency
        self.heading: float | None = None

    def reset(self, heading: float | None) -> None:
        """Starts facing ``heading`` (odometry frame), or nothing when ``None``."""
        self.heading = heading

    def step(self, seen: BaseObservation) -> ControlStep:
        """One tick of the turn."""
        if self.heading is None:
            return ControlStep.done("nothing remembered to face")
        mission = self.parameters.mission
        remaining = wrap_angle(self.heading - seen.pose.yaw)
        if abs(remaining) <= mission.motion_control.turn_tolerance:
            return ControlStep.done("facing where the target was seen", stop=True)
        face = mission.face_while_holding
        if sweep_blocked(self._beside_the_held_tube(seen), remaining, face.sweep_reach, face.sweep_margin):
            return ControlStep.done(f"not turning with the arm low: something within {face.sweep_reach:.2f} m "
                                    f"across the {abs(remaining):.2f} rad to turn", stop=True)
        rate = turn_rate(remaining, mission.search.turn_speed, mission.motion_control, self.latency)
        return ControlStep.drive(0.0, rate, f"turning to face where the target was seen, {remaining:+.2f} rad to go")

    def _beside_the_held_tube(self, seen: BaseObservation) -> np.ndarray:
        face = self.parameters.mission.face_while_holding
        points = seen.obstacle_points(self.parameters.mission.avoidance.spike_gap)
        # The lidar sees the near side of the held tube only: a point beyond its axis is
        # something standing behind it (nominal seed 2528: blue 4 cm behind the green
        # tube just grasped, which the gripper then knocked over in the turn).
        held = ((np.hypot(points[:, 0] - face.held_tube_ahead, points[:, 1]) < face.held_tube_radius)
                & (points[:, 0] <= face.held_tube_ahead))
        return points[~held]
