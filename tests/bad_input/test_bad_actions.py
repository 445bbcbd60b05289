"""An action naming an unknown colour, or tag id 0 or 4, is refused with a message naming
it: by the tree factories before a robot is driven, and by the reward simulator, which
records nothing for it.
"""
import pytest

from bt_executor.mission.parameters import load_parameters
from bt_executor.qtable.planner import PlannedAction
from bt_executor.qtable.policy import Policy
from bt_executor.ros.reward_simulator_node import CourseRewardWorld
from bt_executor.trees.action_subtree import create_action_subtree
from bt_executor.trees.mission_tree import create_mission_tree

BAD_ACTIONS = [(("purple", 3), "purple"), (("pink", 0), "tag 0"), (("pink", 4), "tag 4")]


@pytest.mark.parametrize("action, named", BAD_ACTIONS)
def test_the_action_subtree_refuses_a_bad_action(trained_q, action, named):
    with pytest.raises(ValueError, match=named):
        create_action_subtree(load_parameters(), Policy(trained_q), action)


@pytest.mark.parametrize("action, named", BAD_ACTIONS)
def test_the_mission_tree_refuses_a_plan_with_a_bad_action(trained_q, robots, action, named):
    step = PlannedAction(colour=action[0], tag=action[1], state_before=(0, 0, 0), state_after=(0, 0, 0),
                         q_value=1.0)
    with pytest.raises(ValueError, match=named):
        create_mission_tree(load_parameters(), Policy(trained_q), [step])
    assert robots == []


def test_the_reward_simulator_refuses_an_unknown_colour_and_records_nothing():
    world = CourseRewardWorld()
    world.apply("pink", 3)

    with pytest.raises(ValueError, match="unknown colour 'purple'; expected one of pink, green, blue"):
        world.apply("purple", 1)

    assert world.positions == [3, 0, 0]


@pytest.mark.parametrize("tag", [0, 4])
def test_the_reward_simulator_refuses_a_tag_that_is_not_1_2_or_3(tag):
    world = CourseRewardWorld()

    with pytest.raises(ValueError, match=f"tag {tag}"):
        world.apply("green", tag)

    assert world.positions == [0, 0, 0]
