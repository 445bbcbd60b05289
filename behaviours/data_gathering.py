"""The data gathering branch's leaves: the robot's sensors onto the blackboard,
perception once per new camera frame, and the camera's memory of the world.

They run first on every tick and always succeed; the behaviours after them read
what they wrote (py_trees_ros calls these "topics to blackboard").
"""
from __future__ import annotations

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.mission_behaviour import MissionBehaviour
from bt_executor.mission.detections import FrameDetections
from bt_executor.mission.floor_obstacles import FloorObstacles
from bt_executor.mission.parameters import Parameters
from bt_executor.mission.world_sightings import WorldSightings
from bt_executor.perception.aruco_tags import TagDetector
from bt_executor.perception.colour_blobs import detect_tubes
from bt_executor.perception.lens import LensCorrection
from bt_executor.robot.pose_history import OdometryHistory, pose_of
from bt_executor.robot.types import CameraFrame


class SensorsToBlackboard(MissionBehaviour):
    """Copies the robot's newest camera frame, scan, odometry and joint states to the
    blackboard, and keeps a few seconds of odometry.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters (the odometry history's span).
    """

    def __init__(self, name: str, parameters: Parameters) -> None:
        super().__init__(name=name, writes=(keys.CAMERA, keys.SCAN, keys.ODOMETRY, keys.JOINT_STATES,
                                            keys.HAZARDS, keys.ODOMETRY_HISTORY), needs_robot=True)
        self.history = OdometryHistory(parameters.mission.sensors.odometry_history_s)

    def setup(self, **kwargs) -> None:
        super().setup(**kwargs)
        self.write(keys.ODOMETRY_HISTORY, self.history)

    def update(self) -> py_trees.common.Status:
        odometry = self.robot.latest_odometry()
        if odometry is not None:
            self.history.add(odometry)
        self.write(keys.CAMERA, self.robot.latest_camera())
        self.write(keys.SCAN, self.robot.latest_scan())
        self.write(keys.ODOMETRY, odometry)
        self.write(keys.JOINT_STATES, self.robot.latest_joint_states())
        self.write(keys.HAZARDS, self.robot.latest_hazards())
        return py_trees.common.Status.SUCCESS


class DetectObjects(MissionBehaviour):
    """Runs tube and tag detection on each new camera frame (once per frame), undistorted
    first when camera_info gives the lens a distortion.

    Args:
        name: the behaviour's name.
        parameters: colour ranges, tag size and accepted ids.
    """

    def __init__(self, name: str, parameters: Parameters) -> None:
        super().__init__(name=name, reads=(keys.CAMERA, keys.ODOMETRY_HISTORY), writes=(keys.DETECTIONS,))
        self.perception = parameters.perception
        self.tag_detector = TagDetector(parameters.perception.tags.accepted_ids,
                                        tuning=parameters.perception.tags.detector)
        self.lens = LensCorrection()
        self._last_stamp: float | None = None

    def update(self) -> py_trees.common.Status:
        frame: CameraFrame | None = self.read(keys.CAMERA)
        if frame is None or frame.stamp == self._last_stamp:
            return py_trees.common.Status.SUCCESS
        self._last_stamp = frame.stamp
        history: OdometryHistory | None = self.read(keys.ODOMETRY_HISTORY)
        image = self.lens.correct(frame.image, frame.camera_matrix, frame.distortion)
        tubes = detect_tubes(image, frame.camera_matrix, self.perception.hsv)
        tags = self.tag_detector.detect(image, frame.camera_matrix, self.perception.tags.side_m)
        self.write(keys.DETECTIONS, FrameDetections(
            stamp=frame.stamp,
            tubes=tuple(tubes),
            tags=tuple(tags),
            camera_matrix=frame.camera_matrix,
            image_height=int(frame.image.shape[0]),
            pose=None if history is None else history.pose_at(frame.stamp),
        ))
        self.feedback_message = f"{len(tubes)} tube blob(s), {len(tags)} tag(s) at {frame.stamp:.2f} s"
        return py_trees.common.Status.SUCCESS


class ObserveWorld(MissionBehaviour):
    """Adds each new frame's detections to the camera's memory of the world
    (landmarks, tubes standing at tags, tags seen without their tube, fallen tubes).

    Args:
        name: the behaviour's name.
        parameters: the placement-judging parameters.
    """

    def __init__(self, name: str, parameters: Parameters) -> None:
        super().__init__(name=name, reads=(keys.DETECTIONS,), writes=(keys.WORLD_SIGHTINGS,))
        self.sightings = WorldSightings(parameters.mission.tubes, parameters.geometry.camera)
        self._last_stamp: float | None = None

    def setup(self, **kwargs) -> None:
        super().setup(**kwargs)
        self.write(keys.WORLD_SIGHTINGS, self.sightings)

    def update(self) -> py_trees.common.Status:
        detections: FrameDetections | None = self.read(keys.DETECTIONS)
        if detections is not None and detections.stamp != self._last_stamp:
            self._last_stamp = detections.stamp
            self.sightings.update(detections)
        return py_trees.common.Status.SUCCESS


class RememberFloorObstacles(MissionBehaviour):
    """Adds each new bump and each new frame's lying blobs to the memory of what is in
    the way below the lidar (``mission.floor_obstacles``).

    Args:
        name: the behaviour's name.
        parameters: the memory's parameters, the tubes' and the camera mount.
    """

    def __init__(self, name: str, parameters: Parameters) -> None:
        super().__init__(name=name, reads=(keys.DETECTIONS, keys.HAZARDS, keys.ODOMETRY_HISTORY),
                         writes=(keys.FLOOR_OBSTACLES,))
        self.obstacles = FloorObstacles(parameters.mission.floor_obstacles, parameters.mission.tubes,
                                        parameters.geometry.camera)
        self._last_frame: float | None = None
        self._last_hazards: float | None = None

    def setup(self, **kwargs) -> None:
        super().setup(**kwargs)
        self.write(keys.FLOOR_OBSTACLES, self.obstacles)

    def update(self) -> py_trees.common.Status:
        detections: FrameDetections | None = self.read(keys.DETECTIONS)
        if detections is not None and detections.stamp != self._last_frame:
            self._last_frame = detections.stamp
            self.obstacles.add_frame(detections)
        hazards = self.read(keys.HAZARDS)
        if hazards is not None and hazards.stamp != self._last_hazards:
            self._last_hazards = hazards.stamp
            history: OdometryHistory | None = self.read(keys.ODOMETRY_HISTORY)
            latest = None if history is None else history.latest()
            self.obstacles.add_bump(hazards, None if latest is None else pose_of(latest))
        return py_trees.common.Status.SUCCESS
