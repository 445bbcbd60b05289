"""Turn to face where a target was last seen, while the arm holds a tube low."""
from __future__ import annotations

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.base_motion import BaseMotionBehaviour
from bt_executor.mission.detections import Target
from bt_executor.mission.face_control import FaceController
from bt_executor.mission.parameters import Parameters
from bt_executor.mission.world_sightings import WorldSightings


class FaceWhereSeen(BaseMotionBehaviour):
    """Turns in place towards where ``target`` was last seen, while the low arm's
    sweep is clear (``FaceController``).

    Always succeeds, stopped: when facing it, when something is within the arm's
    reach, or at once when the target was never seen. It only saves a later search
    its turn; that search finds the target either way.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        target: what to face.
    """

    def __init__(self, name: str, parameters: Parameters, target: Target) -> None:
        super().__init__(name=name, parameters=parameters, reads=(keys.WORLD_SIGHTINGS,))
        self.target = target
        self.controller = FaceController(parameters=parameters, latency=self.latency)

    def initialise(self) -> None:
        super().initialise()
        sightings: WorldSightings | None = self.read(keys.WORLD_SIGHTINGS)
        pose = self.pose_now()
        self.controller.reset(None if sightings is None or pose is None else sightings.heading_to(self.target, pose))

    def update(self) -> py_trees.common.Status:
        seen = self.observe()
        if seen is None:
            self.feedback_message = "no odometry: not turning"
            return py_trees.common.Status.SUCCESS
        return self.act(self.controller.step(seen))
