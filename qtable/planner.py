"""The plan a Q-matrix implies: the greedy valid action, repeated to a terminal state."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from bt_executor.qtable.world_model import (
    COLOURS, NUM_ACTIONS, NUM_STATES, Positions, TaskModel, action_of, state_index, state_positions,
)

_DEFAULT_TASK = TaskModel()


class PlanError(ValueError):
    """The Q-matrix gives no usable plan (wrong shape, no way to a terminal state)."""


class UntrainedQMatrixError(PlanError):
    """The Q-matrix has no positive value along its plan: it looks untrained."""

# How a user gets a trained matrix; the refusal says so.
TRAIN_HINT = "train one with `q_learning --offline --out q_matrix.txt`"


@dataclass(frozen=True)
class PlannedAction:
    """One step of a plan: move ``colour`` from its origin to tag ``tag``, and why: its
    Q-value and the best other valid action's (``runner_up``, ``None`` when it was the
    only one)."""

    colour: str
    tag: int
    state_before: Positions
    state_after: Positions
    q_value: float
    runner_up: Optional[tuple[str, int]] = None
    runner_up_q: Optional[float] = None

    @property
    def why(self) -> str:
        """E.g. ``Q 81.00; runner-up green to tag 1 at Q 72.90``."""
        if self.runner_up is None:
            return f"Q {self.q_value:.2f}; the only valid action"
        colour, tag = self.runner_up
        if self.runner_up_q == self.q_value:
            # A trained matrix often ties (every order of the three moves earns the same).
            return f"Q {self.q_value:.2f}; tied with {colour} to tag {tag}, the lower action number goes first"
        return f"Q {self.q_value:.2f}; runner-up {colour} to tag {tag} at Q {self.runner_up_q:.2f}"

    def why_record(self) -> dict:
        """The choice as JSON-ready values, for the reports."""
        return {"action": f"{self.colour} to tag {self.tag}", "q": round(self.q_value, 4),
                "runner_up": None if self.runner_up is None else f"{self.runner_up[0]} to tag {self.runner_up[1]}",
                "runner_up_q": None if self.runner_up_q is None else round(self.runner_up_q, 4)}


def greedy_action(q_matrix: np.ndarray, positions: Positions,
                  task: TaskModel = _DEFAULT_TASK) -> Optional[PlannedAction]:
    """Returns the best valid action from ``positions``, or ``None`` in a terminal state.

    Ties go to the lowest action number (pink before green before blue, lower tag first),
    so the same matrix always gives the same plan.
    """
    q_matrix = checked_q_matrix(q_matrix)
    state = state_index(positions)
    valid = task.valid_actions[state]
    if not valid:
        return None
    ranked = sorted(valid, key=lambda a: (q_matrix[state, a], -a), reverse=True)
    best = ranked[0]
    colour, tag = action_of(best)
    second = None
    if len(ranked) > 1:
        other_colour, other_tag = action_of(ranked[1])
        second = (COLOURS[other_colour], other_tag)
    return PlannedAction(colour=COLOURS[colour], tag=tag, state_before=tuple(positions),
                         state_after=state_positions(int(task.next_state[state, best])),
                         q_value=float(q_matrix[state, best]), runner_up=second,
                         runner_up_q=None if second is None else float(q_matrix[state, ranked[1]]))


def plan(q_matrix: np.ndarray, start: Positions = (0, 0, 0),
         task: TaskModel = _DEFAULT_TASK) -> list[PlannedAction]:
    """Returns the greedy plan from ``start`` to a terminal state.

    Raises:
        PlanError: when the Q-matrix has the wrong shape; when a state on the way prefers
            an invalid action to every valid one (a policy that follows the matrix, as the
            course's code did, never reaches a terminal state from there); or when the plan
            does not reach a terminal state within three steps (a transition table with a cycle).
    """
    q_matrix = checked_q_matrix(q_matrix)
    steps: list[PlannedAction] = []
    positions = tuple(start)
    for _ in range(len(COLOURS) + 1):
        _check_prefers_valid(q_matrix, positions, task)
        step = greedy_action(q_matrix, positions, task)
        if step is None:
            return steps
        steps.append(step)
        positions = step.state_after
    raise PlanError(f"the plan from {tuple(start)} does not reach a terminal state in {len(COLOURS)} steps")


def check_trained(steps: list[PlannedAction], opt_in: str) -> None:
    """Refuses the plan of an untrained Q-matrix: one whose every step has a value of zero
    or less (an all-zero or all-negative matrix), so its choices mean nothing.

    Args:
        steps: the plan from the mission's start.
        opt_in: how the user says to run such a matrix anyway (an option or a parameter),
            named in the message.

    Raises:
        UntrainedQMatrixError: saying how to train a matrix and how to opt in.
    """
    if steps and max(step.q_value for step in steps) <= 0.0:
        raise UntrainedQMatrixError(
            f"the Q-matrix looks untrained: no step of its plan ({describe(steps)}) has a positive "
            f"Q-value; {TRAIN_HINT}, or give {opt_in} to run it anyway")


def _check_prefers_valid(q_matrix: np.ndarray, positions: Positions, task: TaskModel) -> None:
    state = state_index(positions)
    valid = task.valid[state]
    if not valid.any():
        return
    best_valid = q_matrix[state][valid].max()
    invalid = np.flatnonzero(~valid)
    if len(invalid) and q_matrix[state, invalid].max() > best_valid:
        worst = int(invalid[np.argmax(q_matrix[state, invalid])])
        colour, tag = action_of(worst)
        raise PlanError(
            f"in state {tuple(positions)} the Q-matrix prefers {COLOURS[colour]}->{tag} "
            f"(Q={q_matrix[state, worst]:g}), which is not a valid action there, to every valid action "
            f"(best Q={best_valid:g}); a policy following it never reaches a terminal state")


def describe(steps: list[PlannedAction]) -> str:
    """Returns a plan as text, e.g. ``pink->3, green->1, blue->2``."""
    return ", ".join(f"{s.colour}->{s.tag}" for s in steps)


def checked_q_matrix(q_matrix: np.ndarray) -> np.ndarray:
    """``q_matrix`` as floats, or why it cannot be planned with.

    Raises:
        PlanError: the shape is not 64x9, or a value is NaN or infinite.
    """
    q_matrix = np.asarray(q_matrix, dtype=float)
    if q_matrix.shape != (NUM_STATES, NUM_ACTIONS):
        raise PlanError(f"a Q-matrix is {NUM_STATES}x{NUM_ACTIONS}, not {'x'.join(map(str, q_matrix.shape))}")
    if not np.all(np.isfinite(q_matrix)):
        raise PlanError("the Q-matrix holds NaN or infinite values")
    return q_matrix
