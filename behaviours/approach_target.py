"""Approach a target by visual servoing on its bearing, stopping at a lidar range."""
from __future__ import annotations

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.base_motion import BaseMotionBehaviour
from bt_executor.mission.approach_control import ApproachController
from bt_executor.mission.detections import Target
from bt_executor.mission.mission_config import ApproachConfig
from bt_executor.mission.parameters import Parameters


class ApproachTarget(BaseMotionBehaviour):
    """Drives towards ``target`` until the lidar reads ``stop_range`` to it with the
    target centred in the image, the base at rest (``ApproachController`` decides how).

    Fails when the target has been out of view too long, when the base does not move
    although commanded to, or without odometry.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        target: the tube or tag to approach.
        approach: the stop range, speeds and gains for this kind of target.
    """

    def __init__(self, name: str, parameters: Parameters, target: Target, approach: ApproachConfig) -> None:
        super().__init__(name=name, parameters=parameters, reads=(keys.DETECTIONS, keys.HAZARDS), close_approach=True)
        self.controller = ApproachController(parameters=parameters, target=target, approach=approach,
                                             latency=self.latency)

    def initialise(self) -> None:
        super().initialise()
        self.controller.reset(self.now())

    def update(self) -> py_trees.common.Status:
        seen = self.observe(detections=True, hazards=True)
        if seen is None:
            return self.fail("no odometry")
        return self.act(self.controller.step(seen))
