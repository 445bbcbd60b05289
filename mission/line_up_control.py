"""Line up in front of a tag's board before approaching it, so the tube is set down
square in front of the tag and the approach does not graze the wall beside it."""
from __future__ import annotations

import math

from bt_executor.mission.base_control import BaseObservation, ControlStep, drive_speed, turn_rate
from bt_executor.mission.detections import tag_by_id, tag_face_ratio, tag_floor_position
from bt_executor.mission.parameters import Parameters
from bt_executor.mission.path_check import corridor_obstacle, scan_points, surface_normal
from bt_executor.motion.loop_latency import LoopLatency
from bt_executor.robot.pose_history import Pose2D, wrap_angle


class LineUpController:
    """Drives to a point in front of tag ``tag_id``'s board, then faces the tag.

    The board's face is fitted to the lidar points around the tag's spot. Succeeds at
    once when the robot already sees the board nearly square on, or when the board's
    face cannot be fitted and the marker does not look foreshortened (the approach
    then goes straight); stops short, and succeeds, when something blocks the way to
    the stand-off point. Fails when the tag is not in view to start from, is seen
    nearly edge-on without its board in the scan, or the line-up takes too long.

    Args:
        parameters: the mission's parameters.
        tag_id: the tag.
        latency: the loop latency the leaf measures as it sends commands.
    """

    def __init__(self, *, parameters: Parameters, tag_id: int, latency: LoopLatency) -> None:
        self.parameters = parameters
        self.tag_id = tag_id
        self.line_up = parameters.mission.line_up
        self.latency = latency
        self.reset(0.0)

    def reset(self, now: float) -> None:
        """Forgets the last line-up: a new one starts at ``now``."""
        self._goal: tuple[float, float] | None = None
        self._tag_spot: tuple[float, float] | None = None
        self._arrived = False
        self._started = now

    def step(self, seen: BaseObservation) -> ControlStep:
        """One tick of the line-up."""
        if self._tag_spot is None:
            planned = self._plan(seen)
            if planned is not None:
                return planned
        if seen.now - self._started > self.parameters.mission.timeouts.vantage_s:
            return ControlStep.failed(f"did not line up with tag {self.tag_id} in time")
        if not self._arrived:
            return self._drive_to_goal(seen)
        return self._face_tag(seen.pose)

    def _plan(self, seen: BaseObservation) -> ControlStep | None:
        """Where to stand, from the tag's spot and the board's face; a step when there
        is nothing to plan (not seen yet, or no line-up needed)."""
        detections, scan, pose = seen.detections, seen.scan, seen.pose
        tag = None if detections is None else tag_by_id(detections, self.tag_id)
        if tag is None or scan is None:
            if seen.now - self._started > self.parameters.mission.approach_tag.lost_after_s:
                return ControlStep.failed(f"tag {self.tag_id} is not in view")
            return ControlStep.hold()
        frame_pose = detections.pose or pose
        spot = frame_pose.to_odometry(tag_floor_position(tag, detections, self.parameters.geometry.camera))
        # The scan is taken where the robot is now: put the spot in that frame.
        spot_here = pose.to_robot(spot)
        points = scan_points(scan, seen.scan_front_angle, self.parameters.mission.avoidance.spike_gap)
        normal = surface_normal(points, spot_here, self.line_up.fit_radius, self.line_up.min_points)
        if normal is None:
            # Without the board in the scan only the marker's shape tells the angle: seen
            # nearly edge-on, an approach would end beside the board, not in front of it.
            if tag_face_ratio(tag) < self.line_up.min_face_ratio:
                return ControlStep.failed(f"tag {self.tag_id} is seen nearly edge-on and its board is not in the scan")
            return ControlStep.done(f"no board face fitted at tag {self.tag_id}: approaching as it is")
        off_normal = math.atan2(-spot_here[0] * normal[1] + spot_here[1] * normal[0],
                                -spot_here[0] * normal[0] - spot_here[1] * normal[1])
        if abs(off_normal) <= self.line_up.max_off_normal:
            return ControlStep.done(f"square on to tag {self.tag_id} already")
        self._goal = pose.to_odometry((spot_here[0] + self.line_up.standoff * normal[0],
                                       spot_here[1] + self.line_up.standoff * normal[1]))
        self._tag_spot = spot
        return None

    def _drive_to_goal(self, seen: BaseObservation) -> ControlStep:
        pose = seen.pose
        dx, dy = self._goal[0] - pose.x, self._goal[1] - pose.y
        distance = math.hypot(dx, dy)
        error = wrap_angle(math.atan2(dy, dx) - pose.yaw)
        if distance <= self.line_up.goal_tolerance:
            self._arrived = True
            return self._face_tag(pose)
        control = self.parameters.mission.motion_control
        if abs(error) > control.turn_first_above:
            return ControlStep.drive(0.0, turn_rate(error, self.parameters.mission.search.turn_speed, control,
                                                    self.latency),
                                     f"turning towards the spot in front of tag {self.tag_id}")
        avoidance = self.parameters.mission.avoidance
        blocked = corridor_obstacle(seen.obstacle_points(avoidance.spike_gap), distance + avoidance.pass_clearance,
                                    avoidance) is not None
        if blocked:
            self._arrived = True
            return self._face_tag(pose)
        return ControlStep.drive(drive_speed(distance, self.line_up.speed, control, self.latency),
                                 control.heading_gain * error,
                                 f"{distance:.2f} m to the spot in front of tag {self.tag_id}")

    def _face_tag(self, pose: Pose2D) -> ControlStep:
        error = wrap_angle(math.atan2(self._tag_spot[1] - pose.y, self._tag_spot[0] - pose.x) - pose.yaw)
        if abs(error) <= self.line_up.facing_tolerance:
            return ControlStep.done(f"lined up with tag {self.tag_id}", stop=True)
        control = self.parameters.mission.motion_control
        return ControlStep.drive(0.0, turn_rate(error, self.parameters.mission.search.turn_speed, control,
                                                self.latency),
                                 f"turning to face tag {self.tag_id}")
