"""Plain observations for the base controllers, built from the scripted robot's scene."""
from __future__ import annotations

from bt_executor.mission.base_control import BaseObservation
from bt_executor.mission.detections import FrameDetections
from bt_executor.robot.pose_history import OdometryHistory, pose_of
from scripted_robot import CAMERA_MATRIX, ScriptedRobot, tag_detection, tube_detection


def frame(robot: ScriptedRobot, stamp: float) -> FrameDetections:
    """What the camera sees of the scene's standing tubes and tags at ``stamp``."""
    tubes = (tube_detection(tube.colour, *robot.robot_frame(tube.x, tube.y), standing=tube.standing)
             for tube in robot.scene.tubes)
    tags = (tag_detection(tag.tag_id, *robot.robot_frame(tag.x, tag.y)) for tag in robot.scene.tags)
    return FrameDetections(stamp=stamp, tubes=tuple(t for t in tubes if t is not None),
                           tags=tuple(t for t in tags if t is not None), camera_matrix=CAMERA_MATRIX,
                           image_height=250, pose=None)


def observation(robot: ScriptedRobot, now: float, *, front: float, moving: bool = False, last_linear: float = 0.0,
                seeing: bool = True, backup_limit: bool = False) -> BaseObservation:
    """The robot where the scripted robot is, its scan and (when ``seeing``) a frame, all
    taken at ``now``; ``front`` is the scan angle of the robot's front."""
    odometry = robot.latest_odometry()
    history = OdometryHistory(5.0)
    history.add(odometry)
    robot.stamps["scan"] = now
    return BaseObservation(now=now, pose=pose_of(odometry), history=history, scan=robot.latest_scan(),
                           last_linear=last_linear, at_rest=not moving, scan_front_angle=front,
                           detections=frame(robot, now) if seeing else None, backup_limit=backup_limit)
