"""The reward the course's world gives when the tubes' placement at the tags changes."""
from __future__ import annotations

from bt_executor.sim.config import RewardConfig


def placement_reward(placement: dict[str, int], reward: RewardConfig) -> int:
    """Returns the reward for a placement: the configured value when every tube is at its
    goal tag (pink->3, green->1, blue->2 by default), else 0.

    Args:
        placement: tube name -> tag id it is placed at (0 = none).
        reward: goal tags and reward value.
    """
    return reward.value if all(placement.get(name) == tag for name, tag in reward.goal.items()) else 0


class PlacementRewards:
    """Turns a sequence of placements into the course's reward messages: one each time the
    placement changes, ``iteration_num`` counting the rounds in which every tube got placed.

    Args:
        names: tube names in the order of the placement tuples.
        reward: goal tags and reward value.
    """

    def __init__(self, names: tuple[str, ...], reward: RewardConfig):
        self._names = names
        self._reward = reward
        self._last: tuple[int, ...] | None = None
        self._iteration = 0

    def update(self, placement: tuple[int, ...]) -> tuple[int, int] | None:
        """Takes the current placement.

        Returns:
            ``(reward, iteration_num)`` to publish if the placement changed, else ``None``
            (also for the very first placement seen, which changes nothing).
        """
        previous, self._last = self._last, tuple(placement)
        if previous is None or previous == self._last:
            return None
        reward = placement_reward(dict(zip(self._names, self._last)), self._reward)
        iteration = self._iteration
        if all(self._last):
            self._iteration += 1
        return reward, iteration
