"""Judging a mission from the simulator's ground truth.

A mission succeeds when every tube stands, out of the gripper, in front of its
goal tag. The tree never reads this; ``mission_sim`` does, in-process and over
DDS alike, from the same tube records (``SimWorld.tube_records``, the ``tubes`` of
``world_sim``'s truth file).
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Optional

from bt_executor.qtable.world_model import COLOURS


def tubes_at_goal(tubes: Mapping[str, Mapping], goal: Mapping[str, int]) -> bool:
    """Whether every tube stands, not held, at its goal tag."""
    return all(tubes[c]["standing"] and not tubes[c]["held"] and tubes[c]["placed_tag"] == goal[c] for c in COLOURS)


def disagreement(tubes: Mapping[str, Mapping], goal: Mapping[str, int]) -> Optional[str]:
    """Says where the tubes are when the world does not show the mission done, else ``None``."""
    if tubes_at_goal(tubes, goal):
        return None
    wrong = [f"{c} {'lies' if not tubes[c]['standing'] else 'stands'} at "
             f"{'tag ' + str(tubes[c]['placed_tag']) if tubes[c]['placed_tag'] else 'no tag'} (goal tag {goal[c]})"
             for c in COLOURS if not (tubes[c]["standing"] and tubes[c]["placed_tag"] == goal[c])]
    return "the tree finished but the world disagrees: " + "; ".join(wrong)
