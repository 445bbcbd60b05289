"""What the mission believes about the world and what it has done so far.

The belief is the task's state, ``(pink, green, blue)`` positions with 0 for "not at
a tag" and 1..3 for a tag, plus what the robot carries and which placements it has
seen with its own camera. Records are frozen: behaviours replace them on the
blackboard, so every change goes through a declared WRITE key.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from bt_executor.qtable.policy import Action
from bt_executor.qtable.world_model import COLOURS, Positions


@dataclass(frozen=True)
class MissionState:
    """The mission's belief and progress.

    Args:
        positions: believed ``(pink, green, blue)`` tags, 0 = not at a tag.
        verified: colours whose placement the camera has confirmed.
        gripped: the colour whose grasp was verified, not yet in the carry pose.
        carrying: the colour carried to its tag, if any.
        active_action: the action announced and under way, if any.
        next_action: the action the Q-matrix picks from the believed state.
        starts: per action, how many times it was announced.
        replans: how many times the belief differed from what was expected.
        abandoned: actions given up on, with the reason, so the rest goes on.
        changed_at: per colour, the clock time its believed position last changed
            (sightings older than that say nothing about the new position).
    """

    positions: Positions = (0, 0, 0)
    verified: frozenset[str] = field(default_factory=frozenset)
    gripped: str | None = None
    carrying: str | None = None
    active_action: Action | None = None
    next_action: Action | None = None
    starts: tuple[tuple[Action, int], ...] = ()
    replans: int = 0
    abandoned: tuple[tuple[Action, str], ...] = ()
    changed_at: tuple[float, float, float] = (-math.inf, -math.inf, -math.inf)

    def position_of(self, colour: str) -> int:
        """The believed tag of ``colour`` (0 = not at a tag)."""
        return self.positions[COLOURS.index(colour)]

    def with_position(self, colour: str, tag: int, stamp: float) -> MissionState:
        """Returns the state with ``colour`` at ``tag`` since ``stamp``, unverified."""
        index = COLOURS.index(colour)
        positions = list(self.positions)
        positions[index] = tag
        changed_at = list(self.changed_at)
        changed_at[index] = stamp
        return replace(self, positions=(positions[0], positions[1], positions[2]),
                       verified=self.verified - {colour},
                       changed_at=(changed_at[0], changed_at[1], changed_at[2]))

    def changed_since(self, colour: str) -> float:
        """The clock time the believed position of ``colour`` last changed."""
        return self.changed_at[COLOURS.index(colour)]

    @property
    def abandoned_colours(self) -> frozenset[str]:
        """Colours whose action was given up on."""
        return frozenset(colour for (colour, _tag), _reason in self.abandoned)

    def starts_of(self, action: Action) -> int:
        """How many times ``action`` was announced."""
        return dict(self.starts).get(action, 0)

    def with_start(self, action: Action) -> MissionState:
        """Returns the state with ``action`` announced once more and under way."""
        starts = dict(self.starts)
        starts[action] = starts.get(action, 0) + 1
        return replace(self, active_action=action, starts=tuple(starts.items()))

    def is_done(self, colour: str, tag: int) -> bool:
        """True when ``colour`` is believed at ``tag`` and the camera confirmed it."""
        return self.position_of(colour) == tag and colour in self.verified


@dataclass(frozen=True)
class RecoveryRecord:
    """One recovery the tree used: its kind, the step it helped, when, and why.

    Args:
        kind: e.g. ``"back up and turn"``, ``"re-plan"``.
        step: the name of the subtree that failed.
        time: the tree's clock when the recovery started.
        cause: the failure that led to it.
    """

    kind: str
    step: str
    time: float
    cause: str

    def as_dict(self) -> dict:
        """Returns the record as plain JSON-ready values."""
        return {"kind": self.kind, "step": self.step, "time": round(self.time, 3), "cause": self.cause}


def describe_action(action: Action) -> str:
    """Returns e.g. ``"pink to tag 3"``."""
    colour, tag = action
    return f"{colour} to tag {tag}"
