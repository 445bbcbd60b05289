"""Q-learning as the course handout states it, with an exact convergence test.

The update is ``Q(s,a) <- Q(s,a) + alpha * (r + gamma * max_a' Q(s',a') - Q(s,a))``
over the valid actions only. Rewards in this task are deterministic functions of
(s, a), so Q has converged exactly when every valid pair has been tried and every
pair satisfies the Bellman optimality equation with the rewards observed:
``Q(s,a) = r(s,a) + gamma * max_a' Q(s',a')``. That equation has one solution, Q*,
so a zero Bellman residual over all 63 valid pairs is Q* itself, not a guess from
"Q stopped changing for N updates".
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from bt_executor.qtable.world_model import NUM_ACTIONS, NUM_STATES, ORIGIN_STATE, TaskModel

EXPLORATION_MODES = ("random", "directed")


class NotConvergedError(RuntimeError):
    """Learning hit its episode cap before the Bellman residual reached zero."""


@dataclass
class LearnerStats:
    """Counters a learner keeps while it runs."""

    actions: int = 0
    episodes: int = 0
    reward_conflicts: int = 0
    history: list[float] = field(default_factory=list)


class QLearner:
    """Learns Q from one (state, action, reward) at a time; the world is opaque to it.

    Args:
        task: the transition structure (which actions are valid, where they lead).
        alpha: learning rate, 0 < alpha <= 1 (the handout uses 1).
        gamma: discount, 0 <= gamma < 1 (the handout uses 0.8).
        seed: seed of the generator that picks random valid actions.
        exploration: ``random`` (a uniformly random valid action, as the handout
            does) or ``directed`` (a random valid action among those whose value is
            still unknown or wrong, here or downstream).
        tolerance: largest Bellman residual taken as zero (exact arithmetic makes it
            0 for alpha = 1; a small positive value covers alpha < 1).
    """

    def __init__(self, task: TaskModel, alpha: float = 1.0, gamma: float = 0.8, seed: int = 0,
                 exploration: str = "random", tolerance: float = 1e-9) -> None:
        if not 0.0 < alpha <= 1.0:
            raise ValueError(f"alpha must be in (0, 1], got {alpha}")
        if not 0.0 <= gamma < 1.0:
            raise ValueError(f"gamma must be in [0, 1), got {gamma}")
        if exploration not in EXPLORATION_MODES:
            raise ValueError(f"exploration {exploration!r} is not one of {', '.join(EXPLORATION_MODES)}")
        self.task = task
        self.alpha = alpha
        self.gamma = gamma
        self.exploration = exploration
        self.tolerance = tolerance
        self.rng = np.random.default_rng(seed)
        self.q = np.zeros((NUM_STATES, NUM_ACTIONS))
        self.rewards = np.full((NUM_STATES, NUM_ACTIONS), np.nan)
        self.state = ORIGIN_STATE
        self.stats = LearnerStats()

    def choose_action(self) -> int:
        """Returns the action to try next from the learner's current state."""
        valid = self.task.valid_actions[self.state]
        if self.exploration == "directed":
            work = self._pairs_needing_work()[self.state]
            promising = [a for a in valid if work[a]]
            if promising:
                valid = promising
        return int(valid[self.rng.integers(len(valid))])

    def observe(self, action: int, reward: float) -> None:
        """Applies the update for ``action`` taken from the current state and moves on.

        After an action that places the last object the world resets, so the
        learner's state returns to the origin.
        """
        state = self.state
        next_state = int(self.task.next_state[state, action])
        if next_state < 0:
            raise ValueError(f"action {action} is not valid in state {state}")
        known = self.rewards[state, action]
        if not np.isnan(known) and known != reward:
            self.stats.reward_conflicts += 1
        self.rewards[state, action] = reward
        target = reward + self.gamma * self._state_value(next_state)
        self.q[state, action] += self.alpha * (target - self.q[state, action])
        self.stats.actions += 1
        if self.task.is_terminal(next_state):
            self.stats.episodes += 1
            self.state = ORIGIN_STATE
        else:
            self.state = next_state

    def bellman_residual(self) -> float:
        """Returns the largest |Q - (r + gamma max Q')| over valid pairs; inf while any is untried."""
        return float(np.max(self._pair_residuals()))

    def converged(self) -> bool:
        """True when Q equals Q* for every valid pair (see the module docstring)."""
        return self.bellman_residual() <= self.tolerance

    def _state_value(self, state: int) -> float:
        valid = self.task.valid[state]
        return float(self.q[state][valid].max()) if valid.any() else 0.0

    def _state_values(self) -> np.ndarray:
        masked = np.where(self.task.valid, self.q, -np.inf)
        values = masked.max(axis=1)
        return np.where(np.isfinite(values), values, 0.0)

    def _pair_residuals(self) -> np.ndarray:
        task = self.task
        rewards = self.rewards[task.pair_states, task.pair_actions]
        targets = rewards + self.gamma * self._state_values()[task.pair_next]
        residuals = np.abs(self.q[task.pair_states, task.pair_actions] - targets)
        return np.where(np.isnan(rewards), np.inf, residuals)

    def _pairs_needing_work(self) -> np.ndarray:
        """Marks pairs that are untried, wrong, or lead to a state with such pairs."""
        task = self.task
        needs = np.zeros((NUM_STATES, NUM_ACTIONS), dtype=bool)
        needs[task.pair_states, task.pair_actions] = self._pair_residuals() > self.tolerance
        # Three backward sweeps cover the longest path (three placements).
        for _ in range(3):
            downstream = needs.any(axis=1)[task.pair_next]
            needs[task.pair_states, task.pair_actions] |= downstream
        return needs
