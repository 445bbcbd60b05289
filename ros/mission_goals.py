"""The ExecuteMission action's side of a mission: what a goal asks, what feedback says,
how a mission's end becomes a result.

Modelled on Nav2's NavigateToPose (nav2_msgs/action/NavigateToPose.action: feedback
with the time taken, the time remaining and the number of recoveries; a result with
an error code and message). The node owns the missions; this module only turns
goals, progress and ends into messages and back.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

from builtin_interfaces.msg import Duration
from rclpy.action.server import ServerGoalHandle
from rclpy.task import Future

from bt_executor.qtable.policy import Action
from bt_executor.trees.live_snapshot import PlanStep
from bt_executor_interfaces.action import ExecuteMission

# What the node does with a goal that arrives while a mission runs.
SECOND_GOAL_POLICIES = ("reject", "preempt")
Result = ExecuteMission.Result
Feedback = ExecuteMission.Feedback
_ACTION_STATES = {"pending": Feedback.ACTION_PENDING, "running": Feedback.ACTION_RUNNING,
                  "done": Feedback.ACTION_DONE, "abandoned": Feedback.ACTION_ABANDONED}


class GoalError(ValueError):
    """A goal that cannot be run (no readable Q-matrix, a bad plan); it ends BAD_GOAL."""


@dataclass(frozen=True)
class MissionEnd:
    """How a mission ended.

    Args:
        error_code: one of ``ExecuteMission.Result``'s codes.
        reason: why, in words; empty for a success.
        failing_node: the behaviour the tree failed at, for ``MISSION_FAILED``.
        report_path: where the executor's report was written; empty: nowhere.
    """

    error_code: int
    reason: str = ""
    failing_node: str = ""
    report_path: str = ""


class GoalRun:
    """One accepted goal: its handle, and its mission's end once the node records it.

    The node's callbacks end it; the goal's execute callback awaits the end. rclpy's
    executor resumes a waiting coroutine once per pass over its wait set, so the
    waiting costs nothing while the node's one thread ticks the tree.

    Args:
        handle: the goal's handle.
    """

    def __init__(self, handle: ServerGoalHandle) -> None:
        self.handle = handle
        self.cancel_requested = False
        self._end: Future = Future()

    def end(self, end: MissionEnd) -> None:
        """Records how the goal's mission ended (the first end counts)."""
        if not self._end.done():
            self._end.set_result(end)

    @property
    def ended(self) -> bool:
        """Whether the goal's mission has ended."""
        return self._end.done()

    async def wait(self) -> MissionEnd:
        """Returns how the mission ended, once it has."""
        return await self._end


def goal_actions(goal: ExecuteMission.Goal) -> Optional[list[Action]]:
    """The plan a goal gives as actions, or ``None`` when it gives none.

    Raises:
        GoalError: the colours and tags are not pairs.
    """
    colours, tags = list(goal.plan_colours), [int(tag) for tag in goal.plan_tags]
    if len(colours) != len(tags):
        raise GoalError(f"plan_colours has {len(colours)} entries but plan_tags {len(tags)}: give one tag per colour")
    return list(zip(colours, tags)) or None


def duration(seconds: float) -> Duration:
    """``seconds`` (at least 0) as a ``builtin_interfaces/Duration``."""
    seconds = max(0.0, seconds)
    whole = math.floor(seconds)
    return Duration(sec=int(whole), nanosec=min(999_999_999, int(round((seconds - whole) * 1e9))))


def remaining_estimate(plan: tuple[PlanStep, ...], elapsed_s: float, timeout_s: float) -> float:
    """Seconds the mission may still take: the mean time of the actions done so far
    times the actions left; before any is done, what remains of the timeout (a bound)."""
    done = sum(step.state == "done" for step in plan)
    left = sum(step.state in ("pending", "running") for step in plan)
    if done:
        return elapsed_s / done * left
    return max(0.0, timeout_s - elapsed_s)


def feedback_of(plan: tuple[PlanStep, ...], running: tuple[str, ...], recoveries: list[dict], elapsed_s: float,
                timeout_s: float, operator_request: str = "") -> ExecuteMission.Feedback:
    """The feedback for a mission's progress.

    Args:
        plan: each action's state and why it was planned (``MissionHost.plan_progress``).
        running: the running chain, root first.
        recoveries: the recoveries and safety stops so far (``MissionRecords.as_report``),
            each with the condition that fired it.
        elapsed_s: the mission's time so far, on the node's clock.
        timeout_s: the mission's timeout.
        operator_request: the open operator request, in words; empty: none.
    """
    return Feedback(
        plan=[step.action for step in plan], action_states=[_ACTION_STATES[step.state] for step in plan],
        plan_why=[step.why for step in plan], operator_request=operator_request,
        running_path=" > ".join(running),
        recoveries=[f"{entry['kind']} for {entry['step']}: {entry['cause']}" for entry in recoveries],
        number_of_recoveries=len(recoveries), elapsed=duration(elapsed_s),
        estimated_time_remaining=duration(remaining_estimate(plan, elapsed_s, timeout_s)))


def result_of(end: MissionEnd) -> ExecuteMission.Result:
    """The goal's result for how its mission ended."""
    return Result(success=end.error_code == Result.NONE, error_code=end.error_code, failing_node=end.failing_node,
                  error_msg=end.reason, report_path=end.report_path)
