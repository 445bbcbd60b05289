"""LineUpWithTag: square on already, it goes straight on; seen at a slant, it drives to
a point in front of the board and faces the tag."""
import dataclasses
import math

import numpy as np
import pytest

from bt_executor.behaviours.line_up import LineUpWithTag
from bt_executor.robot.pose_history import Pose2D
from scripted_robot import Scene, SceneTag
from tick_harness import Harness, Status


def _harness(parameters, tag_at, pose):
    harness = Harness(LineUpWithTag(name="Line up", parameters=parameters, tag_id=1), parameters,
                      Scene(tags=[SceneTag(1, *tag_at)]))
    harness.robot.pose = pose
    wall_x = tag_at[0]

    def range_at(bearing, robot=harness.robot):
        # A wall at x = wall_x in the world frame, facing -x.
        cos_heading = np.cos(robot.pose.yaw + np.asarray(bearing))
        return np.where(cos_heading > 1e-6, (wall_x - robot.pose.x) / np.maximum(cos_heading, 1e-6), 5.0)
    harness.robot.range_at = range_at
    return harness


def test_square_on_it_succeeds_without_moving(parameters):
    harness = _harness(parameters, (1.5, 0.0), Pose2D(0.0, 0.0, 0.0))

    assert harness.tick() == Status.SUCCESS
    assert harness.subject.feedback_message == "square on to tag 1 already"
    assert all(linear == 0.0 for _t, linear, _a in harness.robot.velocity_commands)


def test_at_a_slant_it_drives_in_front_of_the_board_and_faces_the_tag(parameters):
    harness = _harness(parameters, (1.5, 0.0), Pose2D(0.9, -0.9, 0.8))

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    pose = harness.robot.pose
    assert pose.x == pytest.approx(1.5 - parameters.mission.line_up.standoff, abs=0.08)
    assert pose.y == pytest.approx(0.0, abs=0.08)
    assert abs(math.atan2(-pose.y, 1.5 - pose.x) - pose.yaw) <= parameters.mission.line_up.facing_tolerance + 0.02


def _board_out_of_the_scan(harness, face_ratio):
    """The lidar sees no board at the tag, the camera sees its marker narrowed to ``face_ratio``."""
    harness.robot.range_at = lambda bearing: np.full(np.shape(bearing), 5.0) if np.ndim(bearing) else 5.0
    see = harness.eyes.see

    def narrowed():
        frame = see()
        tags = []
        for tag in frame.tags:
            centre = tag.corners.mean(axis=0)
            corners = centre + (tag.corners - centre) * np.array([face_ratio, 1.0])
            tags.append(dataclasses.replace(tag, corners=corners))
        return dataclasses.replace(frame, tags=tuple(tags))
    harness.eyes.see = narrowed


def test_without_the_board_in_the_scan_a_square_looking_marker_is_approached_as_it_is(parameters):
    harness = _harness(parameters, (1.5, 0.0), Pose2D(0.0, 0.0, 0.0))
    _board_out_of_the_scan(harness, face_ratio=0.9)

    assert harness.tick() == Status.SUCCESS
    assert harness.subject.feedback_message == "no board face fitted at tag 1: approaching as it is"


def test_without_the_board_in_the_scan_a_marker_seen_edge_on_fails_the_line_up(parameters):
    harness = _harness(parameters, (1.5, 0.0), Pose2D(0.0, 0.0, 0.0))
    _board_out_of_the_scan(harness, face_ratio=0.2)

    assert harness.tick() == Status.FAILURE
    assert harness.last_failure == "Line up: tag 1 is seen nearly edge-on and its board is not in the scan"
    assert harness.robot.last_velocity() == (0.0, 0.0)
