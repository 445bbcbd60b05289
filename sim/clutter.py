"""Clutter of a randomized world: boxes, a chair's four legs, a bag and a decoy (a flat box
of nearly a tube's colour) on the floor, drawn
from the seed where the task stays solvable: clear of the tubes, the boards' placement
boxes and the robot's start, and leaving the robot's body a way from its start to every
tube and to the front of every board.
"""
from __future__ import annotations

import math

import cv2
import numpy as np

from bt_executor.sim.config import RandomizedRanges, SimConfig
from bt_executor.sim.layout import Board, Obstacle, WorldLayout
from bt_executor.sim.randomized_world import warmed_grey

_ATTEMPTS = 60
_GRID = 0.04               # metres per cell of the path check
_BODY_MARGIN = 0.02        # the body's free room beyond its radius in the path check


def draw_clutter(ranges: RandomizedRanges, config: SimConfig, layout: WorldLayout,
                 rng: np.random.Generator) -> tuple[Obstacle, ...]:
    """Draws the pieces of clutter and places each where the task stays solvable.

    A piece that finds no such place in its attempts is left out: a crowded arena gets
    fewer pieces, never a blocked task.
    """
    def uniform(span: tuple[float, float]) -> float:
        return float(rng.uniform(*span))

    def count(span: tuple[float, float]) -> int:
        return int(rng.integers(int(span[0]), int(span[1]) + 1))

    def colour() -> tuple[int, int, int]:
        return warmed_grey(uniform(ranges.clutter_grey), uniform(ranges.clutter_warmth))

    pieces: list[tuple[Obstacle, ...]] = []
    for _ in range(count(ranges.boxes)):
        side = uniform(ranges.box_side)
        pieces.append((Obstacle("box", 0.0, 0.0, 0.0, side, uniform((0.6, 1.0)) * side, uniform(ranges.box_height),
                                colour()),))
    for _ in range(count(ranges.chairs)):
        spacing, leg, height, bgr = (uniform(ranges.chair_leg_spacing), uniform(ranges.chair_leg_side),
                                     uniform(ranges.chair_height), colour())
        half = spacing / 2.0
        pieces.append(tuple(Obstacle("chair_leg", a, c, 0.0, leg, leg, height, bgr)
                            for a, c in ((half, half), (-half, half), (-half, -half), (half, -half))))
    for _ in range(count(ranges.bags)):
        pieces.append((Obstacle("bag", 0.0, 0.0, 0.0, uniform(ranges.bag_length), uniform(ranges.bag_width),
                                uniform(ranges.bag_height), colour()),))
    tube_colours = list(config.tubes.colours_bgr.values())
    for _ in range(count(ranges.decoys)):
        mimicked = np.array(tube_colours[int(rng.integers(len(tube_colours)))], dtype=np.float64)
        greying = uniform(ranges.decoy_greying)
        bgr = tuple(int(round(c)) for c in mimicked * (1.0 - greying) + 128.0 * greying)
        pieces.append((Obstacle("decoy", 0.0, 0.0, 0.0, uniform(ranges.decoy_length), uniform(ranges.decoy_width),
                                uniform(ranges.decoy_height), bgr),))
    placed: list[Obstacle] = []
    for piece in pieces:
        for _ in range(_ATTEMPTS):
            x = float(rng.uniform(-layout.half_x, layout.half_x))
            y = float(rng.uniform(-layout.half_y, layout.half_y))
            yaw = float(rng.uniform(-math.pi, math.pi))
            moved = tuple(_placed(part, x, y, yaw) for part in piece)
            if all(_clear(config, layout, part, ranges.clutter_clearance) for part in moved) \
                    and all(_apart(part, other) for part in moved for other in placed) \
                    and paths_left(config, layout, (*placed, *moved)):
                placed.extend(moved)
                break
    return tuple(placed)


def _placed(part: Obstacle, x: float, y: float, yaw: float) -> Obstacle:
    """``part``, given relative to its piece's centre, moved to a piece at ``(x, y, yaw)``."""
    c, s = math.cos(yaw), math.sin(yaw)
    return Obstacle(part.kind, x + c * part.x - s * part.y, y + s * part.x + c * part.y, yaw + part.yaw,
                    part.length, part.width, part.height, part.bgr)


def _clear(config: SimConfig, layout: WorldLayout, part: Obstacle, clearance: float) -> bool:
    if not all(abs(cx) < layout.half_x and abs(cy) < layout.half_y for cx, cy in part.corners()):
        return False
    x0, y0, _ = layout.robot_start
    if _distance(part, np.array([x0]), np.array([y0]))[0] < config.base.body_radius + clearance:
        return False
    tubes = np.array(list(layout.tube_starts.values()))
    if len(tubes) and _distance(part, tubes[:, 0], tubes[:, 1]).min() < clearance:
        return False
    # The board and its placement box with the body in front of it: where a tube is put down.
    reach = config.tags.place_far + config.base.body_radius
    for board in layout.boards:
        nx, ny = board.normal
        outs = np.linspace(0.0, reach, 6)
        if _distance(part, board.x + nx * outs, board.y + ny * outs).min() < clearance + config.tags.place_half_width:
            return False
    return True


def _apart(a: Obstacle, b: Obstacle, gap: float = 0.05) -> bool:
    """True if two pieces keep ``gap`` between them (no corner or centre of one near the other)."""
    for one, other in ((a, b), (b, a)):
        points = np.array([*one.corners(), (one.x, one.y)])
        if _distance(other, points[:, 0], points[:, 1]).min() < gap:
            return False
    return True


def _distance(part: Obstacle, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """Distance from floor points to the part's footprint (0 inside)."""
    return _rectangle_distance(px, py, (part.x, part.y), part.axis, part.length / 2.0, part.width / 2.0)


def _rectangle_distance(px: np.ndarray, py: np.ndarray, centre: tuple[float, float], axis: tuple[float, float],
                        half_along: float, half_across: float) -> np.ndarray:
    ux, uy = axis
    rx, ry = px - centre[0], py - centre[1]
    along = np.maximum(np.abs(rx * ux + ry * uy) - half_along, 0.0)
    across = np.maximum(np.abs(-rx * uy + ry * ux) - half_across, 0.0)
    return np.hypot(along, across)


def paths_left(config: SimConfig, layout: WorldLayout, obstacles: tuple[Obstacle, ...]) -> bool:
    """True if the robot's body can still go from its start to every tube and to the
    front of every board, past the walls, the boards and ``obstacles``.

    The floor is cut into cells; a cell is free where the body fits, centred on it, and
    the free cells connected to the start's are those the robot can reach.
    """
    xs = np.arange(-layout.half_x + _GRID / 2.0, layout.half_x, _GRID)
    ys = np.arange(-layout.half_y + _GRID / 2.0, layout.half_y, _GRID)
    gx, gy = np.meshgrid(xs, ys)
    room = np.minimum(layout.half_x - np.abs(gx), layout.half_y - np.abs(gy))
    for board in layout.boards:
        room = np.minimum(room, _board_distance(board, gx, gy, config.tags.board_thickness))
    for obstacle in obstacles:
        room = np.minimum(room, _distance(obstacle, gx, gy))
    radius = config.base.body_radius
    free = (room >= radius + _BODY_MARGIN).astype(np.uint8)
    _, labels = cv2.connectedComponents(free, connectivity=4)

    def cell(x: float, y: float) -> tuple[int, int]:
        return (int(np.clip((y + layout.half_y) / _GRID, 0, len(ys) - 1)),
                int(np.clip((x + layout.half_x) / _GRID, 0, len(xs) - 1)))

    start = labels[cell(*layout.robot_start[:2])]
    if start == 0:
        return False
    reached = labels == start
    # A tube is reached from a cell near enough for the arm to take it; a board from its front.
    near = radius + 0.25
    for tx, ty in layout.tube_starts.values():
        if not np.any(reached & (np.hypot(gx - tx, gy - ty) <= near)):
            return False
    for board in layout.boards:
        nx, ny = board.normal
        fx, fy = board.x + nx * (config.tags.place_far + radius), board.y + ny * (config.tags.place_far + radius)
        if not np.any(reached & (np.hypot(gx - fx, gy - fy) <= 0.15)):
            return False
    return True


def _board_distance(board: Board, gx: np.ndarray, gy: np.ndarray, thickness: float) -> np.ndarray:
    return _rectangle_distance(gx, gy, board.footprint_centre, board.along, board.width / 2.0, thickness / 2.0)
