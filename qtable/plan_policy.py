"""A policy that follows a plan given as actions instead of a trained Q-matrix's.

A mission goal may name its actions (``pink->3, green->1, blue->2``); the tree still
needs a policy to re-plan with when the world surprises it. This one values each
given action, from the state the plan reaches it in, at 1 and everything else at 0,
so the greedy plan is the given one and a re-plan goes on along it where it can.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Optional

import numpy as np

from bt_executor.qtable.planner import PlanError
from bt_executor.qtable.policy import Action, Policy
from bt_executor.qtable.world_model import (
    COLOURS, NUM_ACTIONS, NUM_STATES, ORIGIN_STATE, TaskModel, action_index, state_positions,
)


def policy_following(actions: Sequence[Action], task: Optional[TaskModel] = None) -> Policy:
    """Returns a policy whose plan from the origin is ``actions``.

    Args:
        actions: ``(colour, tag)`` in order, e.g. ``[("pink", 3), ("green", 1), ("blue", 2)]``.
        task: the task model the actions must be valid in (default: the course's rules).

    Raises:
        PlanError: naming the first action that is unknown or not allowed where the plan
            reaches it, or saying that the plan leaves a tube unplaced.
    """
    task = task or TaskModel()
    values = np.zeros((NUM_STATES, NUM_ACTIONS))
    state = ORIGIN_STATE
    for number, (colour, tag) in enumerate(actions, start=1):
        if colour not in COLOURS or tag not in (1, 2, 3):
            raise PlanError(f"plan action {number} ({colour}->{tag}): a colour of {', '.join(COLOURS)} "
                            f"and a tag of 1, 2, 3 are needed")
        action = action_index(colour, tag)
        if action not in task.valid_actions[state]:
            raise PlanError(f"plan action {number} ({colour}->{tag}) is not allowed after the ones before it "
                            f"(tubes at {state_positions(state)})")
        values[state, action] = 1.0
        state = int(task.next_state[state, action])
    if task.valid_actions[state]:
        raise PlanError(f"the plan leaves tubes unplaced (tubes at {state_positions(state)}): "
                        f"every tube needs an action")
    return Policy(values, task)


