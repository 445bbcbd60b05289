"""After a release: look at the tag and confirm the tube stands in front of it."""
from __future__ import annotations

from dataclasses import replace

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.base_motion import BaseMotionBehaviour
from bt_executor.mission.detections import FrameDetections, tag_by_id
from bt_executor.mission.mission_state import MissionState
from bt_executor.mission.parameters import Parameters
from bt_executor.mission.world_sightings import WorldSightings
from bt_executor.robot.pose_history import wrap_angle


class VerifyPlacement(BaseMotionBehaviour):
    """Confirms with the camera that the ``colour`` tube stands at tag ``tag``.

    Holds still while the tag is in view; otherwise sweeps left and right up to the
    verify angle to bring it back. Succeeds once the camera's memory has the tube
    standing at the tag since the release, and marks the placement verified; fails
    when the tag box is seen without it, or the sweep ends without a verdict.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        colour: the tube's colour.
        tag: the tag it was set down at.
    """

    def __init__(self, name: str, parameters: Parameters, colour: str, tag: int) -> None:
        super().__init__(name=name, parameters=parameters, reads=(keys.DETECTIONS, keys.WORLD_SIGHTINGS),
                         writes=(keys.MISSION_STATE,))
        self.colour = colour
        self.tag = tag
        self._start_yaw: float | None = None
        self._sweep = 1.0
        self._started = 0.0

    def initialise(self) -> None:
        super().initialise()
        pose = self.pose_now()
        self._start_yaw = None if pose is None else pose.yaw
        self._sweep = 1.0
        self._started = self.now()

    def update(self) -> py_trees.common.Status:
        state: MissionState = self.read(keys.MISSION_STATE)
        sightings: WorldSightings = self.read(keys.WORLD_SIGHTINGS)
        since = state.changed_since(self.colour)
        if sightings.seen_at(self.colour, self.tag, since):
            self.stop_base()
            self.write(keys.MISSION_STATE, replace(state, verified=state.verified | {self.colour}))
            self.feedback_message = f"the {self.colour} tube stands at tag {self.tag}"
            return py_trees.common.Status.SUCCESS
        if sightings.gone_from(self.colour, self.tag, since):
            return self.fail(f"tag {self.tag} is seen without the {self.colour} tube")
        if self.now() - self._started > self.parameters.mission.place.verify_s:
            return self.fail(f"could not see whether the {self.colour} tube stands at tag {self.tag}")
        detections: FrameDetections | None = self.read(keys.DETECTIONS)
        pose = self.pose_now()
        if (detections is not None and tag_by_id(detections, self.tag) is not None) or pose is None:
            self.drive(0.0, 0.0)
            return py_trees.common.Status.RUNNING
        if self._start_yaw is None:
            self._start_yaw = pose.yaw
        turned = wrap_angle(pose.yaw - self._start_yaw)
        limit = self.parameters.mission.place.verify_turn_angle
        if self._sweep > 0 and turned >= limit:
            self._sweep = -1.0
        elif self._sweep < 0 and turned <= -limit:
            return self.fail(f"tag {self.tag} is out of view")
        place = self.parameters.mission.place
        self.drive(0.0, self._sweep * place.verify_turn_fraction * self.parameters.mission.search.turn_speed)
        return py_trees.common.Status.RUNNING
