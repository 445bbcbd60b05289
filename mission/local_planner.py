"""A way around what is in the way when neither side of it can be steered past: the
shortest path to the target over a small grid of what the lidar and the floor memory
hold, and the heading of its first stretch.

The reactive detour (``path_check``) passes one obstacle on one side within a bearing
limit, which keeps the target in the camera's view. Something wider than that limit
lets it pass (a cluster of tubes by a board, a decoy's remembered edges across the
whole corridor) turns it to and fro in front of it; a wavefront over the grid finds
the gap instead.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PlanGrid:
    """The grid a plan is made on.

    Args:
        cell: side of a cell, metres.
        margin: how far beyond the robot and the target the grid reaches, metres.
        body_radius: cells nearer than this to a point are not free (the body and a margin).
        goal_radius: free cells this near the target are the goal.
        keep_radius: points this near the target belong to it (the tube, the board).
    """

    cell: float
    margin: float
    body_radius: float
    goal_radius: float
    keep_radius: float


def plan_heading(points: np.ndarray, target: tuple[float, float], grid: PlanGrid) -> float | None:
    """Returns the robot-frame heading to the farthest point of the shortest free way
    from the robot (at the origin) to ``target`` that the robot can drive straight at
    (the first corner of the way), or ``None`` when there is no way.

    Args:
        points: what is in the way, robot frame, Nx2.
        target: the target's robot-frame point.
        grid: cell size, reach and radii.
    """
    cell = grid.cell
    x0 = min(0.0, target[0]) - grid.margin
    y0 = min(0.0, target[1]) - grid.margin
    columns = int(math.ceil((max(0.0, target[0]) + grid.margin - x0) / cell))
    rows = int(math.ceil((max(0.0, target[1]) + grid.margin - y0) / cell))
    centres_x = x0 + (np.arange(columns) + 0.5) * cell
    centres_y = y0 + (np.arange(rows) + 0.5) * cell
    keep = np.hypot(points[:, 0] - target[0], points[:, 1] - target[1]) > grid.keep_radius
    blocked = _near(points[keep], x0, y0, rows, columns, cell, grid.body_radius)
    to_target = np.hypot(centres_x[None, :] - target[0], centres_y[:, None] - target[1])
    start = (int((0.0 - y0) / cell), int((0.0 - x0) / cell))
    # The robot may stand nearer than the body radius to something (a tube beside it):
    # the cells it covers are where the way out starts.
    from_start = np.hypot(centres_x[None, :], centres_y[:, None])
    free = ~blocked | (from_start <= 1.5 * cell)
    goal = free & (to_target <= grid.goal_radius)
    if not goal.any():
        return None
    cost = _cost_to_goal(goal, free)
    if not np.isfinite(cost[start]):
        return None
    path = [start]
    while cost[path[-1]] > 0.0:
        path.append(_downhill(cost, *path[-1]))
    # Octile paths run at multiples of 45 degrees: the robot steers for the farthest of
    # their cells it can drive straight at, the first corner of the taut way.
    for row, column in reversed(path):
        if _in_sight(free, start, (row, column)):
            return math.atan2(centres_y[row], centres_x[column])
    return None

def _near(points: np.ndarray, x0: float, y0: float, rows: int, columns: int, cell: float,
          radius: float) -> np.ndarray:
    """The cells whose centre lies within ``radius`` of one of ``points``."""
    occupied = np.zeros((rows, columns), dtype=bool)
    index_x = np.floor((points[:, 0] - x0) / cell).astype(int)
    index_y = np.floor((points[:, 1] - y0) / cell).astype(int)
    inside = (index_x >= 0) & (index_x < columns) & (index_y >= 0) & (index_y < rows)
    occupied[index_y[inside], index_x[inside]] = True
    reach = int(math.ceil(radius / cell))
    near = np.zeros_like(occupied)
    for dy in range(-reach, reach + 1):
        for dx in range(-reach, reach + 1):
            if math.hypot(dx, dy) * cell > radius:
                continue
            near[max(dy, 0):rows + min(dy, 0), max(dx, 0):columns + min(dx, 0)] |= \
                occupied[max(-dy, 0):rows + min(-dy, 0), max(-dx, 0):columns + min(-dx, 0)]
    return near


def _cost_to_goal(goal: np.ndarray, free: np.ndarray) -> np.ndarray:
    """The length (cells) of the shortest 8-connected way over free cells to the goal,
    ``inf`` where there is none: relaxed over every step at once until nothing changes."""
    cost = np.where(goal, 0.0, np.inf)
    rows, columns = cost.shape
    steps = [(dy, dx, math.hypot(dy, dx)) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dy or dx]
    while True:
        relaxed = cost.copy()
        for dy, dx, length in steps:
            target = relaxed[max(dy, 0):rows + min(dy, 0), max(dx, 0):columns + min(dx, 0)]
            source = cost[max(-dy, 0):rows + min(-dy, 0), max(-dx, 0):columns + min(-dx, 0)]
            np.minimum(target, source + length, out=target)
        relaxed[~free] = np.inf
        relaxed[goal] = 0.0
        if np.array_equal(relaxed, cost):
            return cost
        cost = relaxed


def _downhill(cost: np.ndarray, row: int, column: int) -> tuple[int, int]:
    """The neighbour through which the shortest way from ``(row, column)`` goes."""
    rows, columns = cost.shape
    best = None
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            r, c = row + dy, column + dx
            if (dy or dx) and 0 <= r < rows and 0 <= c < columns:
                through = cost[r, c] + math.hypot(dy, dx)
                if best is None or through < best[0]:
                    best = (through, r, c)
    return best[1], best[2]


def _in_sight(free: np.ndarray, start: tuple[int, int], end: tuple[int, int]) -> bool:
    """Whether every cell on the straight line from ``start`` to ``end`` is free."""
    samples = int(2 * max(abs(end[0] - start[0]), abs(end[1] - start[1]))) + 1
    rows = np.rint(np.linspace(start[0], end[0], samples)).astype(int)
    columns = np.rint(np.linspace(start[1], end[1], samples)).astype(int)
    return bool(free[rows, columns].all())
