"""What is in the way below the lidar's plane: spots the bumper touched, and the near
edges of flat things of a tube's colour the camera saw lying on the floor (a folder, a
book, a fallen tube). The lidar misses both, so an approach that trusts the scan alone
drives into them again and again; kept in the odometry frame, they join the scan's
points wherever a controller checks its path.
"""
from __future__ import annotations

import math
from collections import deque

import numpy as np

from bt_executor.mission.detections import FrameDetections, is_lying
from bt_executor.mission.mission_config import FloorObstacleConfig, TubeConfig
from bt_executor.robot.geometry import CameraMount
from bt_executor.robot.pose_history import Pose2D
from bt_executor.robot.types import Hazards

# Where on the Create 3's bumper each bump frame sits, as a bearing from the robot's
# front. A hazard's frame id is the location of the sensor that detected it
# (create3_docs, api/hazards); the angles of the five bumper zones are not published
# there, so they are taken as about 30 and 60 degrees either side of the front.
BUMP_BEARINGS = {"bump_left": 1.0, "bump_front_left": 0.5, "bump_front_center": 0.0,
                 "bump_front_right": -0.5, "bump_right": -1.0}


class FloorObstacles:
    """The remembered points, each with the time it was seen, oldest first.

    Args:
        config: how long points are kept, where the bumper is, and how densely a flat
            blob's near edge is sampled.
        tubes: the tube parameters (which blobs are big enough, which stand).
        camera: where the camera sits on the robot.
    """

    def __init__(self, config: FloorObstacleConfig, tubes: TubeConfig, camera: CameraMount) -> None:
        self.config = config
        self.tubes = tubes
        self.camera = camera
        self._points: deque[tuple[float, float, float]] = deque(maxlen=config.max_points)

    def add_bump(self, hazards: Hazards | None, pose: Pose2D | None) -> None:
        """Remembers the bumper's touching spot for each bump in ``hazards``."""
        if hazards is None or pose is None:
            return
        for hazard in hazards.detections:
            bearing = BUMP_BEARINGS.get(hazard.frame_id) if hazard.kind == "bump" else None
            if bearing is None:
                continue
            reach = self.config.bump_distance
            self._points.append((*pose.to_odometry((reach * math.cos(bearing), reach * math.sin(bearing))),
                                 hazards.stamp))

    def add_frame(self, detections: FrameDetections) -> None:
        """Remembers the near edge of each lying blob big enough to trust: points along
        its bottom row, put on the floor as a tube's foot is."""
        if detections.pose is None:
            return
        k = detections.camera_matrix
        fx, cx, fy, cy = float(k[0, 0]), float(k[0, 2]), float(k[1, 1]), float(k[1, 2])
        for blob in detections.tubes:
            if blob.area < self.tubes.min_area_px or not is_lying(blob, self.tubes, detections.horizon_row):
                continue
            left, top, width, height = blob.bbox
            foot_row = top + height
            below_horizon = foot_row - cy
            if foot_row >= detections.image_height - 1 or below_horizon <= 1.0:
                continue
            ahead = self.camera.height * fy / below_horizon
            for column in np.linspace(left, left + width, self.config.edge_points):
                lateral = -ahead * (column - cx) / fx
                self._points.append((*detections.pose.to_odometry((self.camera.forward + ahead, lateral)),
                                     detections.stamp))

    def points(self, pose: Pose2D, now: float) -> np.ndarray:
        """The points seen within ``memory_s`` of ``now``, in the robot frame at ``pose`` (Nx2)."""
        kept = [(x, y) for x, y, stamp in self._points if now - stamp <= self.config.memory_s]
        if not kept:
            return np.empty((0, 2))
        return np.array([pose.to_robot(point) for point in kept])
