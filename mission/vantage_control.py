"""Move to a new vantage point: turn to the most open direction and drive a little,
so a search can look again from somewhere else.

"Open" is judged over the robot's width, not along a line: a tube 25 degrees off
the chosen heading and 0.34 m away is outside any narrow cone, yet the body drives
into it (nominal seed 6)."""
from __future__ import annotations

import math

import numpy as np

from bt_executor.mission.base_control import BaseObservation, ControlStep, drive_speed, turn_rate
from bt_executor.mission.parameters import Parameters
from bt_executor.mission.path_check import corridor_obstacle
from bt_executor.motion.loop_latency import LoopLatency
from bt_executor.robot.pose_history import Pose2D, forward_travel, wrap_angle


class VantageController:
    """Turns towards the most open direction not leading back to an earlier vantage
    point, then drives up to the vantage distance along it.

    The vantage points it has moved from are kept across moves (``reset`` keeps
    them). Fails when no direction has room for even a short move, or the move
    takes too long.

    Args:
        parameters: the mission's parameters.
        latency: the loop latency the leaf measures as it sends commands.
    """

    def __init__(self, *, parameters: Parameters, latency: LoopLatency) -> None:
        self.parameters = parameters
        self.search = parameters.mission.search
        self.latency = latency
        self.visited: list[tuple[float, float]] = []
        # How far along a direction the lidar must show the robot's width free.
        self.reach = self.search.vantage_distance + self.search.vantage_clearance
        self.reset(0.0)

    def reset(self, now: float) -> None:
        """Starts a new move at ``now``."""
        self._heading: float | None = None
        self._distance = 0.0
        self._start: Pose2D | None = None
        self._started = now

    def step(self, seen: BaseObservation) -> ControlStep:
        """One tick of the move."""
        pose, control = seen.pose, self.parameters.mission.motion_control
        if self._heading is None:
            choice = self._choose_direction(seen)
            if choice is None:
                return ControlStep.failed(self._no_choice())
            bearing, self._distance = choice
            self._heading = wrap_angle(pose.yaw + bearing)
            self.visited.append((pose.x, pose.y))
        if seen.now - self._started > self.parameters.mission.timeouts.vantage_s:
            return ControlStep.failed("did not reach the vantage point in time")
        if self._start is None:
            error = wrap_angle(self._heading - pose.yaw)
            if abs(error) > self.search.vantage_turn_tolerance:
                return ControlStep.drive(0.0, turn_rate(error, self.search.turn_speed, control, self.latency),
                                         f"turning to the open direction, {error:.2f} rad to go")
            self._start = pose
        travelled = forward_travel(self._start, pose)
        remaining = self._distance - travelled
        ahead = min(seen.range_towards(0.0, self.search.vantage_window), self._free_along(0.0, seen))
        if remaining <= control.drive_tolerance or ahead < self.search.vantage_clearance:
            return ControlStep.done(f"new vantage point {travelled:.2f} m on", stop=True)
        heading_error = wrap_angle(self._heading - pose.yaw)
        return ControlStep.drive(drive_speed(remaining, self.search.vantage_speed, control, self.latency),
                                 control.heading_gain * heading_error,
                                 f"driving to the vantage point, {remaining:.2f} m to go")

    def _choose_direction(self, seen: BaseObservation) -> tuple[float, float] | None:
        search, pose = self.search, seen.pose
        best: tuple[float, float, float] | None = None
        for index in range(search.vantage_candidates):
            bearing = wrap_angle(2.0 * math.pi * index / search.vantage_candidates)
            free = min(seen.range_towards(bearing, search.vantage_window), self._free_along(bearing, seen))
            distance = min(search.vantage_distance, free - search.vantage_clearance)
            if distance < search.vantage_min_move:
                continue
            heading = pose.yaw + bearing
            end = (pose.x + distance * math.cos(heading), pose.y + distance * math.sin(heading))
            # Beyond the open range all directions are alike, so unvisited space wins.
            score = min(free, search.vantage_open_range)
            if any(math.hypot(end[0] - x, end[1] - y) < search.vantage_visited_radius for x, y in self.visited):
                score -= search.vantage_open_range
            if best is None or score > best[0]:
                best = (score, bearing, distance)
        return None if best is None else (best[1], best[2])

    def _no_choice(self) -> str:
        return "no open direction to move to"

    def _free_along(self, bearing: float, seen: BaseObservation) -> float:
        """How far the lidar shows the robot's width free along a robot-frame bearing
        (``math.inf`` without a scan)."""
        if seen.scan is None:
            return math.inf
        avoidance = self.parameters.mission.avoidance
        points = seen.obstacle_points(avoidance.spike_gap)
        c, s = math.cos(bearing), math.sin(bearing)
        along = np.column_stack((points[:, 0] * c + points[:, 1] * s, points[:, 1] * c - points[:, 0] * s))
        obstacle = corridor_obstacle(along, self.reach, avoidance)
        return math.inf if obstacle is None else obstacle.ahead
