"""Planar geometry shared by the renderer, the lidar and the physics: vectorised ray casts
against segments, circles and the arena box, and point-to-shape distances.

Rays are ``p + t * d`` with ``d`` not necessarily unit length, so ``t`` is in units of
``|d|``; the camera uses this to get depth along its optical axis directly.
"""
from __future__ import annotations

import math

import numpy as np


def wrap_angle(angle: float) -> float:
    """Returns ``angle`` wrapped into [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def ray_box_exit(px: float, py: float, dx: np.ndarray, dy: np.ndarray,
                 half_x: float, half_y: float) -> tuple[np.ndarray, np.ndarray]:
    """Casts rays from a point inside the box ``|x| <= half_x, |y| <= half_y`` to its walls.

    Args:
        px, py: ray origin (inside the box).
        dx, dy: ray directions, arrays of the same shape.
        half_x, half_y: the box's half extents.

    Returns:
        ``(t, wall)``: ray parameter of the exit point and the wall hit
        (0: +x, 1: -x, 2: +y, 3: -y).
    """
    with np.errstate(divide="ignore"):
        tx = np.where(dx > 0, (half_x - px) / dx, np.where(dx < 0, (-half_x - px) / dx, np.inf))
        ty = np.where(dy > 0, (half_y - py) / dy, np.where(dy < 0, (-half_y - py) / dy, np.inf))
    hit_x = tx <= ty
    t = np.where(hit_x, tx, ty)
    wall = np.where(hit_x, np.where(dx > 0, 0, 1), np.where(dy > 0, 2, 3))
    return t, wall


def ray_segments(px: float, py: float, dx: np.ndarray, dy: np.ndarray,
                 segments: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Intersects rays with line segments.

    Args:
        px, py: ray origin.
        dx, dy: ray directions, shape (R,).
        segments: shape (S, 4), rows ``ax, ay, bx, by``.

    Returns:
        ``(t, s)`` of shape (S, R): ray parameter (``inf`` where the ray misses or the hit is
        behind the origin) and the position along each segment, 0 at ``a`` and 1 at ``b``.
    """
    ax, ay = segments[:, 0:1], segments[:, 1:2]
    ex, ey = segments[:, 2:3] - ax, segments[:, 3:4] - ay
    wx, wy = ax - px, ay - py
    denom = dx[None, :] * ey - dy[None, :] * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / denom
        t = (wx * ey - wy * ex) * inv
        s = (wx * dy[None, :] - wy * dx[None, :]) * inv
    valid = np.isfinite(t) & (t > 1e-9) & (s >= 0.0) & (s <= 1.0)
    return np.where(valid, t, np.inf), s


def ray_circle(px: float, py: float, dx: np.ndarray, dy: np.ndarray,
               cx: float, cy: float, radius: float) -> np.ndarray:
    """Returns the ray parameter of the first hit on a circle (``inf`` where missed)."""
    mx, my = px - cx, py - cy
    a = dx * dx + dy * dy
    b = mx * dx + my * dy
    c = mx * mx + my * my - radius * radius
    disc = b * b - a * c
    with np.errstate(invalid="ignore"):
        t = (-b - np.sqrt(disc)) / a
    return np.where((disc >= 0.0) & (t > 1e-9), t, np.inf)


def point_segment_distance(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Returns the distance from a point to a segment."""
    ex, ey = bx - ax, by - ay
    length2 = ex * ex + ey * ey
    u = 0.0 if length2 == 0.0 else min(1.0, max(0.0, ((px - ax) * ex + (py - ay) * ey) / length2))
    return math.hypot(px - (ax + u * ex), py - (ay + u * ey))


def point_rectangle_offset(px: float, py: float, centre: tuple[float, float], axis: tuple[float, float],
                           half_along: float, half_across: float) -> tuple[float, tuple[float, float]]:
    """Signed distance from a point to an oriented rectangle, and the outward direction.

    Args:
        px, py: the point.
        centre: rectangle centre.
        axis: unit vector of the rectangle's ``along`` side.
        half_along, half_across: half extents along ``axis`` and across it.

    Returns:
        ``(distance, direction)``: distance to the boundary (negative inside) and the unit
        vector from the rectangle towards the point.
    """
    ux, uy = axis
    rx, ry = px - centre[0], py - centre[1]
    la = rx * ux + ry * uy
    lc = -rx * uy + ry * ux
    qa, qc = abs(la) - half_along, abs(lc) - half_across
    if qa <= 0.0 and qc <= 0.0:
        if qa > qc:
            local = (math.copysign(1.0, la), 0.0)
            distance = qa
        else:
            local = (0.0, math.copysign(1.0, lc))
            distance = qc
    else:
        oa, oc = max(qa, 0.0) * math.copysign(1.0, la), max(qc, 0.0) * math.copysign(1.0, lc)
        distance = math.hypot(oa, oc)
        local = (oa / distance, oc / distance)
    return distance, (local[0] * ux - local[1] * uy, local[0] * uy + local[1] * ux)
