"""A policy: a trained Q-matrix with the task model it was trained on.

The tree plans and re-plans with one of these, so a course's own matrices folder,
which the trainer honours, is honoured by the executor too.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from bt_executor.qtable.planner import PlannedAction, checked_q_matrix, greedy_action, plan
from bt_executor.qtable.world_model import COLOURS, Positions, TaskModel, action_of, state_index

# An action as the mission speaks of it: move ``colour`` to ``tag``.
Action = tuple[str, int]


class Policy:
    """What the Q-matrix says to do, from any positions of the tubes.

    Args:
        q_matrix: the trained 64x9 Q-matrix.
        task: the task model it was trained on (default: generated from the course's rules).

    Raises:
        PlanError: the Q-matrix has the wrong shape or holds NaN or infinite values.
    """

    def __init__(self, q_matrix: np.ndarray, task: Optional[TaskModel] = None) -> None:
        self.q_matrix = checked_q_matrix(q_matrix)
        self.task = task or TaskModel()

    def plan(self, start: Positions = (0, 0, 0)) -> list[PlannedAction]:
        """The greedy plan from ``start`` to a terminal state (see ``planner.plan``)."""
        return plan(self.q_matrix, start, self.task)

    def next_action(self, positions: Positions, skip: frozenset[str] = frozenset()) -> Optional[Action]:
        """The greedy action from ``positions``, leaving out the tubes in ``skip`` (given
        up on); ``None`` when no action is left."""
        if not skip:
            step = greedy_action(self.q_matrix, positions, self.task)
            return None if step is None else (step.colour, step.tag)
        state = state_index(positions)
        allowed = [a for a in self.task.valid_actions[state] if COLOURS[action_of(a)[0]] not in skip]
        if not allowed:
            return None
        # Ties go to the lowest action number, as in the plan.
        colour, tag = action_of(max(allowed, key=lambda a: (self.q_matrix[state, a], -a)))
        return COLOURS[colour], tag
