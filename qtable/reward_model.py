"""The course's reward rule: 100 when every object sits at its goal tag, else 0."""
from __future__ import annotations

from dataclasses import dataclass

from bt_executor.qtable.world_model import COLOURS, TAGS, Positions

DEFAULT_GOAL: Positions = (3, 1, 2)
GOAL_REWARD = 100


def parse_goal(text: str) -> Positions:
    """Parses a goal such as ``pink:3,green:1,blue:2`` into ``(pink, green, blue)`` tags.

    Raises:
        ValueError: naming the offending part when a colour or tag is unknown, missing or repeated.
    """
    if not text.strip():
        raise ValueError("goal is empty; give a tag for each colour, e.g. pink:3,green:1,blue:2")
    goal: dict[str, int] = {}
    for part in text.split(","):
        colour, sep, tag = part.strip().partition(":")
        if not sep or colour not in COLOURS or tag.strip() not in {str(t) for t in TAGS}:
            raise ValueError(f"goal part {part.strip()!r} is not 'colour:tag' with a colour of "
                             f"{', '.join(COLOURS)} and a tag of {', '.join(map(str, TAGS))}")
        goal[colour] = int(tag)
    missing = [c for c in COLOURS if c not in goal]
    if missing:
        raise ValueError(f"goal {text!r} names no tag for {', '.join(missing)}")
    result = (goal["pink"], goal["green"], goal["blue"])
    if len(set(result)) != 3:
        raise ValueError(f"goal {text!r} puts two objects at one tag")
    return result


@dataclass(frozen=True)
class RewardModel:
    """Rewards as the course's reward simulator gives them, after each action.

    Args:
        goal: the goal tag of (pink, green, blue).
    """

    goal: Positions = DEFAULT_GOAL

    def reward(self, positions_after: Positions) -> int:
        """Returns the reward published after an action leaves the world at ``positions_after``."""
        return GOAL_REWARD if tuple(positions_after) == tuple(self.goal) else 0
