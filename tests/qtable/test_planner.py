"""The planner follows the greedy valid action to a terminal state."""
import numpy as np
import pytest

from bt_executor.qtable import planner
from bt_executor.qtable import world_model as wm
from bt_executor.qtable.training import train_offline


@pytest.fixture(scope="session")
def q():
    return train_offline(seed=0).q


def test_plan_from_the_origin_is_the_goal_assignment(q):
    steps = planner.plan(q)
    assert {(s.colour, s.tag) for s in steps} == {("pink", 3), ("green", 1), ("blue", 2)}
    assert steps[-1].state_after == (3, 1, 2)
    assert planner.describe(steps) == "pink->3, green->1, blue->2"


def test_plan_from_a_partly_placed_state_finishes_the_goal(q):
    steps = planner.plan(q, start=(0, 1, 0))
    assert [(s.colour, s.tag) for s in steps] == [("pink", 3), ("blue", 2)]


def test_a_wrongly_placed_object_still_leads_to_a_terminal_state(q):
    steps = planner.plan(q, start=(1, 0, 0))  # no reward is reachable from there
    assert len(steps) == 2 and 0 not in steps[-1].state_after


def test_each_step_carries_its_q_value_and_the_runner_up_s():
    q = np.zeros((64, 9))
    q[0, 2], q[0, 4] = 7.5, 5.0  # pink->3, green->2

    step = planner.greedy_action(q, (0, 0, 0))
    last = planner.greedy_action(q, (3, 1, 0))

    assert (step.q_value, step.runner_up, step.runner_up_q) == (7.5, ("green", 2), 5.0)
    assert step.why == "Q 7.50; runner-up green to tag 2 at Q 5.00"
    assert step.why_record() == {"action": "pink to tag 3", "q": 7.5, "runner_up": "green to tag 2",
                                 "runner_up_q": 5.0}
    assert (last.colour, last.tag, last.runner_up, last.why) == ("blue", 2, None, "Q 0.00; the only valid action")


def test_ties_break_towards_the_lowest_action_number():
    q = np.zeros((64, 9))
    q[0, [4, 2]] = 5.0
    step = planner.greedy_action(q, (0, 0, 0))
    assert step.colour == "pink"
    assert step.why == "Q 5.00; tied with green to tag 2, the lower action number goes first"


def test_a_matrix_preferring_an_invalid_action_never_reaches_a_terminal_state(q):
    bad = q.copy()
    state = wm.state_index((3, 0, 0))
    bad[state, wm.action_index("green", 3)] = 500.0  # tag 3 is taken by pink
    with pytest.raises(planner.PlanError, match=r"in state \(3, 0, 0\) .* green->3 .* never reaches a terminal state"):
        planner.plan(bad)


def test_greedy_action_never_picks_an_invalid_action():
    q = np.zeros((64, 9))
    q[wm.state_index((1, 0, 0)), wm.action_index("green", 1)] = 99.0  # tag 1 is taken
    step = planner.greedy_action(q, (1, 0, 0))
    assert (step.colour, step.tag) != ("green", 1)


@pytest.mark.parametrize("untrained", [np.zeros((64, 9)), np.full((64, 9), -1.0)])
def test_an_untrained_matrix_is_refused_naming_training_and_the_opt_in(untrained):
    steps = planner.plan(untrained)  # a plan exists; its values say nothing

    with pytest.raises(planner.UntrainedQMatrixError, match=r"looks untrained: .*pink->1.*`q_learning --offline "
                                                               r".* give --allow-untrained to run it anyway"):
        planner.check_trained(steps, opt_in="--allow-untrained")


def test_a_trained_matrix_passes_the_check(q):
    planner.check_trained(planner.plan(q), opt_in="--allow-untrained")


def test_terminal_state_has_no_action(q):
    assert planner.greedy_action(q, (3, 1, 2)) is None


@pytest.mark.parametrize("bad", [np.zeros((64, 8)), np.full((64, 9), np.nan)])
def test_a_bad_matrix_is_a_plan_error(bad):
    with pytest.raises(planner.PlanError):
        planner.plan(bad)
