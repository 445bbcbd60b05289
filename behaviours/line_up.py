"""Line up in front of a tag's board before approaching it, so the tube is set down
square in front of the tag and the approach does not graze the wall beside it."""
from __future__ import annotations

import math

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.base_motion import BaseMotionBehaviour
from bt_executor.mission.detections import FrameDetections, tag_by_id, tag_face_ratio, tag_floor_position
from bt_executor.mission.parameters import Parameters
from bt_executor.mission.path_check import corridor_obstacle, scan_points, surface_normal
from bt_executor.robot.pose_history import Pose2D, wrap_angle
from bt_executor.robot.types import LaserScan


class LineUpWithTag(BaseMotionBehaviour):
    """Drives to a point in front of tag ``tag_id``'s board, then faces the tag.

    The board's face is fitted to the lidar points around the tag's spot. Succeeds at
    once when the robot already sees the board nearly square on, or when the board's
    face cannot be fitted and the marker does not look foreshortened (the approach
    then goes straight); stops short, and succeeds, when something blocks the way to
    the stand-off point. Fails when the tag is not in view to start from, or is seen
    nearly edge-on without its board in the scan.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        tag_id: the tag.
    """

    def __init__(self, name: str, parameters: Parameters, tag_id: int) -> None:
        super().__init__(name=name, parameters=parameters, reads=(keys.DETECTIONS,))
        self.tag_id = tag_id
        self.line_up = parameters.mission.line_up
        self._goal: tuple[float, float] | None = None
        self._tag_spot: tuple[float, float] | None = None
        self._arrived = False
        self._started = 0.0

    def initialise(self) -> None:
        super().initialise()
        self._goal = None
        self._tag_spot = None
        self._arrived = False
        self._started = self.now()

    def update(self) -> py_trees.common.Status:
        pose = self.pose_now()
        if pose is None:
            return self.fail("no odometry")
        if self._tag_spot is None:
            status = self._plan(pose)
            if status is not None:
                return status
        if self.now() - self._started > self.parameters.mission.timeouts.vantage_s:
            return self.fail(f"did not line up with tag {self.tag_id} in time")
        if not self._arrived:
            return self._drive_to_goal(pose)
        return self._face_tag(pose)

    def _plan(self, pose: Pose2D) -> py_trees.common.Status | None:
        detections: FrameDetections | None = self.read(keys.DETECTIONS)
        scan: LaserScan | None = self.read(keys.SCAN)
        tag = None if detections is None else tag_by_id(detections, self.tag_id)
        if tag is None or scan is None:
            if self.now() - self._started > self.parameters.mission.approach_tag.lost_after_s:
                return self.fail(f"tag {self.tag_id} is not in view")
            self.stop_base()
            return py_trees.common.Status.RUNNING
        frame_pose = detections.pose or pose
        spot = frame_pose.to_odometry(tag_floor_position(tag, detections, self.parameters.geometry.camera))
        # The scan is taken where the robot is now: put the spot in that frame.
        spot_here = pose.to_robot(spot)
        points = scan_points(scan, self.parameters.geometry.scan_front_angle,
                             self.parameters.mission.avoidance.spike_gap)
        normal = surface_normal(points, spot_here, self.line_up.fit_radius, self.line_up.min_points)
        if normal is None:
            # Without the board in the scan only the marker's shape tells the angle: seen
            # nearly edge-on, an approach would end beside the board, not in front of it.
            if tag_face_ratio(tag) < self.line_up.min_face_ratio:
                return self.fail(f"tag {self.tag_id} is seen nearly edge-on and its board is not in the scan")
            self.feedback_message = f"no board face fitted at tag {self.tag_id}: approaching as it is"
            return py_trees.common.Status.SUCCESS
        off_normal = math.atan2(-spot_here[0] * normal[1] + spot_here[1] * normal[0],
                                -spot_here[0] * normal[0] - spot_here[1] * normal[1])
        if abs(off_normal) <= self.line_up.max_off_normal:
            self.feedback_message = f"square on to tag {self.tag_id} already"
            return py_trees.common.Status.SUCCESS
        ahead = pose.to_odometry((spot_here[0] + self.line_up.standoff * normal[0],
                                  spot_here[1] + self.line_up.standoff * normal[1]))
        self._tag_spot = spot
        self._goal = ahead
        return None

    def _drive_to_goal(self, pose: Pose2D) -> py_trees.common.Status:
        dx, dy = self._goal[0] - pose.x, self._goal[1] - pose.y
        distance = math.hypot(dx, dy)
        error = wrap_angle(math.atan2(dy, dx) - pose.yaw)
        if distance <= self.line_up.goal_tolerance:
            self._arrived = True
            return self._face_tag(pose)
        control = self.parameters.mission.motion_control
        if abs(error) > control.turn_first_above:
            self.drive(0.0, self.turn_rate(error, self.parameters.mission.search.turn_speed))
            self.feedback_message = f"turning towards the spot in front of tag {self.tag_id}"
            return py_trees.common.Status.RUNNING
        scan = self.read(keys.SCAN)
        avoidance = self.parameters.mission.avoidance
        blocked = scan is not None and corridor_obstacle(
            scan_points(scan, self.parameters.geometry.scan_front_angle, avoidance.spike_gap),
            distance + avoidance.pass_clearance, avoidance) is not None
        if blocked:
            self._arrived = True
            return self._face_tag(pose)
        self.drive(self.drive_speed(distance, self.line_up.speed), control.heading_gain * error)
        self.feedback_message = f"{distance:.2f} m to the spot in front of tag {self.tag_id}"
        return py_trees.common.Status.RUNNING

    def _face_tag(self, pose: Pose2D) -> py_trees.common.Status:
        error = wrap_angle(math.atan2(self._tag_spot[1] - pose.y, self._tag_spot[0] - pose.x) - pose.yaw)
        if abs(error) <= self.line_up.facing_tolerance:
            self.stop_base()
            self.feedback_message = f"lined up with tag {self.tag_id}"
            return py_trees.common.Status.SUCCESS
        self.drive(0.0, self.turn_rate(error, self.parameters.mission.search.turn_speed))
        self.feedback_message = f"turning to face tag {self.tag_id}"
        return py_trees.common.Status.RUNNING
