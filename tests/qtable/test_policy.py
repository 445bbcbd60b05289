"""A policy plans and re-plans with its Q-matrix and the task model it was trained on."""
import numpy as np
import pytest

from bt_executor.qtable import world_model as wm
from bt_executor.qtable.planner import PlanError
from bt_executor.qtable.policy import Policy
from bt_executor.qtable.training import train_offline


@pytest.fixture(scope="session")
def q():
    return train_offline(seed=0).q


def test_the_next_action_leaves_out_tubes_given_up_on(q):
    policy = Policy(q)
    assert policy.next_action((0, 0, 0)) == ("pink", 3)
    assert policy.next_action((0, 0, 0), frozenset({"pink"})) == ("green", 1)
    assert policy.next_action((0, 1, 2), frozenset({"pink"})) is None


def test_the_plan_is_the_planners_for_the_same_matrix(q):
    assert [(s.colour, s.tag) for s in Policy(q).plan()] == [("pink", 3), ("green", 1), ("blue", 2)]


def test_a_course_task_model_that_forbids_an_action_steers_the_policy_away_from_it(q):
    pink_to_3 = next(a for a in range(wm.NUM_ACTIONS) if wm.action_of(a) == (0, 3))
    matrix = wm.build_action_matrix().copy()
    start = wm.state_index((0, 0, 0))
    matrix[start][matrix[start] == pink_to_3] = -1
    policy = Policy(q, wm.TaskModel(matrix))

    assert policy.next_action((0, 0, 0)) != ("pink", 3)
    assert policy.plan()[0].colour != "pink" or policy.plan()[0].tag != 3


def test_a_matrix_of_the_wrong_shape_is_refused_when_the_policy_is_made():
    with pytest.raises(PlanError, match="64x9"):
        Policy(np.zeros((9, 64)))
