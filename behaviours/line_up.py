"""Line up in front of a tag's board before approaching it, so the tube is set down
square in front of the tag and the approach does not graze the wall beside it."""
from __future__ import annotations

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.base_motion import BaseMotionBehaviour
from bt_executor.mission.line_up_control import LineUpController
from bt_executor.mission.parameters import Parameters


class LineUpWithTag(BaseMotionBehaviour):
    """Drives to a point in front of tag ``tag_id``'s board, then faces the tag
    (``LineUpController`` decides how, and when no line-up is needed).

    Fails when the tag is not in view to start from, is seen nearly edge-on without
    its board in the scan, the line-up takes too long, or without odometry.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        tag_id: the tag.
    """

    def __init__(self, name: str, parameters: Parameters, tag_id: int) -> None:
        super().__init__(name=name, parameters=parameters, reads=(keys.DETECTIONS,))
        self.controller = LineUpController(parameters=parameters, tag_id=tag_id, latency=self.latency)

    def initialise(self) -> None:
        super().initialise()
        self.controller.reset(self.now())

    def update(self) -> py_trees.common.Status:
        seen = self.observe(detections=True)
        if seen is None:
            return self.fail("no odometry")
        return self.act(self.controller.step(seen))
