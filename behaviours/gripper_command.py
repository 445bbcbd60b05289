"""Open or close the gripper and wait until it has moved or stalled."""
from __future__ import annotations

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.mission_behaviour import MissionBehaviour
from bt_executor.mission.parameters import Parameters
from bt_executor.motion.gripper_motion import plan_gripper_motion
from bt_executor.robot.types import JointStates


def gripper_opening(parameters: Parameters, joint_states: JointStates | None) -> float | None:
    """The gripper's measured opening in metres, or ``None`` without a reading."""
    if joint_states is None:
        return None
    return joint_states.positions.get(parameters.arm.gripper.joint)


def gripper_is_open(parameters: Parameters, joint_states: JointStates | None, unread: bool = True) -> bool:
    """Whether the gripper reads open, to the mission's tolerance; ``unread`` without a reading."""
    opening = gripper_opening(parameters, joint_states)
    if opening is None:
        return unread
    return opening >= parameters.arm.gripper.open - parameters.mission.gripper.position_tolerance


class IsGripperOpen(MissionBehaviour):
    """Condition: succeeds when the gripper reads open, so it holds nothing, whatever
    the mission believes; fails quietly while it is closed (on a tube or on nothing)
    or unread.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
    """

    def __init__(self, name: str, parameters: Parameters) -> None:
        super().__init__(name=name, reads=(keys.JOINT_STATES,))
        self.parameters = parameters

    def update(self) -> py_trees.common.Status:
        opened = gripper_is_open(self.parameters, self.read(keys.JOINT_STATES), unread=False)
        return py_trees.common.Status.SUCCESS if opened else py_trees.common.Status.FAILURE


class CommandGripper(MissionBehaviour):
    """Sends one gripper goal (``open`` or ``close`` of ``arm.yaml``) and waits.

    Succeeds when the opening reaches the goal, or when the gripper has stopped
    moving after the time ruckig says the motion takes (closing on a tube stalls it;
    whether it holds the tube is for ``VerifyGrasp`` to judge). Opening fails when
    the goal is not reached within that time plus a margin. A close that ends
    writes when it did, from which ``HoldGrasp`` counts.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        goal: ``"open"`` or ``"close"``.
    """

    def __init__(self, name: str, parameters: Parameters, goal: str, writes: tuple[str, ...] = ()) -> None:
        if goal not in ("open", "close"):
            raise ValueError(f"gripper goal must be 'open' or 'close', not {goal!r}")
        closes = (keys.GRIPPER_CLOSED_AT,) if goal == "close" else ()
        super().__init__(name=name, reads=(keys.JOINT_STATES,), writes=(*writes, *closes), needs_robot=True)
        self.parameters = parameters
        self.goal = goal
        gripper = parameters.arm.gripper
        self.target = gripper.open if goal == "open" else gripper.close
        self._expected_end = 0.0
        self._deadline = 0.0
        self._previous: tuple[float, float] | None = None

    def initialise(self) -> None:
        gripper = self.parameters.arm.gripper
        now = self.now()
        start = gripper_opening(self.parameters, self.read(keys.JOINT_STATES))
        start = self.target if start is None else min(max(start, gripper.position_min), gripper.position_max)
        duration = plan_gripper_motion(self.parameters.arm, start, self.target).duration
        self.robot.send_gripper(self.target, gripper.max_effort)
        self._expected_end = now + duration
        self._deadline = self._expected_end + self.parameters.mission.gripper.timeout_margin_s
        self._previous = None

    def update(self) -> py_trees.common.Status:
        joint_states: JointStates | None = self.read(keys.JOINT_STATES)
        opening = gripper_opening(self.parameters, joint_states)
        now = self.now()
        if opening is not None and abs(opening - self.target) <= self.parameters.mission.gripper.position_tolerance:
            self.feedback_message = f"{self.goal}ed at {opening:.4f} m"
            return self._done(now)
        still = False
        if opening is not None and joint_states is not None:
            if self._previous is not None and joint_states.stamp != self._previous[0]:
                still = abs(opening - self._previous[1]) < self.parameters.mission.gripper.still_change
            if self._previous is None or joint_states.stamp != self._previous[0]:
                self._previous = (joint_states.stamp, opening)
        if self.goal == "close" and now >= self._expected_end and still:
            self.feedback_message = f"stopped closing at {opening:.4f} m"
            return self._done(now)
        if now > self._deadline:
            if self.goal == "close":
                return self._done(now)
            return self.fail(f"the gripper did not open (opening {opening} m)")
        return py_trees.common.Status.RUNNING

    def _done(self, now: float) -> py_trees.common.Status:
        if self.goal == "close":
            self.write(keys.GRIPPER_CLOSED_AT, now)
        return py_trees.common.Status.SUCCESS
