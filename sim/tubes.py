"""The coloured tubes: where they are, whether they stand, fell, are held or placed."""
from __future__ import annotations

import math
from dataclasses import dataclass

from bt_executor.sim.config import SimTagConfig
from bt_executor.sim.layout import Board


@dataclass(frozen=True)
class TubeState:
    """Ground truth of one tube, for judging a mission (the tree never reads it).

    Args:
        x, y: tube centre on the floor (the middle of a fallen tube's axis).
        standing: upright (also while held).
        held: in the gripper.
        placed_tag: the tag whose placement box it stands in, 0 if none.
        fallen_heading: where a fallen tube's top points, rad.
    """

    x: float
    y: float
    standing: bool
    held: bool
    placed_tag: int
    fallen_heading: float = 0.0


@dataclass
class Tube:
    """A tube's live state.

    ``z`` is the height of its bottom (above 0 only while held); ``fallen_heading`` is the
    direction its top points to once it lies on the floor.
    """

    name: str
    x: float
    y: float
    z: float = 0.0
    standing: bool = True
    held: bool = False
    fallen_heading: float = 0.0
    placed_tag: int = 0

    def knock_over(self, heading: float, height: float) -> None:
        """Tips the tube over its base towards ``heading``; it then lies on the floor."""
        self.x += math.cos(heading) * height / 2.0
        self.y += math.sin(heading) * height / 2.0
        self.z = 0.0
        self.standing = False
        self.held = False
        self.fallen_heading = heading
        self.placed_tag = 0

    def state(self) -> TubeState:
        return TubeState(x=self.x, y=self.y, standing=self.standing, held=self.held, placed_tag=self.placed_tag,
                         fallen_heading=self.fallen_heading)


def placement_tag(tube: Tube, boards: tuple[Board, ...], tags: SimTagConfig) -> int:
    """The tag a tube counts as placed at: it stands on the floor, not held, inside the
    box in front of the board (``near..far`` out from the face, within ``half_width``).

    Returns:
        The tag id, or 0 if none.
    """
    if not tube.standing or tube.held:
        return 0
    for board in boards:
        out, along = board.face_coordinates(tube.x, tube.y)
        if tags.place_near <= out <= tags.place_far and abs(along) <= tags.place_half_width:
            return board.tag_id
    return 0


def out_of_board(board: Board, x: float, y: float, radius: float) -> tuple[float, float]:
    """Returns where a tube of ``radius`` moved to ``(x, y)`` ends up: there, or against
    the board's face (or back) when that would put it inside the board. A tube slipping
    out ahead of the fingertips in front of a tag had stood 0.004 m out from the face,
    inside the board (randomized seed 3708)."""
    out, along = board.face_coordinates(x, y)
    if abs(along) >= board.width / 2.0 + radius or not -board.thickness - radius < out < radius:
        return x, y
    to = radius if out > -board.thickness / 2.0 else -board.thickness - radius
    nx, ny = board.normal
    return x + nx * (to - out), y + ny * (to - out)
