"""Judge a grasp from the gripper and the camera, watch the tube while carrying it,
and release it at a tag."""
from __future__ import annotations

from dataclasses import replace

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.detections import FrameDetections
from bt_executor.behaviours.gripper_command import CommandGripper, gripper_opening
from bt_executor.behaviours.mission_behaviour import MissionBehaviour
from bt_executor.behaviours.mission_state import MissionState
from bt_executor.behaviours.parameters import Parameters


class VerifyGrasp(MissionBehaviour):
    """Checks that the lifted gripper holds the tube of ``colour``.

    The closed gripper must have stalled on the tube (opening above the holding
    minimum instead of at its closed position), and a frame taken after the lift must
    show a large blob of the colour near the image centre reaching above the horizon
    (a tube still standing on the floor reaches only up to it). On success the
    mission state records the tube as gripped.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        colour: the tube's colour.
    """

    def __init__(self, name: str, parameters: Parameters, colour: str) -> None:
        super().__init__(name=name, reads=(keys.JOINT_STATES, keys.DETECTIONS), writes=(keys.MISSION_STATE,))
        self.parameters = parameters
        self.colour = colour
        self._started = 0.0

    def initialise(self) -> None:
        self._started = self.now()

    def update(self) -> py_trees.common.Status:
        check = self.parameters.mission.gripper
        opening = gripper_opening(self.parameters, self.read(keys.JOINT_STATES))
        if opening is None:
            return self.fail("no gripper reading")
        if opening < check.holding_min_opening:
            return self.fail(f"the gripper closed empty (opening {opening:.4f} m)")
        detections: FrameDetections | None = self.read(keys.DETECTIONS)
        if detections is not None and detections.stamp >= self._started and self._held_in_view(detections):
            state: MissionState = self.read(keys.MISSION_STATE)
            self.write(keys.MISSION_STATE, replace(state, gripped=self.colour))
            self.feedback_message = f"holding the {self.colour} tube"
            return py_trees.common.Status.SUCCESS
        if self.now() - self._started > check.held_check_s:
            return self.fail(f"the {self.colour} tube is not seen in the gripper")
        return py_trees.common.Status.RUNNING

    def _held_in_view(self, detections: FrameDetections) -> bool:
        check = self.parameters.mission.gripper
        horizon = float(detections.camera_matrix[1, 2])
        for tube in detections.tubes:
            if (tube.colour == self.colour and tube.area >= check.held_min_area_px
                    and abs(tube.bearing_rad) <= check.held_max_bearing
                    and horizon - tube.bbox[1] >= check.held_min_rise_px):
                return True
        return False


class HoldGrasp(MissionBehaviour):
    """Holds the just-lifted tube still for ``hold_s`` and fails, with the reason, when
    the gripper closes past the holding minimum meanwhile.

    A grasp that is going to slip tends to do so soon after the lift; held just off
    the floor, a slipping tube lands standing and can be grasped again, where from
    the carry pose it would fall over. On a slip the mission state drops the tube.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        colour: the tube's colour.
    """

    def __init__(self, name: str, parameters: Parameters, colour: str) -> None:
        super().__init__(name=name, reads=(keys.JOINT_STATES,), writes=(keys.MISSION_STATE,))
        self.parameters = parameters
        self.colour = colour
        self._started = 0.0

    def initialise(self) -> None:
        self._started = self.now()

    def update(self) -> py_trees.common.Status:
        check = self.parameters.mission.gripper
        opening = gripper_opening(self.parameters, self.read(keys.JOINT_STATES))
        if opening is None:
            return self.fail("no gripper reading")
        if opening < check.holding_min_opening:
            state: MissionState = self.read(keys.MISSION_STATE)
            self.write(keys.MISSION_STATE, replace(state, gripped=None))
            return self.fail(f"the {self.colour} tube slipped from the gripper")
        held_for = self.now() - self._started
        if held_for >= check.hold_s:
            self.feedback_message = f"the {self.colour} tube held for {check.hold_s:.1f} s"
            return py_trees.common.Status.SUCCESS
        self.feedback_message = f"holding the {self.colour} tube ({held_for:.1f} of {check.hold_s:.1f} s)"
        return py_trees.common.Status.RUNNING


class IsNotFallen(MissionBehaviour):
    """Fails, with the reason, when the camera has seen the ``colour`` tube lying on the
    floor in several frames since it last saw it standing: a fallen tube cannot be
    grasped. Succeeds otherwise.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        colour: the tube's colour.
    """

    def __init__(self, name: str, parameters: Parameters, colour: str) -> None:
        super().__init__(name=name, reads=(keys.WORLD_SIGHTINGS,))
        self.frames = parameters.mission.tubes.fallen_frames
        self.colour = colour

    def update(self) -> py_trees.common.Status:
        sightings = self.read(keys.WORLD_SIGHTINGS)
        if sightings is not None and sightings.seen_fallen(self.colour, self.frames):
            return self.fail(f"the {self.colour} tube lies fallen over on the floor; it cannot be grasped")
        return py_trees.common.Status.SUCCESS


class IsGripping(MissionBehaviour):
    """Condition: succeeds when the grasp of ``colour`` was verified and the gripper
    still stalls on it (so an interrupted pick-up need not start again); fails quietly.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        colour: the tube's colour.
    """

    def __init__(self, name: str, parameters: Parameters, colour: str) -> None:
        super().__init__(name=name, reads=(keys.JOINT_STATES, keys.MISSION_STATE))
        self.parameters = parameters
        self.colour = colour

    def update(self) -> py_trees.common.Status:
        state: MissionState = self.read(keys.MISSION_STATE)
        opening = gripper_opening(self.parameters, self.read(keys.JOINT_STATES))
        gripping = (state.gripped == self.colour and opening is not None
                    and opening >= self.parameters.mission.gripper.holding_min_opening)
        return py_trees.common.Status.SUCCESS if gripping else py_trees.common.Status.FAILURE


class RecordCarrying(MissionBehaviour):
    """Once in the carry pose: records that the robot carries the ``colour`` tube, if
    the gripper still stalls on it; fails with the reason when it slipped out.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        colour: the tube's colour.
    """

    def __init__(self, name: str, parameters: Parameters, colour: str) -> None:
        super().__init__(name=name, reads=(keys.JOINT_STATES,), writes=(keys.MISSION_STATE,))
        self.parameters = parameters
        self.colour = colour

    def update(self) -> py_trees.common.Status:
        state: MissionState = self.read(keys.MISSION_STATE)
        opening = gripper_opening(self.parameters, self.read(keys.JOINT_STATES))
        if opening is None or opening < self.parameters.mission.gripper.holding_min_opening:
            self.write(keys.MISSION_STATE, replace(state, gripped=None))
            return self.fail(f"the {self.colour} tube slipped from the gripper")
        self.write(keys.MISSION_STATE, replace(state, gripped=None, carrying=self.colour))
        self.feedback_message = f"carrying the {self.colour} tube"
        return py_trees.common.Status.SUCCESS


class StillHolding(MissionBehaviour):
    """Condition over a transport: fails when the tube being carried slipped out.

    Succeeds while the robot does not carry ``colour`` (nothing to watch) or the
    gripper still stalls on the tube; when it has closed past the holding minimum,
    the mission state drops the tube and the condition fails with the reason.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        colour: the tube's colour.
    """

    def __init__(self, name: str, parameters: Parameters, colour: str) -> None:
        super().__init__(name=name, reads=(keys.JOINT_STATES,), writes=(keys.MISSION_STATE,))
        self.parameters = parameters
        self.colour = colour

    def update(self) -> py_trees.common.Status:
        state: MissionState = self.read(keys.MISSION_STATE)
        if state.carrying != self.colour:
            return py_trees.common.Status.SUCCESS
        opening = gripper_opening(self.parameters, self.read(keys.JOINT_STATES))
        if opening is None or opening >= self.parameters.mission.gripper.holding_min_opening:
            return py_trees.common.Status.SUCCESS
        self.write(keys.MISSION_STATE, replace(state, carrying=None))
        return self.fail(f"the {self.colour} tube slipped from the gripper")


class ReleaseTube(CommandGripper):
    """Opens the gripper over a tag's spot, first recording in the mission state that
    the tube is no longer carried and is (unverified) at the tag.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        colour: the tube's colour.
        tag: the tag it is set down at.
    """

    def __init__(self, name: str, parameters: Parameters, colour: str, tag: int) -> None:
        super().__init__(name=name, parameters=parameters, goal="open", writes=(keys.MISSION_STATE,))
        self.colour = colour
        self.tag = tag

    def initialise(self) -> None:
        state: MissionState = self.read(keys.MISSION_STATE)
        self.write(keys.MISSION_STATE, replace(state.with_position(self.colour, self.tag, self.now()),
                                               carrying=None, gripped=None))
        super().initialise()
