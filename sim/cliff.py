"""The ``cliff`` fault's drop: a square hole in the floor that only the Create 3's cliff
sensors see. The lidar's scan plane passes above it, and the camera renderer leaves
the floor as it is, so the tree can learn of it from the hazards alone.

It is drawn from the fault's own random stream, clear of the robot's start, the tubes
and the boards' fronts by ``clearance`` beyond the robot's body, so every tube and tag
stays reachable around it.
"""
from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from bt_executor.sim.config import SimConfig
from bt_executor.sim.layout import WorldLayout

_TRIES = 200


@dataclass(frozen=True)
class CliffDrop:
    """An axis-aligned square drop centred at ``(x, y)``, ``half`` its half side."""

    x: float
    y: float
    half: float

    def contains(self, px: float, py: float) -> bool:
        """Whether the floor point ``(px, py)`` is over the drop."""
        return abs(px - self.x) <= self.half and abs(py - self.y) <= self.half

    def distance_to(self, px: float, py: float) -> float:
        """Distance from ``(px, py)`` to the drop's edge (0 over it)."""
        dx = max(abs(px - self.x) - self.half, 0.0)
        dy = max(abs(py - self.y) - self.half, 0.0)
        return math.hypot(dx, dy)


def draw_cliff(config: SimConfig, layout: WorldLayout, tube_spots: Iterable[tuple[float, float]],
               rng: np.random.Generator) -> CliffDrop | None:
    """Places the drop, or returns ``None`` when no spot keeps the clearances.

    Args:
        config: the world's configuration (fault sizes, the robot's body).
        layout: the boards and the robot's start.
        tube_spots: where the tubes stand.
        rng: the ``cliff`` fault's random stream.
    """
    faults, body = config.faults, config.base.body_radius
    keep = body + faults.cliff_clearance
    spots = list(tube_spots)
    start_x, start_y, _ = layout.robot_start
    # A robot places a tube standing about this far out from the board's face.
    in_front = 0.5
    fronts = [(board.x + board.normal[0] * in_front, board.y + board.normal[1] * in_front)
              for board in layout.boards]
    for _ in range(_TRIES):
        half = float(rng.uniform(*faults.cliff_side)) / 2.0
        x = float(rng.uniform(-layout.half_x + half, layout.half_x - half))
        y = float(rng.uniform(-layout.half_y + half, layout.half_y - half))
        drop = CliffDrop(x, y, half)
        if drop.distance_to(start_x, start_y) < keep:
            continue
        if any(drop.distance_to(tx, ty) < keep for tx, ty in spots):
            continue
        if any(drop.distance_to(fx, fy) < keep for fx, fy in fronts):
            continue
        if any(board.distance_to(x, y) < half * math.sqrt(2.0) + keep for board in layout.boards):
            continue
        return drop
    return None
