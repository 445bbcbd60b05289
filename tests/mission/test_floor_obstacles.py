"""FloorObstacles: what the lidar does not see (a bumped spot, the near edge of a flat
blob of a tube's colour) is remembered where it was, for a while, and joins the scan's
points in the controllers' path checks."""
import dataclasses
import math

import numpy as np
import pytest

from bt_executor.mission.base_control import Outcome
from bt_executor.mission.detections import FrameDetections
from bt_executor.mission.floor_obstacles import FloorObstacles
from bt_executor.mission.line_up_control import LineUpController
from bt_executor.motion.loop_latency import LoopLatency
from bt_executor.perception.colour_blobs import TubeDetection
from bt_executor.robot.pose_history import Pose2D
from bt_executor.robot.types import Hazard, Hazards
from observations import observation
from scripted_robot import CAMERA_MATRIX, FakeClock, Scene, SceneTag, ScriptedRobot, smeared, tube_detection


def _memory(parameters):
    return FloorObstacles(parameters.mission.floor_obstacles, parameters.mission.tubes, parameters.geometry.camera)


def _flat_blob(colour, foot_row, left=100, width=60, height=12):
    return TubeDetection(colour, left + width / 2, foot_row - height / 2, width * height,
                         (left, foot_row - height, width, height), 0.0)


def test_a_bump_is_remembered_where_the_bumper_touched_and_seen_from_elsewhere(parameters):
    memory = _memory(parameters)
    reach = parameters.mission.floor_obstacles.bump_distance
    memory.add_bump(Hazards(1.0, (Hazard("bump", "bump_front_center"),)), Pose2D(1.0, 2.0, math.pi / 2))

    # The robot backed 0.3 m away, still facing +y: the spot is ahead of it.
    (point,) = memory.points(Pose2D(1.0, 1.7, math.pi / 2), now=2.0)
    assert point == pytest.approx((0.3 + reach, 0.0), abs=1e-9)


def test_other_hazards_and_old_points_are_not_obstacles(parameters):
    memory = _memory(parameters)
    memory.add_bump(Hazards(1.0, (Hazard("cliff", "cliff_front_left"), Hazard("backup_limit", "base_link"))),
                    Pose2D(0.0, 0.0, 0.0))
    assert memory.points(Pose2D(0.0, 0.0, 0.0), now=1.0).shape == (0, 2)
    memory.add_bump(Hazards(1.0, (Hazard("bump", "bump_front_left"),)), Pose2D(0.0, 0.0, 0.0))
    assert len(memory.points(Pose2D(0.0, 0.0, 0.0), now=1.0)) == 1
    later = 1.0 + parameters.mission.floor_obstacles.memory_s + 0.1
    assert memory.points(Pose2D(0.0, 0.0, 0.0), now=later).shape == (0, 2)


def test_a_flat_blob_is_remembered_along_its_near_edge_and_a_standing_tube_is_not(parameters):
    memory = _memory(parameters)
    camera = parameters.geometry.camera
    fy, cy = CAMERA_MATRIX[1, 1], CAMERA_MATRIX[1, 2]
    foot_row = cy + camera.height * fy / 0.8  # its near edge 0.8 m ahead of the camera
    standing = tube_detection("green", 1.5, 0.3)
    memory.add_frame(FrameDetections(stamp=1.0, tubes=(_flat_blob("pink", foot_row), standing), tags=(),
                                     camera_matrix=CAMERA_MATRIX, image_height=250, pose=Pose2D(0.0, 0.0, 0.0)))

    points = memory.points(Pose2D(0.0, 0.0, 0.0), now=1.0)
    assert len(points) == parameters.mission.floor_obstacles.edge_points
    assert points[:, 0] == pytest.approx(camera.forward + 0.8, abs=0.01)
    # Columns 100..160 of a 250 px frame: from a little left of the centre line to right of it.
    assert points[:, 1].max() > 0.0 > points[:, 1].min()


def test_a_standing_tube_smeared_wide_by_a_turn_is_not_remembered_on_the_floor(parameters):
    # Randomized seed 3400: remembered, its near edge stood 0.2 m in front of the green
    # tube, and the approach to that tube turned to and fro before it for 10 s.
    memory = _memory(parameters)
    smear = smeared(tube_detection("green", 1.2, 0.0), streak=30)
    memory.add_frame(FrameDetections(stamp=1.0, tubes=(smear,), tags=(), camera_matrix=CAMERA_MATRIX,
                                     image_height=250, pose=Pose2D(0.0, 0.0, 0.0)))

    assert memory.points(Pose2D(0.0, 0.0, 0.0), now=1.0).shape == (0, 2)


def test_the_line_up_stops_short_of_a_remembered_floor_obstacle_the_scan_does_not_show(parameters):
    control = parameters.mission.motion_control
    front = parameters.geometry.scan_front_angle

    def run(floor_points):
        robot = ScriptedRobot(FakeClock(), parameters, Scene(tags=[SceneTag(1, 1.5, 0.0)]))
        robot.pose = Pose2D(0.9, -0.9, 0.8)
        # A wall at x = 1.5 facing -x, the tag's board on it.
        robot.range_at = lambda bearing: np.where(np.cos(robot.pose.yaw + np.asarray(bearing)) > 1e-6,
                                                  (1.5 - robot.pose.x) / np.maximum(
                                                      np.cos(robot.pose.yaw + np.asarray(bearing)), 1e-6), 5.0)
        latency = LoopLatency(memory_s=control.latency_memory_s, max_gain_latency=control.max_gain_latency)
        controller = LineUpController(parameters=parameters, tag_id=1, latency=latency)
        controller.reset(0.0)
        controller.step(observation(robot, 0.1, front=front))  # plans the spot in front of the board
        goal = controller._goal
        # Turned towards the spot: the next step drives, unless something is in the way.
        robot.pose = Pose2D(0.9, -0.9, math.atan2(goal[1] + 0.9, goal[0] - 0.9))
        return controller.step(dataclasses.replace(observation(robot, 0.2, front=front), floor_points=floor_points))

    clear, blocked = run(np.empty((0, 2))), run(np.array([[0.3, 0.0]]))
    assert clear.velocity is not None and clear.velocity[0] > 0.0
    assert blocked.outcome is not Outcome.FAILED and (blocked.velocity is None or blocked.velocity[0] <= 0.0)
