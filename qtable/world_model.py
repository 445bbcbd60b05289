"""States, actions and the action matrix of the course's task, generated from its rules.

An object (pink, green, blue) is at 0 (its origin) or at tag 1..3. A state is the
triple of positions, numbered ``pink + 4 * green + 16 * blue``; an action moves one
object from its origin to a tag, numbered ``3 * colour + (tag - 1)``. An action is
valid only when the object is still at its origin and no other object is at that tag.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

COLOURS: tuple[str, ...] = ("pink", "green", "blue")
TAGS: tuple[int, ...] = (1, 2, 3)
NUM_STATES = 64
NUM_ACTIONS = 9
ORIGIN_STATE = 0

Positions = tuple[int, int, int]


def state_index(positions: Positions) -> int:
    """Returns the state number of ``(pink, green, blue)`` positions (0 = origin, 1..3 = tag)."""
    pink, green, blue = positions
    for value in positions:
        if value not in (0, 1, 2, 3):
            raise ValueError(f"object position {value!r} is not 0 (origin) or a tag 1..3")
    return pink + 4 * green + 16 * blue


def state_positions(index: int) -> Positions:
    """Returns the ``(pink, green, blue)`` positions of state ``index``."""
    if not 0 <= index < NUM_STATES:
        raise ValueError(f"state {index} is outside 0..{NUM_STATES - 1}")
    return (index % 4, (index // 4) % 4, index // 16)


def action_index(colour: int | str, tag: int) -> int:
    """Returns the action number for moving ``colour`` (index or name) to ``tag``."""
    colour_idx = colour_index(colour) if isinstance(colour, str) else colour
    if colour_idx not in range(len(COLOURS)):
        raise ValueError(f"colour index {colour_idx!r} is not 0..2")
    if tag not in TAGS:
        raise ValueError(f"tag id {tag!r} is not one of {TAGS}")
    return 3 * colour_idx + (tag - 1)


def action_of(index: int) -> tuple[int, int]:
    """Returns ``(colour index, tag)`` of action ``index``."""
    if not 0 <= index < NUM_ACTIONS:
        raise ValueError(f"action {index} is outside 0..{NUM_ACTIONS - 1}")
    return index // 3, index % 3 + 1


def colour_index(name: str) -> int:
    """Returns the index of a colour name, with an error listing the known colours."""
    try:
        return COLOURS.index(name)
    except ValueError:
        raise ValueError(f"unknown colour {name!r}; expected one of {', '.join(COLOURS)}") from None


def apply_action(positions: Positions, action: int) -> Optional[Positions]:
    """Returns the positions after ``action``, or ``None`` when the action is not valid there.

    States where two objects share a tag cannot arise, so no action leaves them.
    """
    colour, tag = action_of(action)
    if not is_consistent(positions) or positions[colour] != 0 or tag in positions:
        return None
    moved = list(positions)
    moved[colour] = tag
    return (moved[0], moved[1], moved[2])


def is_consistent(positions: Positions) -> bool:
    """True when no two objects share a tag."""
    placed = [p for p in positions if p != 0]
    return len(placed) == len(set(placed))


def all_states() -> list[Positions]:
    """Returns the 64 states' positions in state order (the course's ``states.txt``)."""
    return [state_positions(i) for i in range(NUM_STATES)]


def all_actions() -> list[tuple[int, int]]:
    """Returns the 9 actions as ``(colour, tag)`` in action order (the course's ``actions.txt``)."""
    return [action_of(i) for i in range(NUM_ACTIONS)]


def build_action_matrix() -> np.ndarray:
    """Returns the 64x64 matrix whose ``[s][s']`` is the action taking s to s', or -1."""
    matrix = np.full((NUM_STATES, NUM_STATES), -1, dtype=np.int64)
    for s in range(NUM_STATES):
        positions = state_positions(s)
        for a in range(NUM_ACTIONS):
            after = apply_action(positions, a)
            if after is not None:
                matrix[s, state_index(after)] = a
    return matrix


class TaskModel:
    """The transition structure of the task, precomputed for fast learning and planning.

    Args:
        action_matrix: a 64x64 action matrix (default: generated from the rules).
    """

    def __init__(self, action_matrix: Optional[np.ndarray] = None) -> None:
        self.action_matrix = build_action_matrix() if action_matrix is None else np.asarray(action_matrix)
        self.next_state = np.full((NUM_STATES, NUM_ACTIONS), -1, dtype=np.int64)
        for s, s_next in zip(*np.nonzero(self.action_matrix >= 0)):
            self.next_state[s, self.action_matrix[s, s_next]] = s_next
        self.valid = self.next_state >= 0
        self.valid_actions: list[tuple[int, ...]] = [
            tuple(int(a) for a in np.flatnonzero(self.valid[s])) for s in range(NUM_STATES)
        ]
        pairs = np.argwhere(self.valid)
        self.pair_states = pairs[:, 0]
        self.pair_actions = pairs[:, 1]
        self.pair_next = self.next_state[self.pair_states, self.pair_actions]

    def is_terminal(self, state: int) -> bool:
        """True when no action is valid from ``state`` (all three objects placed)."""
        return not self.valid_actions[state]
