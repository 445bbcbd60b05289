"""A plan given as actions becomes a policy whose plan it is."""
from __future__ import annotations

import pytest

from bt_executor.qtable.plan_policy import policy_following
from bt_executor.qtable.planner import PlanError, check_trained, describe


def test_the_policy_plans_the_given_actions_and_counts_as_trained():
    policy = policy_following([("blue", 1), ("pink", 2), ("green", 3)])
    steps = policy.plan()
    assert describe(steps) == "blue->1, pink->2, green->3"
    check_trained(steps, opt_in="-")


def test_a_re_plan_after_a_surprise_goes_on_along_the_given_plan():
    policy = policy_following([("blue", 1), ("pink", 2), ("green", 3)])
    # Blue already at tag 1 and pink at 2: green to 3 is what the plan says next.
    assert policy.next_action((2, 0, 1)) == ("green", 3)


@pytest.mark.parametrize("actions, problem", [
    ([("red", 1), ("green", 2), ("blue", 3)], r"plan action 1 \(red->1\)"),
    ([("pink", 1), ("green", 1), ("blue", 3)], r"plan action 2 \(green->1\) is not allowed"),
    ([("pink", 1), ("green", 2)], "leaves tubes unplaced"),
    ([], "leaves tubes unplaced"),
    ([("pink", 4), ("green", 2), ("blue", 3)], r"plan action 1 \(pink->4\)"),
])
def test_a_plan_that_cannot_be_driven_is_refused_naming_the_action(actions, problem):
    with pytest.raises(PlanError, match=problem):
        policy_following(actions)
