"""Which part of the tree ran when, recorded tick by tick from the running tip.

After every tick the recorder notes the chain of running behaviours from the root to
the tip; ``intervals(depth)`` folds those notes into (start, end, name) spans at one
level of the tree, e.g. the action subtrees or the steps inside them.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import py_trees


@dataclass(frozen=True)
class Span:
    """One stretch of time during which ``name`` was running at a given depth."""

    start: float
    end: float
    name: str
    depth: int


class TimelineRecorder:
    """Records the running chain of a tree after each tick.

    Args:
        clock: returns the current time in seconds (the mission's clock).
    """

    def __init__(self, clock: Callable[[], float]) -> None:
        self._clock = clock
        self._samples: list[tuple[float, tuple[str, ...]]] = []

    def record(self, root: py_trees.behaviour.Behaviour) -> None:
        """Notes the chain root -> tip of the behaviours running now."""
        self._samples.append((self._clock(), running_chain(root)))

    def intervals(self, depth: int) -> list[Span]:
        """Returns the spans of the behaviour running at ``depth`` (root = 0)."""
        spans: list[Span] = []
        current: Optional[str] = None
        start = 0.0
        last_time = 0.0
        for time, chain in self._samples:
            name = chain[depth] if len(chain) > depth else None
            if name != current:
                if current is not None:
                    spans.append(Span(start=start, end=time, name=current, depth=depth))
                current, start = name, time
            last_time = time
        if current is not None:
            spans.append(Span(start=start, end=last_time, name=current, depth=depth))
        return spans


def running_chain(root: py_trees.behaviour.Behaviour) -> tuple[str, ...]:
    """Returns the names from ``root`` down the first running child at each level."""
    chain: list[str] = []
    node: Optional[py_trees.behaviour.Behaviour] = root
    while node is not None and node.status == py_trees.common.Status.RUNNING:
        chain.append(node.name)
        node = next((c for c in getattr(node, "children", []) if c.status == py_trees.common.Status.RUNNING),
                    None)
    return tuple(chain)
