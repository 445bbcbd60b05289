"""What the lidar shows in the robot's path: obstacles in a corridor ahead, and the
bearing that steers past them."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bt_executor.mission.mission_config import AvoidanceConfig
from bt_executor.robot.types import LaserScan



@dataclass(frozen=True)
class CorridorObstacle:
    """Lidar points in the corridor ahead: the nearest one's distance ahead, and the
    lateral extent of all of them (robot frame, y positive to the left)."""

    ahead: float
    left: float
    right: float


@dataclass(frozen=True)
class Surface:
    """A straight surface (a board's face, the wall it hangs on) in the robot frame: a
    point on it and its unit normal."""

    point: tuple[float, float]
    normal: tuple[float, float]


def corridor_obstacle(points: np.ndarray, ahead_max: float, avoidance: AvoidanceConfig,
                      half_width: float | None = None, surface: Surface | None = None) -> CorridorObstacle | None:
    """Returns the lidar points straight ahead nearer than ``ahead_max`` and within the
    corridor's half width (``avoidance.corridor_half_width`` unless given) of the
    robot's centre line, or ``None`` when the corridor is clear. Readings from the
    robot itself are left out, and so are the points within ``avoidance.surface_band``
    of ``surface`` (the target's own board and wall, which an oblique approach would
    otherwise take for something in the way).

    Args:
        points: the scan's points without lone spikes, from ``scan_points``.
        ahead_max: how far ahead the corridor reaches.
        avoidance: the corridor's parameters.
        half_width: the corridor's half width, if not the configured one.
        surface: the target's own surface, if any.
    """
    half_width = avoidance.corridor_half_width if half_width is None else half_width
    x, y = points[:, 0], points[:, 1]
    inside = (x > avoidance.min_reading_ahead) & (x < ahead_max) & (np.abs(y) < half_width)
    if surface is not None:
        offset = (x - surface.point[0]) * surface.normal[0] + (y - surface.point[1]) * surface.normal[1]
        inside &= np.abs(offset) > avoidance.surface_band
    if not np.any(inside):
        return None
    return CorridorObstacle(float(x[inside].min()), float(y[inside].max()), float(y[inside].min()))


@dataclass(frozen=True)
class Room:
    """How far the robot can drive straight ahead (``room_ahead``), and the forward and
    lateral offsets of the point that limits it (0 when nothing does)."""

    ahead: float
    lateral: float = 0.0
    forward: float = 0.0


def room_ahead(points: np.ndarray, radius: float, own_range: float) -> Room:
    """Returns how far the robot can drive straight ahead before a circle of ``radius``
    about its centre (the body and a margin) touches one of ``points`` (robot frame,
    Nx2), negative when one is inside it already, ``math.inf`` when nothing is in the
    way; with the point that limits it. Points nearer the centre than ``own_range`` are
    the robot's own readings; a point beside the front of the body counts (driving on,
    the body would clip it)."""
    x, y = points[:, 0], points[:, 1]
    ahead = (x > 0.0) & (np.abs(y) < radius) & (np.hypot(x, y) >= own_range)
    if not np.any(ahead):
        return Room(math.inf)
    travel = x[ahead] - np.sqrt(radius * radius - y[ahead] ** 2)
    nearest = int(np.argmin(travel))
    return Room(float(travel[nearest]), float(y[ahead][nearest]), float(x[ahead][nearest]))


def scan_points(scan: LaserScan, front_angle_rad: float, spike_gap: float) -> np.ndarray:
    """Returns the valid readings that have a neighbouring beam within ``spike_gap`` of
    their range (lone spikes dropped: real things return several neighbouring beams)
    as robot-frame points, an Nx2 array."""
    ranges = np.asarray(scan.ranges, dtype=np.float64)
    bearings = scan.angle_min + scan.angle_increment * np.arange(ranges.size) - front_angle_rad
    with np.errstate(invalid="ignore"):
        valid = np.isfinite(ranges) & (ranges >= scan.range_min) & (ranges <= scan.range_max)
        filled = np.where(valid, ranges, np.inf)
        near_previous = np.abs(filled - np.roll(filled, 1)) <= spike_gap
        near_next = np.abs(filled - np.roll(filled, -1)) <= spike_gap
    keep = valid & (near_previous | near_next)
    return np.column_stack((ranges[keep] * np.cos(bearings[keep]), ranges[keep] * np.sin(bearings[keep])))


def surface_normal(points: np.ndarray, spot: tuple[float, float], radius: float,
                   min_points: int) -> tuple[float, float] | None:
    """Fits a line to the points within ``radius`` of ``spot`` and returns its unit normal
    pointing towards the robot (the origin), or ``None`` with too few points."""
    near = points[np.hypot(points[:, 0] - spot[0], points[:, 1] - spot[1]) <= radius]
    if len(near) < min_points:
        return None
    centred = near - near.mean(axis=0)
    _values, vectors = np.linalg.eigh(centred.T @ centred)
    direction = vectors[:, -1]
    normal = np.array([-direction[1], direction[0]])
    if float(np.dot(normal, -near.mean(axis=0))) < 0.0:
        normal = -normal
    return float(normal[0]), float(normal[1])


def passing_bearing(obstacle: CorridorObstacle, side: float, clearance: float) -> float:
    """Returns the bearing that passes ``obstacle`` on ``side`` (+1 left, -1 right)
    with ``clearance``."""
    edge = obstacle.left + clearance if side > 0 else obstacle.right - clearance
    return math.atan2(edge, obstacle.ahead)


def pass_side(obstacle: CorridorObstacle, target_bearing: float, clearance: float) -> float:
    """Returns +1 to pass ``obstacle`` on its left, -1 on its right: the side whose
    passing bearing is nearer the target's."""
    left = passing_bearing(obstacle, 1.0, clearance)
    right = passing_bearing(obstacle, -1.0, clearance)
    return 1.0 if abs(left - target_bearing) <= abs(right - target_bearing) else -1.0


def detour_bearing(obstacle: CorridorObstacle, side: float, target_bearing: float, clearance: float,
                   max_detour: float) -> float:
    """Returns the bearing that passes ``obstacle`` on ``side`` (+1 left, -1 right) with
    ``clearance``, at most ``max_detour`` off the target's bearing."""
    bearing = passing_bearing(obstacle, side, clearance)
    return min(max(bearing, target_bearing - max_detour), target_bearing + max_detour)
