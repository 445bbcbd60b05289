"""Tree pictures collapse subtrees by py_trees' blackbox levels, which the subtree
factories set: an overview of the mission, and one picture per kind of subtree."""
import numpy as np
import py_trees

from bt_executor.qtable.policy import Policy
from bt_executor.trees.action_subtree import create_action_subtree
from bt_executor.trees.rendering import subtree_kinds, tree_graph, tree_pictures

BlackBoxLevel = py_trees.common.BlackBoxLevel


def _labels(graph):
    return [node.get_label().strip('"').replace("\\n", " ") for node in graph.get_nodes()
            if node.get_name() not in ("graph", "node", "edge")]


def test_each_kind_of_subtree_is_found_once_with_the_level_its_factory_set(parameters):
    action = create_action_subtree(parameters, Policy(np.zeros((64, 9))), ("pink", 3))

    kinds = subtree_kinds(action)

    assert {kind: (subtree.name, subtree.blackbox_level) for kind, subtree in kinds.items()} == {
        "fetch": ("Fetch the pink tube", BlackBoxLevel.COMPONENT),
        "find": ("Find the pink tube", BlackBoxLevel.DETAIL),
        "grasp": ("Grasp the pink tube", BlackBoxLevel.DETAIL),
        "deliver": ("Deliver while holding the pink tube", BlackBoxLevel.COMPONENT),
    }
    assert action.blackbox_level == BlackBoxLevel.BIG_PICTURE


def test_a_subtree_picture_draws_its_own_behaviours_and_collapses_the_ones_inside(parameters):
    action = create_action_subtree(parameters, Policy(np.zeros((64, 9))), ("pink", 3))

    pictures = tree_pictures(action, level="subtrees", name="tree")

    assert sorted(pictures) == ["tree", "tree_deliver", "tree_fetch", "tree_find", "tree_grasp"]
    deliver = _labels(pictures["tree_deliver"])
    assert "Line up in front of tag 3" in deliver and "Look around for tag 3" not in deliver
    [find_box] = [label for label in deliver if label.startswith("Find tag 3")]
    # Look (and its timeout), two vantage moves, back up and turn (three), and the arena
    # search: its selector and, per spot, a sequence of a move and a timed look.
    spots = parameters.mission.search.arena_spots
    assert find_box.endswith(f"[{8 + 4 * spots} behaviours: see tree_find]")
    assert "Look around for tag 3" in _labels(tree_graph(action))  # the full picture has every behaviour


def test_the_full_picture_names_every_behaviour_once(parameters):
    action = create_action_subtree(parameters, Policy(np.zeros((64, 9))), ("green", 1))

    graph = tree_pictures(action, level="full")["mission_tree"]

    assert len(_labels(graph)) == sum(1 for _ in action.iterate())
    assert not [label for label in _labels(graph) if "behaviours: see" in label]
