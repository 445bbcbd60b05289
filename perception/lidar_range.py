"""The range at a bearing from a 2-D lidar scan.

Bearings are in the robot frame (0 straight ahead, positive to the left). The
TurtleBot 4's RPLIDAR is mounted turned by +pi/2, so the robot's front is at
-pi/2 in the scan frame; the caller passes it from the robot's geometry
(``RobotGeometry.scan_front_angle``). Beam angles are computed
from ``angle_min`` and ``angle_increment``, never from an assumed beam count.
"""
from __future__ import annotations

import math

import numpy as np

from bt_executor.robot.types import LaserScan


def range_at_bearing(
    scan: LaserScan,
    bearing_rad: float,
    window_rad: float,
    front_angle_rad: float,
) -> float:
    """Returns the near range of the valid readings around a bearing.

    A reading is valid when finite, above zero and within
    ``[range_min, range_max]``. Of the valid readings within ``window_rad`` either
    side of the bearing (the nearest beam always counts), the second smallest is
    returned, or the only one: one spurious short echo cannot stop the robot,
    while a real obstacle, which returns several beams, still reads at its nearest.

    Args:
        scan: the scan (any object with the ``LaserScan`` fields).
        bearing_rad: robot-frame bearing, positive to the left.
        window_rad: half-width of the window, radians (0 means the nearest beam only).
        front_angle_rad: scan-frame angle of the robot's front.

    Returns:
        The range in metres, ``math.inf`` when no valid reading is in the window.

    Raises:
        ValueError: for a zero or non-finite angle increment or a negative window.
    """
    if not math.isfinite(scan.angle_increment) or scan.angle_increment == 0.0:
        raise ValueError(f"scan angle_increment must be finite and non-zero, got {scan.angle_increment}")
    if not window_rad >= 0.0:
        raise ValueError(f"window_rad must be zero or positive, got {window_rad}")
    ranges = np.asarray(scan.ranges, dtype=np.float64).ravel()
    if ranges.size == 0:
        return math.inf
    target = front_angle_rad + bearing_rad
    beam_angles = scan.angle_min + scan.angle_increment * np.arange(ranges.size)
    offsets = np.abs(np.angle(np.exp(1j * (beam_angles - target))))
    in_window = offsets <= window_rad
    in_window[int(np.argmin(offsets))] = True
    with np.errstate(invalid="ignore"):
        valid = np.isfinite(ranges) & (ranges > 0.0) & (ranges >= scan.range_min) & (ranges <= scan.range_max)
    readings = np.sort(ranges[in_window & valid])
    if readings.size == 0:
        return math.inf
    return float(readings[1] if readings.size > 1 else readings[0])
