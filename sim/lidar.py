"""The RPLIDAR A1: a planar scan at the lidar's height against walls, boards, clutter and
every tube that reaches that height, in the TurtleBot 4 scan-frame convention."""
from __future__ import annotations

import math
from typing import Iterable

import numpy as np

from bt_executor.robot.types import LaserScan
from bt_executor.sim.config import SimConfig
from bt_executor.sim.geometry import ray_box_exit, ray_circle, ray_segments
from bt_executor.sim.layout import WorldLayout
from bt_executor.sim.tubes import Tube


class LidarScanner:
    """Casts the scan's beams from the robot centre.

    Args:
        config: simulator configuration (lidar, tubes).
        layout: the world's static layout.
        rng: random stream for range noise and spikes.
    """

    def __init__(self, config: SimConfig, layout: WorldLayout, rng: np.random.Generator):
        self._config = config
        self._layout = layout
        self._rng = rng
        lidar = config.lidar
        self._scan_angles = lidar.angle_min + lidar.angle_increment * np.arange(lidar.beams)
        # Boards and the clutter that reaches the lidar's height (the beams pass over lower pieces).
        outlines = [board.corners() for board in layout.boards]
        outlines += [obstacle.corners() for obstacle in layout.obstacles if obstacle.height >= lidar.height]
        self._segments = np.array([segment for corners in outlines for segment in _outline(corners)],
                                  dtype=np.float64).reshape(-1, 4)

    def scan(self, pose: tuple[float, float, float], tubes: Iterable[Tube], stamp: float,
             spikes: bool = False) -> LaserScan:
        """Takes one scan.

        Args:
            pose: robot pose ``(x, y, yaw)``.
            tubes: all tubes; those spanning the lidar's height are seen.
            stamp: scan time.
            spikes: add spurious short ranges (``lidar_spikes`` fault).

        Returns:
            The scan: ``inf`` where nothing is within range.
        """
        lidar = self._config.lidar
        x, y, yaw = pose
        angles = yaw + lidar.mount_yaw + self._scan_angles
        dx, dy = np.cos(angles), np.sin(angles)
        ranges, _ = ray_box_exit(x, y, dx, dy, self._layout.half_x, self._layout.half_y)
        if len(self._segments):
            ranges = np.minimum(ranges, ray_segments(x, y, dx, dy, self._segments)[0].min(axis=0))
        height = self._config.tubes.height
        for tube in tubes:
            if tube.standing and tube.z <= lidar.height <= tube.z + height:
                ranges = np.minimum(ranges, ray_circle(x, y, dx, dy, tube.x, tube.y, self._config.tubes.radius))
        if lidar.noise_sigma > 0.0:
            ranges = ranges + self._rng.normal(0.0, lidar.noise_sigma, size=ranges.shape)
        if spikes:
            faults = self._config.faults
            count = int(round(faults.lidar_spike_fraction * lidar.beams))
            if count:
                beams = self._rng.choice(lidar.beams, size=count, replace=False)
                ranges[beams] = self._rng.uniform(*faults.lidar_spike_range, size=count)
        ranges = np.where((ranges >= lidar.range_min) & (ranges <= lidar.range_max), ranges, math.inf)
        return LaserScan(stamp=stamp, angle_min=lidar.angle_min, angle_increment=lidar.angle_increment,
                         range_min=lidar.range_min, range_max=lidar.range_max, ranges=ranges.astype(np.float32))


def _outline(corners: tuple[tuple[float, float], ...]) -> list[tuple[float, float, float, float]]:
    return [(*corners[i], *corners[(i + 1) % len(corners)]) for i in range(len(corners))]
