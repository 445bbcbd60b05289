"""What a goal asks, what feedback says and how a mission's end becomes a result."""
from __future__ import annotations

import pytest

from bt_executor.ros.mission_goals import (
    GoalError, MissionEnd, duration, feedback_of, goal_actions, remaining_estimate, result_of,
)
from bt_executor.trees.live_snapshot import PlanStep
from bt_executor_interfaces.action import ExecuteMission

Feedback, Result = ExecuteMission.Feedback, ExecuteMission.Result
PLAN = (PlanStep("pink to tag 3", "done", why="Q 81.00; runner-up green to tag 1 at Q 72.90"),
        PlanStep("green to tag 1", "running", "start 1"), PlanStep("blue to tag 2", "pending"))


def test_a_goal_gives_its_plan_as_pairs_or_none_and_mismatched_lists_are_refused():
    assert goal_actions(ExecuteMission.Goal()) is None
    assert goal_actions(ExecuteMission.Goal(plan_colours=["blue", "pink"], plan_tags=[1, 2])) == [("blue", 1),
                                                                                                   ("pink", 2)]
    with pytest.raises(GoalError, match="plan_colours has 2 entries but plan_tags 1"):
        goal_actions(ExecuteMission.Goal(plan_colours=["blue", "pink"], plan_tags=[1]))


def test_the_estimate_is_the_mean_time_of_the_done_actions_times_those_left_else_the_timeout_left():
    assert remaining_estimate(PLAN, elapsed_s=60.0, timeout_s=900.0) == pytest.approx(120.0)
    nothing_done = tuple(PlanStep(step.action, "pending") for step in PLAN)
    assert remaining_estimate(nothing_done, elapsed_s=100.0, timeout_s=900.0) == pytest.approx(800.0)
    assert remaining_estimate(nothing_done, elapsed_s=950.0, timeout_s=900.0) == 0.0


def test_feedback_carries_the_plan_states_the_running_chain_and_the_recoveries():
    recoveries = [{"kind": "re-grasp", "step": "Grasp green", "time": 40.0, "cause": "the tube slipped"}]
    feedback = feedback_of(PLAN, ("Mission", "green", "Grasp green"), recoveries, elapsed_s=61.25, timeout_s=900.0)
    assert list(feedback.action_states) == [Feedback.ACTION_DONE, Feedback.ACTION_RUNNING, Feedback.ACTION_PENDING]
    assert feedback.running_path == "Mission > green > Grasp green"
    assert list(feedback.recoveries) == ["re-grasp for Grasp green: the tube slipped"]
    assert feedback.number_of_recoveries == 1
    assert (feedback.elapsed.sec, feedback.elapsed.nanosec) == (61, 250_000_000)
    assert duration(-3.0).sec == 0


def test_only_a_success_is_successful():
    assert result_of(MissionEnd(Result.NONE, report_path="/tmp/r.json")).success
    failed = result_of(MissionEnd(Result.MISSION_FAILED, "grasp failed", "Grasp green"))
    assert (failed.success, failed.error_code, failed.failing_node, failed.error_msg) == (
        False, Result.MISSION_FAILED, "Grasp green", "grasp failed")


def test_feedback_says_why_each_step_was_planned_and_which_request_is_open():
    feedback = feedback_of(PLAN, ("Mission",), [], elapsed_s=1.0, timeout_s=900.0,
                           operator_request="#1 fallen: stand the pink tube upright where it lies (not seen)")
    assert list(feedback.plan_why) == ["Q 81.00; runner-up green to tag 1 at Q 72.90", "", ""]
    assert feedback.operator_request == "#1 fallen: stand the pink tube upright where it lies (not seen)"
    assert feedback_of(PLAN, ("Mission",), [], elapsed_s=1.0, timeout_s=900.0).operator_request == ""
