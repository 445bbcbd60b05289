"""Approach a target by visual servoing on its bearing, stopping at a lidar range."""
from __future__ import annotations

import math

import numpy as np

from bt_executor.mission.base_control import BaseObservation, ControlStep
from bt_executor.mission.detections import (
    TagTarget, Target, TubeTarget, sight_target, standing_tube, tag_by_id, tag_floor_position, tube_foot_position,
)
from bt_executor.mission.hazards import BackupLimitWatch
from bt_executor.mission.mission_config import ApproachConfig
from bt_executor.mission.parameters import Parameters
from bt_executor.mission.path_check import (
    CorridorObstacle, Room, Surface, corridor_obstacle, detour_bearing, pass_side, passing_bearing, room_ahead,
    scan_points, surface_normal,
)
from bt_executor.motion.loop_latency import LoopLatency
from bt_executor.robot.pose_history import Pose2D, forward_travel, wrap_angle


class ApproachController:
    """Drives towards ``target`` until the lidar reads ``stop_range`` to it with the
    target centred in the image, on two scans in a row with the base at rest.

    The bearing seen in a frame is corrected by the turn and the travel made since
    the frame was taken (the target put at the lidar's range along it), and the lidar
    range by the distance driven since the scan, so camera and lidar lag do not make
    the robot overshoot or pass a near target on one side. Forward speed ramps down near the stop;
    the robot only turns while the target is far off-centre, and backs up slowly if
    it ends up too close. Something in the way (nearer than the camera puts the
    target) is passed on the side nearer the target; a detour may take the target
    out of view, so from the first detour after a sighting until the next sighting
    the robot steers by the target's remembered position. Fails when the target has
    been out of view too long, or when the base does not move although commanded to.

    Args:
        parameters: the mission's parameters.
        target: the tube or tag to approach.
        approach: the stop range, speeds and gains for this kind of target.
        latency: the loop latency the leaf measures as it sends commands.
    """

    def __init__(self, *, parameters: Parameters, target: Target, approach: ApproachConfig,
                 latency: LoopLatency) -> None:
        self.parameters = parameters
        self.target = target
        self.approach = approach
        self.avoidance = parameters.mission.avoidance
        self.latency = latency
        self.reset(0.0)

    def reset(self, now: float) -> None:
        """Forgets the last approach: a new one starts at ``now`` with nothing seen."""
        self._bearing_at_frame: float | None = None
        self._yaw_at_frame = 0.0
        self._seen_at: tuple[float, float] | None = None
        self._target_point: tuple[float, float] | None = None
        self._last_seen = now
        self._last_frame: float | None = None
        self._progress: tuple[float, Pose2D] | None = None
        self._backup_limit = BackupLimitWatch(self.parameters.mission.safety.backup_blocked_s)
        self._side: float | None = None
        self._passed_since_seen = False
        self._stop_scan: float | None = None
        self._obstacle: CorridorObstacle | None = None
        self._clear_since = 0.0
        self._detour_heading = 0.0
        self._best_remaining: tuple[float, float] = (math.inf, now)
        self._range = math.inf

    def step(self, seen: BaseObservation) -> ControlStep:
        """One tick of the approach."""
        pose, now = seen.pose, seen.now
        self._take_new_sighting(seen)
        what = self.target.describe()
        lost_for = now - self._last_seen
        if self._bearing_at_frame is None and lost_for > self.approach.lost_after_s:
            return ControlStep.failed(f"{what} is not in view")
        steer_by_memory = self._passed_since_seen and self._target_point is not None
        if lost_for > (self.avoidance.lost_while_passing_s if steer_by_memory else self.approach.lost_after_s):
            return ControlStep.failed(f"lost sight of {what} for {lost_for:.1f} s")
        if self._bearing_at_frame is None:
            return ControlStep.hold()
        if self._stuck(seen):
            return ControlStep.failed(f"blocked on the way to {what}: commanded forward but not moving")
        if self._held_back(seen):
            # Only forward travel gives the Create 3 its backup room back: a recovery
            # that moves off does, backing up here for the rest of the timeout does not.
            return ControlStep.failed(f"too near {what}, and the base refuses to back up (its backup limit)")
        if steer_by_memory:
            ahead, left = pose.to_robot(self._target_point)
            bearing = math.atan2(left, ahead)
        elif self._seen_at is not None:
            ahead, left = pose.to_robot(self._seen_at)
            bearing = math.atan2(left, ahead)
        else:
            bearing = wrap_angle(self._bearing_at_frame - (pose.yaw - self._yaw_at_frame))
        self._range = seen.range_towards(bearing, self.approach.lidar_window)
        remaining = self._range - self.approach.stop_range
        if self._no_progress(remaining, pose, now):
            return ControlStep.failed(f"no progress towards {what} in {self.avoidance.progress_window_s:.0f} s")
        if abs(remaining) <= self.approach.range_tolerance and abs(bearing) <= self.approach.bearing_tolerance:
            return self._arrive(seen, what)
        self._stop_scan = None
        avoidance = self.avoidance
        # What the lidar and the floor memory hold, once per tick: the corridor check and the room ahead read it.
        obstacles = seen.obstacle_points(avoidance.spike_gap)
        room = room_ahead(obstacles, avoidance.swept_radius, avoidance.min_reading_ahead)
        if abs(remaining) <= self.approach.range_tolerance:
            # At the stop range only the bearing is left to close: a detour (or one
            # kept on a while after its obstacle went) would turn the robot away from
            # the target where it stands (seed 3400: a corridor reading for one tick
            # at the tube turned the robot 0.1 rad past it, and the arm struck it).
            self._obstacle, self._side = None, None
            heading = bearing
        else:
            heading = self._detour(bearing, seen, obstacles, room)
        self._passed_since_seen = self._passed_since_seen or self._side is not None
        linear = self._forward_speed(heading, remaining, seen, room)
        return ControlStep.drive(
            linear, self.latency.gain(self.approach.bearing_gain) * heading,
            f"{what}: {remaining:+.3f} m to go, bearing {bearing:+.3f} rad"
            + ("" if self._obstacle is None else f", passing an obstacle at {heading:+.2f} rad"))

    def _arrive(self, seen: BaseObservation, what: str) -> ControlStep:
        """In tolerance: stop, and end once the base is at rest on two scans in a row."""
        # Over a slow link the base goes on with the commands in flight after the
        # stop, and odometry shows it late: the approach ends only once odometry
        # reports the base at rest, with the bearing and range still in tolerance.
        if not seen.at_rest:
            self._stop_scan = None
            return ControlStep.hold(f"at {what}? waiting for the base to come to rest")
        # At rest, the next scan confirms the range: a lone scan whose window holds
        # spurious short echoes must not end the approach short of the target.
        scan_stamp = seen.scan.stamp
        if self._stop_scan is not None and scan_stamp != self._stop_scan:
            return ControlStep.done(f"at {what}", stop=True)
        self._stop_scan = scan_stamp
        return ControlStep.hold(f"at {what}? confirming on the next scan")

    def _rear_clear(self, seen: BaseObservation) -> bool:
        """Whether the lidar shows room to back away from an obstacle
        (``recovery.rear_clearance`` behind, across the safety guard's window): a
        tube just set down may stand there."""
        window = self.parameters.mission.safety.obstacle_window
        return seen.range_towards(math.pi, window) > self.parameters.mission.recovery.rear_clearance

    def _forward_speed(self, heading: float, remaining: float, seen: BaseObservation, room: Room) -> float:
        """The speed to drive at: the one wanted, forward only into the ``room`` ahead."""
        linear = self._wanted_speed(heading, remaining, seen)
        return linear if linear <= 0.0 else min(linear, self.avoidance.room_gain * max(0.0, room.ahead))

    def _wanted_speed(self, heading: float, remaining: float, seen: BaseObservation) -> float:
        approach = self.approach
        if self._obstacle is not None and self._obstacle.ahead < self.avoidance.min_pass_distance:
            # With its backup limit reached the base refuses to back away, and with
            # something behind it must not: turn onto the detour first, then creep
            # past (forward travel gives the backup room back).
            if not seen.backup_limit and self._rear_clear(seen):
                return -approach.final_speed
            return approach.final_speed if abs(heading) <= 0.5 * approach.forward_bearing_limit else 0.0
        if abs(heading) > approach.forward_bearing_limit:
            return 0.0
        linear = 0.0
        if self._obstacle is not None:
            linear = self.avoidance.pass_speed
        elif remaining > approach.range_tolerance:
            ramp = min(1.0, remaining / approach.slowdown_distance)
            linear = approach.final_speed + (approach.cruise_speed - approach.final_speed) * ramp
        elif remaining < -approach.range_tolerance:
            # A few centimetres back from the target's own stop; the safety guard
            # still watches what is behind (a wall may stand closer than the room a
            # recovery's back-up needs).
            linear = -approach.final_speed
        # A slow loop would see the stop only after driving past it.
        return math.copysign(min(abs(linear), self.latency.settle_speed(
            remaining, approach.range_tolerance, approach.cruise_speed)), linear)

    def _take_new_sighting(self, seen: BaseObservation) -> None:
        detections = seen.detections
        if detections is None or detections.stamp == self._last_frame:
            return
        self._last_frame = detections.stamp
        config = self.parameters.mission.tubes
        sighting = sight_target(detections, self.target, config)
        if sighting is None:
            return
        frame_pose = detections.pose if detections.pose is not None else seen.pose
        self._bearing_at_frame = self._centre_bearing(sighting.bearing_rad)
        self._yaw_at_frame = frame_pose.yaw
        self._seen_at = self._along_bearing(frame_pose, seen.pose, self._bearing_at_frame)
        self._last_seen = seen.now
        self._passed_since_seen = False
        if isinstance(self.target, TubeTarget):
            point = tube_foot_position(standing_tube(detections, self.target.colour, config), detections,
                                       self.parameters.geometry.camera)
        else:
            point = tag_floor_position(tag_by_id(detections, self.target.tag_id), detections,
                                       self.parameters.geometry.camera)
        self._target_point = None if point is None else frame_pose.to_odometry(point)

    def _along_bearing(self, frame_pose: Pose2D, pose: Pose2D, bearing: float) -> tuple[float, float] | None:
        """The odometry-frame point ``bearing`` from ``frame_pose`` at the last lidar range
        (taken at ``pose``, so lengthened by the travel since the frame): driving
        half a second towards a tube 0.6 m off turns its bearing by as much as the
        lidar window, which a correction for the turn alone misses. ``None`` without
        a range."""
        if not math.isfinite(self._range):
            return None
        distance = self._range + forward_travel(frame_pose, pose) * math.cos(bearing)
        if distance <= 0.0:
            return None
        return frame_pose.to_odometry((distance * math.cos(bearing), distance * math.sin(bearing)))

    def _centre_bearing(self, camera_bearing: float) -> float:
        """The bearing from the robot's centre (about which it turns) of a target seen at
        ``camera_bearing`` from the camera ahead of or behind it, at the last lidar range: near a
        tube the two differ enough that correcting a lagging frame by the turn made
        since would leave the robot off-centre."""
        offset = self.parameters.geometry.camera.forward
        distance = self._range
        # The camera may sit behind the centre (a stock TurtleBot 4's does): only a
        # range beyond its offset either way puts the target in front of both.
        if not math.isfinite(distance) or distance <= abs(offset):
            return camera_bearing
        sine, cosine = math.sin(camera_bearing), math.cos(camera_bearing)
        from_camera = -offset * cosine + math.sqrt(distance * distance - (offset * sine) ** 2)
        return math.atan2(from_camera * sine, offset + from_camera * cosine)

    def _detour(self, bearing: float, seen: BaseObservation, obstacles: np.ndarray, room: Room) -> float:
        """The bearing to steer for: the target's, or one passing what is in the way;
        while the ``room`` ahead would hold the robot still (a thing beside the front
        of the body, out of the corridor), turned away from what holds it."""
        pose = seen.pose
        if seen.scan is None or self._target_point is None:
            self._obstacle = None
            return bearing
        distance = math.hypot(self._target_point[0] - pose.x, self._target_point[1] - pose.y)
        avoidance = self.avoidance
        # Once passing, the corridor must stay clear a while (and narrower) before the
        # detour ends, so an obstacle at its edge does not switch it on and off.
        half_width = avoidance.corridor_half_width - (avoidance.exit_narrowing if self._side else 0.0)
        # The board's face is fitted to the scan alone; the path is checked against
        # what lies below the lidar too.
        points = scan_points(seen.scan, seen.scan_front_angle, avoidance.spike_gap)
        self._obstacle = corridor_obstacle(obstacles, distance - avoidance.target_margin,
                                           avoidance, half_width, surface=self._target_surface(points, pose))
        if self._obstacle is None:
            if avoidance.room_gain * room.ahead < self.approach.final_speed:
                # A detour away from what holds it: kept on, as any, a while after it
                # is clear, or turning back to the target would hold it again.
                self._side = -math.copysign(1.0, room.lateral)
                self._detour_heading = wrap_angle(pose.yaw + self._side * self._turn_away(bearing, room))
                self._clear_since = seen.now
            if self._side is not None and seen.now - self._clear_since < avoidance.clear_for_s:
                return wrap_angle(self._detour_heading - pose.yaw)
            self._side = None
            return bearing
        self._clear_since = seen.now
        if self._side is None or self._only_other_side_passes(bearing):
            # Keep to one side until past, or the robot dithers between the two; but a
            # side that passes more than max_detour off the target's bearing cannot be
            # steered for (the detour, held within it, drives at the obstacle: seed 3417
            # held a bag 0.3 m ahead for 10 s with the target 0.5 rad to the other
            # side), so where the other side can be, it is taken.
            self._side = pass_side(self._obstacle, bearing, avoidance.pass_clearance)
        heading = detour_bearing(self._obstacle, self._side, bearing, avoidance.pass_clearance, avoidance.max_detour)
        self._detour_heading = wrap_angle(pose.yaw + heading)
        return heading

    def _turn_away(self, bearing: float, room: Room) -> float:
        """How far to turn towards ``self._side`` from the robot's heading, away from the
        point holding it (``room``): to ``max_detour`` past the target's ``bearing``, and
        at least until the point lies behind the front of the swept circle, by
        ``turn_away_margin``."""
        avoidance = self.avoidance
        behind_front = math.atan2(room.forward, abs(room.lateral))
        return max(self._side * bearing + avoidance.max_detour, behind_front + avoidance.turn_away_margin)

    def _only_other_side_passes(self, bearing: float) -> bool:
        """Whether the obstacle can be passed within ``max_detour`` of ``bearing`` on the
        other side only. Something filling the corridor (a decoy's remembered edge)
        passes on neither, and switching then would turn the robot to and fro."""
        clearance, limit = self.avoidance.pass_clearance, self.avoidance.max_detour
        def passes(side: float) -> bool:
            return abs(passing_bearing(self._obstacle, side, clearance) - bearing) <= limit
        return not passes(self._side) and passes(-self._side)

    def _target_surface(self, points: np.ndarray, pose: Pose2D) -> Surface | None:
        """The face of a tag's board (and of the wall it hangs on) fitted to the scan's
        points around the tag's spot; ``None`` for a tube or when nothing fits."""
        if not isinstance(self.target, TagTarget):
            return None
        spot = pose.to_robot(self._target_point)
        line_up = self.parameters.mission.line_up
        normal = surface_normal(points, spot, line_up.fit_radius, line_up.min_points)
        return None if normal is None else Surface(spot, normal)

    def _no_progress(self, remaining: float, pose: Pose2D, now: float) -> bool:
        """Whether the distance to go has not shrunk by ``progress_min`` within
        ``progress_window_s``. It is measured to where the camera put the target, when
        it did: the lidar's window, swept by a turn or a detour across clutter or a
        wall, reads anything, and one short reading stood as the best for good (seed
        3400: 0.31 m for one tick while the target was 2 m off, and the approach
        failed 10 s later); else by the lidar's range."""
        to_go = remaining
        if self._target_point is not None:
            to_go = math.hypot(self._target_point[0] - pose.x, self._target_point[1] - pose.y) - self.approach.stop_range
        best, since = self._best_remaining
        if to_go < best - self.avoidance.progress_min or abs(remaining) <= 2.0 * self.approach.range_tolerance:
            self._best_remaining = (to_go, now)
            return False
        return now - since > self.avoidance.progress_window_s

    def _held_back(self, seen: BaseObservation) -> bool:
        reversing = seen.last_linear < -self.parameters.mission.safety.moving_speed
        return self._backup_limit.held_back(seen.now, seen.backup_limit, reversing and seen.at_rest)

    def _stuck(self, seen: BaseObservation) -> bool:
        if seen.last_linear <= self.parameters.mission.safety.moving_speed:
            self._progress = None
            return False
        if self._progress is None:
            self._progress = (seen.now, seen.pose)
            return False
        since, where = self._progress
        if math.hypot(seen.pose.x - where.x, seen.pose.y - where.y) > self.avoidance.stuck_distance:
            self._progress = (seen.now, seen.pose)
            return False
        return seen.now - since > self.avoidance.stuck_after_s
