"""The rows of a mission's timeline, found in the tree by the names its factories give.

A report (in-process, over DDS, on the robot) folds the running chain into spans at
these depths: the action subtrees, their fetch/deliver phases, and the steps within.
"""
from __future__ import annotations

import re

import py_trees

from bt_executor.qtable.world_model import COLOURS

_COLOUR = "(" + "|".join(COLOURS) + ")"
TIMELINE_LEVELS: tuple[re.Pattern[str], ...] = (
    re.compile(rf"^{_COLOUR} to tag \d+$"),
    re.compile(rf"^Fetch the {_COLOUR} tube$"),
    re.compile(r"^Find tag \d+$"),
    re.compile(rf"^Find the {_COLOUR} tube$"),
)


def timeline_depths(root: py_trees.behaviour.Behaviour) -> list[int]:
    """Returns the depth (root = 0) of each timeline level found in the tree, shallowest first."""
    found: dict[int, int] = {}
    for node in root.iterate():
        for level, pattern in enumerate(TIMELINE_LEVELS):
            if level not in found and pattern.match(node.name):
                found[level] = _depth(node)
    return sorted(set(found.values()))


def _depth(node: py_trees.behaviour.Behaviour) -> int:
    depth = 0
    while node.parent is not None:
        node, depth = node.parent, depth + 1
    return depth
