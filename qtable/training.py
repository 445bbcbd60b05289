"""Offline training: the learner against the reward model, in-process."""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Optional

import numpy as np

from bt_executor.qtable.q_learning import NotConvergedError, QLearner
from bt_executor.qtable.reward_model import DEFAULT_GOAL, RewardModel
from bt_executor.qtable.world_model import Positions, TaskModel, state_positions


@dataclass(frozen=True)
class TrainingResult:
    """What a training run produced."""

    q: np.ndarray
    episodes: int
    actions: int
    converged: bool
    seconds: float


def train_offline(gamma: float = 0.8, alpha: float = 1.0, seed: int = 0, mode: str = "directed",
                  goal: Positions = DEFAULT_GOAL, max_episodes: int = 5000,
                  task: Optional[TaskModel] = None, tolerance: Optional[float] = None) -> TrainingResult:
    """Trains a Q-matrix against the course's reward rule until it equals Q*.

    Args:
        gamma: discount factor.
        alpha: learning rate.
        seed: seed of the action generator.
        mode: exploration mode, ``random`` (the handout's) or ``directed``.
        goal: goal tags of (pink, green, blue).
        max_episodes: cap; reaching it raises ``NotConvergedError``.
        task: transition structure (default: generated from the rules).
        tolerance: Bellman residual taken as zero (default exact for alpha = 1).

    Returns:
        The converged Q-matrix and the effort it took.

    Raises:
        NotConvergedError: when the cap is reached first, with the residual left.
    """
    started = time.perf_counter()
    if tolerance is None:
        tolerance = 1e-9 if alpha == 1.0 else 1e-6
    learner = QLearner(task or TaskModel(), alpha=alpha, gamma=gamma, seed=seed, exploration=mode,
                       tolerance=tolerance)
    rewards = RewardModel(goal)
    next_state = learner.task.next_state
    while learner.stats.episodes < max_episodes:
        action = learner.choose_action()
        after = state_positions(int(next_state[learner.state, action]))
        learner.observe(action, rewards.reward(after))
        if learner.state == 0 and learner.converged():
            return TrainingResult(q=learner.q.copy(), episodes=learner.stats.episodes,
                                  actions=learner.stats.actions, converged=True,
                                  seconds=time.perf_counter() - started)
    raise NotConvergedError(
        f"Q-learning did not converge within {max_episodes} episodes "
        f"(largest Bellman residual {learner.bellman_residual():.3g}); raise the episode cap or alpha")
