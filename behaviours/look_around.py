"""Turn in place until a target (a tube of a colour, a tag) is in view."""
from __future__ import annotations

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.base_motion import BaseMotionBehaviour
from bt_executor.mission.detections import FrameDetections, Target, sight_target
from bt_executor.mission.parameters import Parameters
from bt_executor.mission.world_sightings import WorldSightings
from bt_executor.robot.pose_history import wrap_angle

# Places looked from that the arena search keeps: more than it could ever move between.
_LOOKED_FROM_KEPT = 64


class LookAround(BaseMotionBehaviour):
    """Turns in place until ``target`` shows in a few frames in a row.

    Turns towards where the target was last seen, if it was, else counter-clockwise.
    Succeeds (stopped) once the target is in view; fails after a full turn without it.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        target: what to look for.
    """

    def __init__(self, name: str, parameters: Parameters, target: Target) -> None:
        super().__init__(name=name, parameters=parameters, reads=(keys.DETECTIONS, keys.WORLD_SIGHTINGS),
                         writes=(keys.LOOKED_FROM,))
        self.target = target
        self.search = parameters.mission.search
        self._direction = 1.0
        self._turned = 0.0
        self._last_yaw: float | None = None
        self._frames_in_view = 0
        self._last_frame: float | None = None

    def initialise(self) -> None:
        super().initialise()
        self._turned = 0.0
        self._frames_in_view = 0
        self._last_frame = None
        pose = self.pose_now()
        self._last_yaw = None if pose is None else pose.yaw
        self._direction = self._direction_to_last_sighting()
        if pose is not None:
            looked_from = self.read(keys.LOOKED_FROM) or ()
            self.write(keys.LOOKED_FROM, (*looked_from[-(_LOOKED_FROM_KEPT - 1):], (pose.x, pose.y)))

    def update(self) -> py_trees.common.Status:
        detections: FrameDetections | None = self.read(keys.DETECTIONS)
        if detections is None:
            # Turning before the first frame would be turning blind.
            self.stop_base()
            self.feedback_message = "waiting for the first camera frame"
            return py_trees.common.Status.RUNNING
        if detections.stamp != self._last_frame:
            self._last_frame = detections.stamp
            seen = sight_target(detections, self.target, self.parameters.mission.tubes) is not None
            self._frames_in_view = self._frames_in_view + 1 if seen else 0
        if self._frames_in_view >= self.search.confirm_frames:
            self.stop_base()
            self.feedback_message = f"{self.target.describe()} in view"
            return py_trees.common.Status.SUCCESS
        pose = self.pose_now()
        if pose is not None:
            if self._last_yaw is not None:
                self._turned += abs(wrap_angle(pose.yaw - self._last_yaw))
            self._last_yaw = pose.yaw
        if self._turned >= self.search.turn_angle:
            return self.fail(f"{self.target.describe()} not seen in a full turn")
        # Turn slowly while the target is glimpsed, so it is not lost past the edge.
        speed = self.search.turn_speed * (self.search.glimpse_turn_fraction if self._frames_in_view else 1.0)
        self.drive(0.0, self._direction * speed)
        self.feedback_message = f"looking for {self.target.describe()}, turned {self._turned:.1f} rad"
        return py_trees.common.Status.RUNNING

    def _direction_to_last_sighting(self) -> float:
        sightings: WorldSightings | None = self.read(keys.WORLD_SIGHTINGS)
        pose = self.pose_now()
        heading = None if sightings is None or pose is None else sightings.heading_to(self.target, pose)
        if heading is None:
            return 1.0
        return 1.0 if wrap_angle(heading - pose.yaw) >= 0.0 else -1.0
