"""Judge a grasp from the gripper and the camera, watch the tube while carrying it,
and release it at a tag."""
from __future__ import annotations

from dataclasses import replace

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.gripper_command import CommandGripper, gripper_opening
from bt_executor.behaviours.mission_behaviour import MissionBehaviour
from bt_executor.mission.detections import FrameDetections
from bt_executor.mission.mission_state import MissionState
from bt_executor.mission.parameters import Parameters
from bt_executor.perception.colour_blobs import TubeDetection


class TubeInGripperCheck(MissionBehaviour):
    """The base of the checks on the tube of ``colour`` in the gripper: when the check
    started, the gripper's opening, whether it stalls on the tube, and dropping the tube
    from the mission state.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        colour: the tube's colour.
        reads: blackboard keys read besides the joint states.
        writes_state: False for a condition that only reads the mission state.
    """

    def __init__(self, name: str, parameters: Parameters, colour: str, reads: tuple[str, ...] = (),
                 writes_state: bool = True) -> None:
        state = ((), (keys.MISSION_STATE,)) if writes_state else ((keys.MISSION_STATE,), ())
        super().__init__(name=name, reads=(keys.JOINT_STATES, *reads, *state[0]), writes=state[1])
        self.parameters = parameters
        self.colour = colour
        self.started = 0.0

    def initialise(self) -> None:
        self.started = self.now()

    def opening(self) -> float | None:
        """The gripper's measured opening in metres, or ``None`` without a reading."""
        return gripper_opening(self.parameters, self.read(keys.JOINT_STATES))

    def stalls_on_tube(self, opening: float | None) -> bool:
        """Whether ``opening`` is that of fingers stopped by a tube (not closed past it)."""
        return opening is not None and opening >= self.parameters.mission.gripper.holding_min_opening

    def state(self) -> MissionState:
        """The mission state."""
        return self.read(keys.MISSION_STATE)

    def slipped(self, **dropped: None) -> py_trees.common.Status:
        """Fails with "slipped from the gripper", the mission state's ``dropped`` fields cleared.

        Args:
            dropped: the fields to clear (``gripped=None``, ``carrying=None``).
        """
        self.write(keys.MISSION_STATE, replace(self.state(), **dropped))
        return self.fail(f"the {self.colour} tube slipped from the gripper")


def _tube_in_gripper(parameters: Parameters, colour: str, detections: FrameDetections) -> list[TubeDetection]:
    """The blobs of ``colour`` large and central enough to be the tube in the gripper."""
    check = parameters.mission.gripper
    return [tube for tube in detections.tubes
            if tube.colour == colour and tube.area >= check.held_min_area_px
            and abs(tube.bearing_rad) <= check.held_max_bearing]


class NoteGraspView(MissionBehaviour):
    """Notes where the top of the ``colour`` tube in the closed gripper shows in the
    newest frame, before the lift, for ``VerifyGrasp`` to see it rise; notes nothing
    (``None``) when it is not in view. Always succeeds.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        colour: the tube's colour.
    """

    def __init__(self, name: str, parameters: Parameters, colour: str) -> None:
        super().__init__(name=name, reads=(keys.DETECTIONS,), writes=(keys.GRASP_VIEW,))
        self.parameters = parameters
        self.colour = colour

    def update(self) -> py_trees.common.Status:
        detections: FrameDetections | None = self.read(keys.DETECTIONS)
        tubes = [] if detections is None else _tube_in_gripper(self.parameters, self.colour, detections)
        top = min((tube.bbox[1] for tube in tubes), default=None)
        self.write(keys.GRASP_VIEW, top)
        self.feedback_message = (f"the {self.colour} tube is not in view" if top is None
                                 else f"the {self.colour} tube's top at row {top}")
        return py_trees.common.Status.SUCCESS


class VerifyGrasp(TubeInGripperCheck):
    """Checks that the lifted gripper holds the tube of ``colour``.

    The closed gripper must have stalled on the tube (opening above the holding
    minimum instead of at its closed position), and a frame taken after the lift must
    show a large blob of the colour near the image centre whose top rose with the
    lift: by ``held_min_lift_px`` from where ``NoteGraspView`` saw it before the
    lift, or, without that view, to ``held_min_rise_px`` above the horizon (a tube
    still standing on the floor reaches only up to it when the tube is as tall as
    the camera is high and the camera level; a shorter tube or a camera pitched up
    leaves even a lifted tube below it, which the rise from before sees through).
    On success the mission state records the tube as gripped.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        colour: the tube's colour.
    """

    def __init__(self, name: str, parameters: Parameters, colour: str) -> None:
        super().__init__(name=name, parameters=parameters, colour=colour, reads=(keys.DETECTIONS, keys.GRASP_VIEW))
        self.top_before: int | None = None

    def initialise(self) -> None:
        super().initialise()
        self.top_before = self.read(keys.GRASP_VIEW)

    def update(self) -> py_trees.common.Status:
        opening = self.opening()
        if opening is None:
            return self.fail("no gripper reading")
        if not self.stalls_on_tube(opening):
            return self.fail(f"the gripper closed empty (opening {opening:.4f} m)")
        detections: FrameDetections | None = self.read(keys.DETECTIONS)
        if detections is not None and detections.stamp >= self.started and self._held_in_view(detections):
            self.write(keys.MISSION_STATE, replace(self.state(), gripped=self.colour))
            self.feedback_message = f"holding the {self.colour} tube"
            return py_trees.common.Status.SUCCESS
        if self.now() - self.started > self.parameters.mission.gripper.held_check_s:
            return self.fail(f"the {self.colour} tube is not seen in the gripper")
        return py_trees.common.Status.RUNNING

    def _held_in_view(self, detections: FrameDetections) -> bool:
        check = self.parameters.mission.gripper
        horizon = float(detections.camera_matrix[1, 2])
        for tube in _tube_in_gripper(self.parameters, self.colour, detections):
            if self.top_before is not None:
                if self.top_before - tube.bbox[1] >= check.held_min_lift_px:
                    return True
            elif horizon - tube.bbox[1] >= check.held_min_rise_px:
                return True
        return False


class HoldGrasp(TubeInGripperCheck):
    """Holds the just-lifted tube still until ``hold_s`` after the gripper closed on it
    and fails, with the reason, when the gripper closes past the holding minimum
    meanwhile.

    A grasp that is going to slip tends to do so soon after closing; held just off
    the floor, a slipping tube lands standing and can be grasped again, where from
    the carry pose it would fall over. The lift and the check already held it that
    low, so they count (without a close on record, the hold counts from its own
    start). On a slip the mission state drops the tube.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        colour: the tube's colour.
    """

    def __init__(self, name: str, parameters: Parameters, colour: str) -> None:
        super().__init__(name=name, parameters=parameters, colour=colour, reads=(keys.GRIPPER_CLOSED_AT,))
        self.since = 0.0

    def initialise(self) -> None:
        super().initialise()
        closed_at = self.read(keys.GRIPPER_CLOSED_AT)
        self.since = self.started if closed_at is None else min(closed_at, self.started)

    def update(self) -> py_trees.common.Status:
        opening = self.opening()
        if opening is None:
            return self.fail("no gripper reading")
        if not self.stalls_on_tube(opening):
            return self.slipped(gripped=None)
        hold_s = self.parameters.mission.gripper.hold_s
        held_for = self.now() - self.since
        if held_for >= hold_s:
            self.feedback_message = f"the {self.colour} tube held for {hold_s:.1f} s"
            return py_trees.common.Status.SUCCESS
        self.feedback_message = f"holding the {self.colour} tube ({held_for:.1f} of {hold_s:.1f} s)"
        return py_trees.common.Status.RUNNING


class IsNotFallen(MissionBehaviour):
    """Fails, with the reason, when the camera has seen the ``colour`` tube lying on the
    floor in several frames since it last saw it standing: a fallen tube cannot be
    grasped. Succeeds otherwise.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        colour: the tube's colour.
        unconfirmed: also fail on a lying blob of the colour when its tube was never
            seen standing (a tube knocked over before the start, or a decoy): where a
            person is asked, they can tell which, where without one the tube would be
            given up on for a decoy.
    """

    def __init__(self, name: str, parameters: Parameters, colour: str, unconfirmed: bool = False) -> None:
        super().__init__(name=name, reads=(keys.WORLD_SIGHTINGS,))
        self.frames = parameters.mission.tubes.fallen_frames
        self.colour = colour
        self.unconfirmed = unconfirmed

    def update(self) -> py_trees.common.Status:
        sightings = self.read(keys.WORLD_SIGHTINGS)
        if sightings is not None and sightings.seen_fallen(self.colour, self.frames, self.unconfirmed):
            return self.fail(f"the {self.colour} tube lies fallen over on the floor; it cannot be grasped")
        return py_trees.common.Status.SUCCESS


class IsGripping(TubeInGripperCheck):
    """Condition: succeeds when the grasp of ``colour`` was verified and the gripper
    still stalls on it (so an interrupted pick-up need not start again); fails quietly.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        colour: the tube's colour.
    """

    def __init__(self, name: str, parameters: Parameters, colour: str) -> None:
        super().__init__(name=name, parameters=parameters, colour=colour, writes_state=False)

    def update(self) -> py_trees.common.Status:
        gripping = self.state().gripped == self.colour and self.stalls_on_tube(self.opening())
        return py_trees.common.Status.SUCCESS if gripping else py_trees.common.Status.FAILURE


class RecordCarrying(TubeInGripperCheck):
    """Once in the carry pose: records that the robot carries the ``colour`` tube, if
    the gripper still stalls on it; fails with the reason when it slipped out.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        colour: the tube's colour.
    """

    def update(self) -> py_trees.common.Status:
        if not self.stalls_on_tube(self.opening()):
            return self.slipped(gripped=None)
        self.write(keys.MISSION_STATE, replace(self.state(), gripped=None, carrying=self.colour))
        self.feedback_message = f"carrying the {self.colour} tube"
        return py_trees.common.Status.SUCCESS


class StillHolding(TubeInGripperCheck):
    """Condition over a transport: fails when the tube being carried slipped out.

    Succeeds while the robot does not carry ``colour`` (nothing to watch) or the
    gripper still stalls on the tube (a missing reading is the safety guard's to
    judge); when it has closed past the holding minimum, the mission state drops the
    tube and the condition fails with the reason.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        colour: the tube's colour.
    """

    def update(self) -> py_trees.common.Status:
        if self.state().carrying != self.colour:
            return py_trees.common.Status.SUCCESS
        opening = self.opening()
        if opening is None or self.stalls_on_tube(opening):
            return py_trees.common.Status.SUCCESS
        return self.slipped(carrying=None)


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
