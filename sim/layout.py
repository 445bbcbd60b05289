"""The static layout of a world, drawn from its seed: arena, tag boards, tube start
spots and the robot's start pose.

World frame: x, y on the floor with the origin at the arena centre, yaw counter-clockwise.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bt_executor.sim.config import SimConfig
from bt_executor.sim.geometry import point_segment_distance

_ATTEMPTS = 2000


class LayoutError(RuntimeError):
    """The configuration leaves no room for a layout (arena too small for its contents)."""


@dataclass(frozen=True)
class Board:
    """A white tag board standing on the floor.

    Args:
        tag_id: the ArUco id printed on it.
        x, y: centre of its front face on the floor.
        facing: direction the front face looks, rad (into the arena).
        width, thickness: board size on the floor.
        on_wall: True if its back touches an arena wall.
    """

    tag_id: int
    x: float
    y: float
    facing: float
    width: float
    thickness: float
    on_wall: bool

    @property
    def normal(self) -> tuple[float, float]:
        """Unit vector out of the front face."""
        return (math.cos(self.facing), math.sin(self.facing))

    @property
    def along(self) -> tuple[float, float]:
        """Unit vector along the face, to the right of a viewer looking at the face."""
        nx, ny = self.normal
        return (-ny, nx)

    @property
    def footprint_centre(self) -> tuple[float, float]:
        nx, ny = self.normal
        return (self.x - nx * self.thickness / 2.0, self.y - ny * self.thickness / 2.0)

    def face_segment(self) -> tuple[float, float, float, float]:
        """The front face on the floor, from the viewer's left edge to the right edge."""
        ax, ay = self.along
        half = self.width / 2.0
        return (self.x - ax * half, self.y - ay * half, self.x + ax * half, self.y + ay * half)

    def corners(self) -> tuple[tuple[float, float], ...]:
        """Footprint corners: front left, front right, back right, back left."""
        lx, ly, rx, ry = self.face_segment()
        nx, ny = self.normal
        bx, by = -nx * self.thickness, -ny * self.thickness
        return ((lx, ly), (rx, ry), (rx + bx, ry + by), (lx + bx, ly + by))

    def distance_to(self, px: float, py: float) -> float:
        """Distance from a floor point to the board's front face."""
        return point_segment_distance(px, py, *self.face_segment())

    def face_coordinates(self, px: float, py: float) -> tuple[float, float]:
        """Returns ``(out, along)``: a floor point's distance out from the face and its
        offset along it from the face centre."""
        nx, ny = self.normal
        ax, ay = self.along
        rx, ry = px - self.x, py - self.y
        return (rx * nx + ry * ny, rx * ax + ry * ay)


@dataclass(frozen=True)
class Obstacle:
    """A block of clutter standing on the floor (a box, a chair's leg, a bag): an upright
    box the lidar sees when it reaches the lidar's height.

    Args:
        kind: ``box``, ``chair_leg``, ``bag`` or ``decoy`` (flat, nearly a tube's colour).
        x, y: centre on the floor.
        yaw: direction of its length, rad.
        length, width, height: its size, metres.
        bgr: its colour.
    """

    kind: str
    x: float
    y: float
    yaw: float
    length: float
    width: float
    height: float
    bgr: tuple[int, int, int]

    @property
    def axis(self) -> tuple[float, float]:
        """Unit vector along its length."""
        return (math.cos(self.yaw), math.sin(self.yaw))

    def corners(self) -> tuple[tuple[float, float], ...]:
        """Footprint corners, counter-clockwise."""
        ux, uy = self.axis
        hl, hw = self.length / 2.0, self.width / 2.0
        return tuple((self.x + ux * a - uy * c, self.y + uy * a + ux * c)
                     for a, c in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw)))

    def faces(self) -> tuple[tuple[tuple[float, float, float, float], tuple[float, float]], ...]:
        """Each side on the floor as ``(segment, outward normal)``."""
        corners = self.corners()
        sides = []
        for i in range(4):
            (ax, ay), (bx, by) = corners[i], corners[(i + 1) % 4]
            length = math.hypot(bx - ax, by - ay)
            sides.append(((ax, ay, bx, by), ((by - ay) / length, -(bx - ax) / length)))
        return tuple(sides)

    def as_dict(self) -> dict:
        """Its values for the mission report (millimetres, milliradians)."""
        return {"kind": self.kind, "x": round(self.x, 3), "y": round(self.y, 3), "yaw": round(self.yaw, 3),
                "length": round(self.length, 3), "width": round(self.width, 3), "height": round(self.height, 3),
                "bgr": list(self.bgr)}


@dataclass(frozen=True)
class WorldLayout:
    """Everything about a world that the seed fixes."""

    half_x: float
    half_y: float
    boards: tuple[Board, ...]
    tube_starts: dict[str, tuple[float, float]]
    robot_start: tuple[float, float, float]
    # Clutter on the floor: none in a nominal world.
    obstacles: tuple[Obstacle, ...] = ()

    def board(self, tag_id: int) -> Board:
        """Returns the board carrying ``tag_id``."""
        for board in self.boards:
            if board.tag_id == tag_id:
                return board
        raise KeyError(f"no board with tag id {tag_id}")

    def inside(self, x: float, y: float, margin: float = 0.0) -> bool:
        """True if a floor point is inside the arena by at least ``margin``."""
        return abs(x) <= self.half_x - margin and abs(y) <= self.half_y - margin


def generate_layout(config: SimConfig, rng: np.random.Generator) -> WorldLayout:
    """Draws a layout: robot start near the centre, boards on walls or free-standing,
    tubes at spots clear of everything.

    Args:
        config: the simulator configuration.
        rng: the world's layout random stream.

    Returns:
        The layout.

    Raises:
        LayoutError: the configured clearances cannot be met in the arena.
    """
    half_x, half_y = config.arena.size_x / 2.0, config.arena.size_y / 2.0
    offset = config.base.start_offset_max
    robot = (float(rng.uniform(-offset, offset)), float(rng.uniform(-offset, offset)),
             float(rng.uniform(-math.pi, math.pi)))
    boards: list[Board] = []
    for tag_id in config.tags.ids:
        boards.append(_draw_board(config, rng, tag_id, boards, robot, half_x, half_y))
    tubes: dict[str, tuple[float, float]] = {}
    for name in config.tubes.names:
        tubes[name] = _draw_tube_spot(config, rng, boards, tubes, robot, half_x, half_y)
    return WorldLayout(half_x=half_x, half_y=half_y, boards=tuple(boards), tube_starts=tubes,
                       robot_start=robot)


def _draw_board(config: SimConfig, rng: np.random.Generator, tag_id: int, placed: list[Board],
                robot: tuple[float, float, float], half_x: float, half_y: float) -> Board:
    tags = config.tags
    for _ in range(_ATTEMPTS):
        if rng.random() < tags.free_standing_probability:
            board = _free_standing_board(config, rng, tag_id, robot, half_x, half_y)
        else:
            board = _wall_board(config, rng, tag_id, half_x, half_y)
        if board is None:
            continue
        if all(math.hypot(board.x - other.x, board.y - other.y) >= tags.min_spacing for other in placed):
            if _placement_box_fits(config, board, half_x, half_y):
                return board
    raise LayoutError(f"no room for tag board {tag_id} in a {2 * half_x} x {2 * half_y} m arena")


def _wall_board(config: SimConfig, rng: np.random.Generator, tag_id: int, half_x: float,
                half_y: float) -> Board | None:
    tags = config.tags
    wall = int(rng.integers(4))
    half_len = half_y if wall < 2 else half_x
    span = half_len - tags.wall_corner_margin
    if span <= 0:
        return None
    u = float(rng.uniform(-span, span))
    inset = tags.board_thickness
    if wall == 0:
        x, y, facing = half_x - inset, u, math.pi
    elif wall == 1:
        x, y, facing = -half_x + inset, u, 0.0
    elif wall == 2:
        x, y, facing = u, half_y - inset, -math.pi / 2.0
    else:
        x, y, facing = u, -half_y + inset, math.pi / 2.0
    return Board(tag_id=tag_id, x=x, y=y, facing=facing, width=tags.board_width,
                 thickness=tags.board_thickness, on_wall=True)


def _free_standing_board(config: SimConfig, rng: np.random.Generator, tag_id: int,
                         robot: tuple[float, float, float], half_x: float, half_y: float) -> Board | None:
    tags = config.tags
    margin = tags.board_width
    x = float(rng.uniform(-half_x + margin, half_x - margin))
    y = float(rng.uniform(-half_y + margin, half_y - margin))
    if math.hypot(x - robot[0], y - robot[1]) < tags.min_spacing:
        return None
    jitter = tags.free_standing_facing_jitter
    facing = math.atan2(-y, -x) + float(rng.uniform(-jitter, jitter))
    board = Board(tag_id=tag_id, x=x, y=y, facing=facing, width=tags.board_width,
                  thickness=tags.board_thickness, on_wall=False)
    nx, ny = board.normal
    reach = tags.free_standing_wall_clearance
    if not (abs(x + nx * reach) <= half_x and abs(y + ny * reach) <= half_y):
        return None
    if not all(abs(cx) < half_x and abs(cy) < half_y for cx, cy in board.corners()):
        return None
    return board


def _placement_box_fits(config: SimConfig, board: Board, half_x: float, half_y: float) -> bool:
    tags = config.tags
    nx, ny = board.normal
    ax, ay = board.along
    for out in (tags.place_near, tags.place_far):
        for side in (-tags.place_half_width, tags.place_half_width):
            px = board.x + nx * out + ax * side
            py = board.y + ny * out + ay * side
            if abs(px) > half_x or abs(py) > half_y:
                return False
    return True


def _draw_tube_spot(config: SimConfig, rng: np.random.Generator, boards: list[Board],
                    tubes: dict[str, tuple[float, float]], robot: tuple[float, float, float],
                    half_x: float, half_y: float) -> tuple[float, float]:
    clearance = config.tubes.clearance
    span_x, span_y = half_x - clearance, half_y - clearance
    if span_x > 0 and span_y > 0:
        for _ in range(_ATTEMPTS):
            x, y = float(rng.uniform(-span_x, span_x)), float(rng.uniform(-span_y, span_y))
            if math.hypot(x - robot[0], y - robot[1]) < clearance:
                continue
            if any(math.hypot(x - tx, y - ty) < clearance for tx, ty in tubes.values()):
                continue
            if any(board.distance_to(x, y) < clearance for board in boards):
                continue
            return (x, y)
    raise LayoutError(f"no tube spot {clearance} m clear of walls, boards, tubes and the robot start "
                      f"in a {2 * half_x} x {2 * half_y} m arena")
