"""The gripper finger (``gripper_left_joint``) and its GripperCommand goals.

The fingers move at their velocity limit towards the goal; a goal ends as
ros2_controllers' GripperActionController ends it (``check_for_success``, with
``allow_stalling: false``, its default, which ROBOTIS' OMX configuration keeps).
SUCCEEDED as soon as the finger is within the controller's goal tolerance of the
goal's position (the finger goes on to the goal), ABORTED with ``stalled=True``
where the finger stands once it has moved no faster than ``stall_velocity_threshold``
for longer than ``stall_timeout`` since the goal came or it last moved. Closing on a
tube stalls the fingers at the tube's opening, so a grasp ends ABORTED one stall
timeout after the fingers met the tube. A goal that a newer one replaces ends ABORTED
too: the controller marks it cancelled, which an rclpy action server can do only for
a goal whose cancel was requested. Whether a tube is between the fingers is the
world's call (see :mod:`bt_executor.sim.grasp`).
"""
from __future__ import annotations

from dataclasses import dataclass

from bt_executor.motion.controller_rules import GRIPPER_GOAL_TOLERANCE
from bt_executor.sim.config import SimGripperConfig


@dataclass(frozen=True)
class GripperResult:
    """The ``GripperCommand`` action result."""

    position: float
    effort: float
    stalled: bool
    reached_goal: bool


SUCCEEDED, ABORTED = "succeeded", "aborted"


class GripperGoal:
    """One gripper goal as sent (``position`` unclamped, as the controller compares it);
    ``result`` is set when it ends (reached, stalled or preempted)."""

    def __init__(self, position: float, max_effort: float):
        self.position = position
        self.max_effort = max_effort
        self.result: GripperResult | None = None
        self.preempted = False

    @property
    def done(self) -> bool:
        return self.result is not None

    @property
    def status(self) -> str | None:
        """How the action ends: ``SUCCEEDED`` at the goal, ``ABORTED`` on a stall or when
        preempted, ``None`` while it runs."""
        if self.result is None:
            return None
        return ABORTED if self.preempted or self.result.stalled else SUCCEEDED


class GripperModel:
    """Finger position, the active goal and the stall on a held tube.

    Args:
        config: gripper limits and grasp geometry.
    """

    def __init__(self, config: SimGripperConfig):
        self._config = config
        self.position = config.start_position
        self.velocity = 0.0
        self.target = config.start_position
        self.blocked_at: float | None = None
        self.goal: GripperGoal | None = None
        # Seconds the finger has stood still since the goal came or it last moved.
        self._still_s = 0.0

    def command(self, position: float, max_effort: float) -> GripperGoal:
        """Starts a new goal; an unfinished earlier goal ends as preempted.

        Args:
            position: finger opening in m (clamped to the joint limits).
            max_effort: effort limit, reported back when the fingers stall.

        Returns:
            The goal, whose ``result`` appears when it ends.
        """
        if self.goal is not None and not self.goal.done:
            self.goal.preempted = True
            self.goal.result = GripperResult(self.position, 0.0, stalled=False, reached_goal=False)
        self.target = max(self._config.limits.position_min, min(self._config.limits.position_max, float(position)))
        self.goal = GripperGoal(float(position), float(max_effort))
        self._still_s = 0.0
        return self.goal

    def step(self, dt: float) -> None:
        """Moves the fingers towards the target, stopping at ``blocked_at`` if set."""
        target = self.target
        if self.blocked_at is not None and target < self.blocked_at:
            target = self.blocked_at
        limit = self._config.limits.max_velocity * dt
        move = max(-limit, min(limit, target - self.position))
        self.position += move
        self.velocity = move / dt
        self._finish_goal(dt)

    def _finish_goal(self, dt: float) -> None:
        goal = self.goal
        if goal is None or goal.done:
            return
        if abs(goal.position - self.position) < GRIPPER_GOAL_TOLERANCE:
            goal.result = GripperResult(self.position, 0.0, stalled=False, reached_goal=True)
            return
        if abs(self.velocity) > self._config.stall_velocity_threshold:
            self._still_s = 0.0
            return
        self._still_s += dt
        if self._still_s > self._config.stall_timeout:
            goal.result = GripperResult(self.position, goal.max_effort, stalled=True, reached_goal=False)
