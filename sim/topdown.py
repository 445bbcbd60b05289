"""A top-down picture of a world for reports and debugging: arena, boards with their ids
and placement boxes, tubes (fallen ones crossed, the held one ringed), the robot with its
heading and gripper, and the path it drove."""
from __future__ import annotations

import math
from typing import Sequence

import cv2
import numpy as np

from bt_executor.sim.world import SimWorld

_FLOOR = (236, 238, 240)
_WALL = (90, 90, 90)
_BOARD = (40, 40, 40)
_BOX = (150, 190, 150)
_PATH = (200, 120, 40)
_ROBOT = (70, 70, 70)
_TEXT = (30, 30, 30)


def render_topdown(world: SimWorld, path: Sequence[tuple[float, float]] | None = None) -> np.ndarray:
    """Draws the world from above.

    Args:
        world: the world to draw.
        path: robot path as ``(x, y)`` points; ``None`` uses the path the world recorded.

    Returns:
        A BGR image, x to the right and y up.
    """
    config = world.config
    scale = config.topdown.pixels_per_metre
    margin = config.topdown.margin
    layout = world.layout
    width = int(round(2 * layout.half_x * scale)) + 2 * margin
    height = int(round(2 * layout.half_y * scale)) + 2 * margin
    image = np.full((height, width, 3), _FLOOR, dtype=np.uint8)

    def px(x: float, y: float) -> tuple[int, int]:
        return (int(round(margin + (x + layout.half_x) * scale)), int(round(margin + (layout.half_y - y) * scale)))

    cv2.rectangle(image, px(-layout.half_x, layout.half_y), px(layout.half_x, -layout.half_y), _WALL, 3)
    for obstacle in layout.obstacles:
        cv2.fillConvexPoly(image, np.array([px(*c) for c in obstacle.corners()], dtype=np.int32),
                           tuple(int(c) for c in obstacle.bgr), cv2.LINE_AA)
    tags = config.tags
    for board in layout.boards:
        nx, ny = board.normal
        ax, ay = board.along
        box = [(board.x + nx * out + ax * side, board.y + ny * out + ay * side)
               for out, side in ((tags.place_near, -tags.place_half_width), (tags.place_far, -tags.place_half_width),
                                 (tags.place_far, tags.place_half_width), (tags.place_near, tags.place_half_width))]
        cv2.polylines(image, [np.array([px(*p) for p in box], dtype=np.int32)], True, _BOX, 1, cv2.LINE_AA)
        corners = np.array([px(*c) for c in board.corners()], dtype=np.int32)
        cv2.fillConvexPoly(image, corners, _BOARD, cv2.LINE_AA)
        beside = board.width / 2.0 + 0.08
        label = px(board.x + ax * beside + nx * 0.05, board.y + ay * beside + ny * 0.05)
        cv2.putText(image, str(board.tag_id), (label[0] - 6, label[1] + 6), cv2.FONT_HERSHEY_SIMPLEX, 0.6, _TEXT, 2,
                    cv2.LINE_AA)

    points = list(world.path if path is None else path)
    if len(points) >= 2:
        cv2.polylines(image, [np.array([px(*p) for p in points], dtype=np.int32)], False, _PATH, 2, cv2.LINE_AA)

    radius_px = max(2, int(round(config.tubes.radius * scale)))
    for name, state in world.tube_states().items():
        colour = tuple(int(c) for c in config.tubes.colours_bgr[name])
        centre = px(state.x, state.y)
        if state.standing:
            cv2.circle(image, centre, radius_px + 1, colour, -1, cv2.LINE_AA)
            if state.held:
                cv2.circle(image, centre, radius_px + 5, _TEXT, 1, cv2.LINE_AA)
        else:
            heading = state.fallen_heading
            half = config.tubes.height / 2.0
            a = px(state.x - math.cos(heading) * half, state.y - math.sin(heading) * half)
            b = px(state.x + math.cos(heading) * half, state.y + math.sin(heading) * half)
            cv2.line(image, a, b, colour, 2 * radius_px, cv2.LINE_AA)
            cv2.drawMarker(image, centre, _TEXT, cv2.MARKER_TILTED_CROSS, 10, 2)

    x, y, yaw = world.robot_pose()
    body = int(round(config.base.body_radius * scale))
    cv2.circle(image, px(x, y), body, _ROBOT, 2, cv2.LINE_AA)
    nose = px(x + math.cos(yaw) * config.base.body_radius, y + math.sin(yaw) * config.base.body_radius)
    cv2.line(image, px(x, y), nose, _ROBOT, 2, cv2.LINE_AA)
    gx, gy, _ = world.gripper_position()
    cv2.circle(image, px(gx, gy), 3, _TEXT, -1, cv2.LINE_AA)
    placement = " ".join(f"{name}:{tag or '-'}" for name, tag in zip(config.tubes.names, world.placement()))
    cv2.putText(image, f"t={world.time:.1f}s  {placement}", (margin, margin - 7), cv2.FONT_HERSHEY_SIMPLEX, 0.45,
                _TEXT, 1, cv2.LINE_AA)
    return image
