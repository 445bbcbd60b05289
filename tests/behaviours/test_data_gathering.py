"""The data gathering leaves: sensors copied to the blackboard, perception run once per
new camera frame on real OpenCV images, and the camera's memory updated from it."""
import cv2
import numpy as np
import py_trees
import pytest

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.data_gathering import (
    DetectObjects, ObserveWorld, RememberFloorObstacles, SensorsToBlackboard,
)
from bt_executor.robot.types import CameraFrame, Hazard
from scripted_robot import CAMERA_MATRIX, FakeClock, ScriptedRobot


def _frame(stamp):
    """A drawn scene: grey floor and wall, a pink tube left of centre, tag 2 right of centre."""
    image = np.full((250, 250, 3), (140, 132, 120), np.uint8)
    image[:125] = (200, 205, 205)
    cv2.rectangle(image, (70, 100), (84, 180), (180, 80, 230), thickness=-1)
    board = np.full((90, 90), 255, np.uint8)
    board[15:75, 15:75] = cv2.aruco.generateImageMarker(cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50), 2, 60)
    image[30:120, 140:230] = cv2.cvtColor(board, cv2.COLOR_GRAY2BGR)
    return CameraFrame(stamp, image, CAMERA_MATRIX)


@pytest.fixture
def gathering(parameters):
    clock = FakeClock(1.0)
    robot = ScriptedRobot(clock, parameters)
    frames = {"stamp": 1.0}
    robot.latest_camera = lambda: _frame(frames["stamp"])
    root = py_trees.composites.Sequence(name="Gather data", memory=False, children=[
        SensorsToBlackboard(name="Sensors to blackboard", parameters=parameters),
        DetectObjects(name="Detect tubes and tags", parameters=parameters),
        ObserveWorld(name="Remember what is seen", parameters=parameters),
    ])
    py_trees.trees.setup(root, robot=robot, clock=clock)
    reader = py_trees.blackboard.Client(name="reader")
    for key in (keys.CAMERA, keys.SCAN, keys.ODOMETRY, keys.JOINT_STATES, keys.DETECTIONS, keys.WORLD_SIGHTINGS):
        reader.register_key(key=key, access=py_trees.common.Access.READ)
    return root, robot, frames, reader


def test_every_sensor_is_copied_and_the_branch_always_succeeds(gathering):
    root, robot, _frames, reader = gathering

    root.tick_once()

    assert root.status == py_trees.common.Status.SUCCESS
    assert reader.get(keys.SCAN).stamp == robot.latest_scan().stamp
    assert reader.get(keys.ODOMETRY) == robot.latest_odometry()
    assert reader.get(keys.JOINT_STATES).positions == robot.joints
    assert reader.get(keys.CAMERA).stamp == 1.0


def test_perception_finds_the_tube_and_the_tag_in_a_real_image(gathering):
    root, _robot, _frames, reader = gathering

    root.tick_once()

    detections = reader.get(keys.DETECTIONS)
    pink = [tube for tube in detections.tubes if tube.colour == "pink"]
    assert len(pink) == 1 and pink[0].bearing_rad > 0.0
    assert [tag.tag_id for tag in detections.tags] == [2]
    assert detections.tags[0].bearing_rad < 0.0
    assert detections.stamp == 1.0 and detections.pose is not None


def test_perception_runs_once_per_new_frame(gathering):
    root, _robot, frames, reader = gathering
    root.tick_once()
    first = reader.get(keys.DETECTIONS)

    root.tick_once()
    assert reader.get(keys.DETECTIONS) is first

    frames["stamp"] = 1.1
    root.tick_once()
    assert reader.get(keys.DETECTIONS) is not first
    assert reader.get(keys.DETECTIONS).stamp == 1.1


def test_the_camera_memory_remembers_where_the_tag_was_seen(gathering):
    root, _robot, _frames, reader = gathering

    root.tick_once()

    seen = reader.get(keys.WORLD_SIGHTINGS).landmarks[("tag", 2)]
    assert seen.stamp == 1.0 and seen.x > 0.0 and seen.y < 0.0


def test_a_bump_is_remembered_as_in_the_way_once_per_hazard_vector(parameters):
    clock = FakeClock(1.0)
    robot = ScriptedRobot(clock, parameters)
    root = py_trees.composites.Sequence(name="Gather data", memory=False, children=[
        SensorsToBlackboard(name="Sensors to blackboard", parameters=parameters),
        RememberFloorObstacles(name="Remember what is in the way below the lidar", parameters=parameters),
    ])
    py_trees.trees.setup(root, robot=robot, clock=clock)
    reader = py_trees.blackboard.Client(name="reader")
    reader.register_key(key=keys.FLOOR_OBSTACLES, access=py_trees.common.Access.READ)
    root.tick_once()
    assert len(reader.get(keys.FLOOR_OBSTACLES).points(robot.pose, clock())) == 0

    robot.hazards = [Hazard("bump", "bump_front_center")]
    robot.stamps["hazards"] = 1.05  # a new hazard vector
    root.tick_once()
    root.tick_once()  # the same hazard vector again: no second point

    points = reader.get(keys.FLOOR_OBSTACLES).points(robot.pose, clock())
    assert points.tolist() == [[pytest.approx(parameters.mission.floor_obstacles.bump_distance), pytest.approx(0.0)]]
