"""The oracle bound of a world: the shortest time a robot that knows the ground truth
could take for a plan, so a mission's sim seconds can be judged against what the world
allows (issue 18). Bench only: the tree never reads it.

For each planned ``(colour, tag)`` step, from the robot's pose:

- approach: drive to a grasp pose, the tube at the gripper's reach straight ahead;
- grasp: arm to pre-grasp, down to grasp, gripper closed until it stalls on the tube,
  lifted straight into the carry pose;
- carry: drive to a place pose, the gripper above a spot in the tag's placement box;
- place: arm to place, gripper open, arm lifted clear, back away until the fingers
  clear the tube, arm stowed.

Drives follow the shortest collision-free path of a visibility graph over the boards
and tubes inflated by the body's radius, inside the walls; each straight segment is a
trapezoidal profile at the base's speed and acceleration limits (``config/base.yaml``),
driven forward or backward whichever turns less, with turns on the spot between
segments at its angular limits. Arm and gripper motions take the time of the
project's ruckig plans at ``config/arm.yaml``'s limits, from rest to rest.

What it leaves out, so the tree can only be slower: no search (it knows where every
tube and board is), no perception, no settling or checks (no grasp verification, no
hold, no look at the placement), no recoveries, no faults, and no tolerance margins.
What it keeps that a cleverer robot might shave off: turns are on the spot rather than
arcs blended into the drive, and the base stands still while the arm moves.
"""
from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bt_executor.motion.arm_config import ArmConfig, load_arm_config
from bt_executor.motion.arm_trajectory import JointKinematicState, plan_arm_motion
from bt_executor.motion.base_velocity import BaseLimits, load_base_limits
from bt_executor.motion.gripper_motion import plan_gripper_motion
from bt_executor.qtable.planner import PlannedAction
from bt_executor.sim.arm import gripper_pose
from bt_executor.sim.geometry import wrap_angle
from bt_executor.sim.layout import Board
from bt_executor.sim.world import SimWorld

PHASES = ("approach", "grasp", "carry", "place")
# The pose the tree carries a tube in (mission.yaml's arm.carry_pose).
_CARRY_POSE = "stow"
# Polygon sides per quarter circle of an inflated corner, and of a whole inflated tube.
_CORNER_SIDES = 3
_TUBE_SIDES = 16
# Headings a grasp pose may face the tube from; spots and headings of a place pose.
_GRASP_HEADINGS = 32
_PLACE_SPOTS_OUT = 4
_PLACE_SPOTS_ALONG = 5
_PLACE_HEADING_OFFSETS = (-0.6, -0.3, 0.0, 0.3, 0.6)
_EPS = 1e-9

Point = tuple[float, float]
Pose = tuple[float, float, float]


@dataclass(frozen=True)
class OracleLimits:
    """The limits the oracle drives and moves the arm at."""

    base: BaseLimits
    arm: ArmConfig

    @classmethod
    def load(cls) -> OracleLimits:
        """The shipped limits: ``config/base.yaml`` and ``config/arm.yaml``."""
        return cls(base=load_base_limits(), arm=load_arm_config())


@dataclass(frozen=True)
class Leg:
    """One part of the oracle's mission: a drive (with its path) or an arm or gripper motion."""

    phase: str
    what: str
    seconds: float
    path: tuple[Point, ...] = ()


@dataclass(frozen=True)
class OracleBound:
    """The oracle's mission for one world, leg by leg."""

    legs: tuple[Leg, ...]

    @property
    def seconds(self) -> float:
        """The bound: the whole mission's seconds."""
        return sum(leg.seconds for leg in self.legs)

    @property
    def phases(self) -> dict[str, float]:
        """Seconds per phase (``PHASES``)."""
        split = dict.fromkeys(PHASES, 0.0)
        for leg in self.legs:
            split[leg.phase] += leg.seconds
        return split


def trapezoid_seconds(distance: float, max_speed: float, max_acceleration: float) -> float:
    """Time to cover ``distance`` from rest to rest at the speed and acceleration limits."""
    distance = abs(distance)
    if distance * max_acceleration >= max_speed * max_speed:
        return distance / max_speed + max_speed / max_acceleration
    return 2.0 * math.sqrt(distance / max_acceleration)


def inflate_polygon(corners: Sequence[Point], radius: float) -> np.ndarray:
    """A convex polygon grown by ``radius`` (its Minkowski sum with a disc), as the
    counter-clockwise polygon whose sides touch the rounded corners from outside."""
    points = np.asarray(corners, dtype=float)
    x, y = points[:, 0], points[:, 1]
    if np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y) < 0.0:
        points = points[::-1]
    count = len(points)
    vertices = []
    for i in range(count):
        before, here, after = points[i - 1], points[i], points[(i + 1) % count]
        start = _outward_angle(before, here)
        sweep = wrap_angle(_outward_angle(here, after) - start) % (2.0 * math.pi)
        step = sweep / _CORNER_SIDES
        reach = radius / math.cos(step / 2.0)
        for j in range(_CORNER_SIDES):
            angle = start + (j + 0.5) * step
            vertices.append((here[0] + reach * math.cos(angle), here[1] + reach * math.sin(angle)))
    return np.array(vertices)


def inflate_circle(centre: Point, radius: float) -> np.ndarray:
    """A disc as the counter-clockwise polygon whose sides touch it from outside."""
    reach = radius / math.cos(math.pi / _TUBE_SIDES)
    angles = np.arange(_TUBE_SIDES) * (2.0 * math.pi / _TUBE_SIDES)
    return np.column_stack((centre[0] + reach * np.cos(angles), centre[1] + reach * np.sin(angles)))


def _outward_angle(a: np.ndarray, b: np.ndarray) -> float:
    """Direction of the outward normal of edge a->b of a counter-clockwise polygon."""
    return math.atan2(-(b[0] - a[0]), b[1] - a[1])


class FreeSpace:
    """Where the robot's centre may go: inside the walls by the body's radius and
    outside every obstacle inflated by it (convex counter-clockwise polygons).

    Args:
        half_x, half_y: the arena's half sizes.
        body_radius: the robot body's radius.
        obstacles: the inflated obstacles.
    """

    def __init__(self, half_x: float, half_y: float, body_radius: float, obstacles: Sequence[np.ndarray]) -> None:
        self.limit_x, self.limit_y = half_x - body_radius, half_y - body_radius
        self.obstacles = list(obstacles)
        self._normals = []
        for polygon in self.obstacles:
            edges = np.roll(polygon, -1, axis=0) - polygon
            normals = np.column_stack((edges[:, 1], -edges[:, 0]))
            normals /= np.linalg.norm(normals, axis=1, keepdims=True)
            projections = polygon @ normals.T
            self._normals.append((normals, projections.min(axis=0), projections.max(axis=0)))

    def contains(self, point: Point) -> bool:
        """Whether the robot's centre may be at ``point``."""
        x, y = point
        if abs(x) > self.limit_x + _EPS or abs(y) > self.limit_y + _EPS:
            return False
        return not any(np.all(normals @ (x, y) < highs - _EPS) for normals, _, highs in self._normals)

    def blocked(self, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
        """Which segments (rows of ``starts`` to ``ends``) pass through an obstacle's
        inside; touching one along its edge or at a corner is free. Both ends lie
        inside the walls, so a segment between them does too."""
        lengths = np.linalg.norm(ends - starts, axis=1)
        across = np.column_stack((-(ends - starts)[:, 1], (ends - starts)[:, 0])) / np.maximum(lengths, _EPS)[:, None]
        blocked = np.zeros(len(starts), dtype=bool)
        for polygon, (normals, lows, highs) in zip(self.obstacles, self._normals):
            a, b = starts @ normals.T, ends @ normals.T
            apart = np.any((np.maximum(a, b) <= lows + _EPS) | (np.minimum(a, b) >= highs - _EPS), axis=1)
            spread = polygon @ across.T
            offset = np.einsum("ij,ij->i", starts, across)
            apart |= (lengths > _EPS) & ((offset <= spread.min(axis=0) + _EPS) | (offset >= spread.max(axis=0) - _EPS))
            blocked |= ~apart
        return blocked

    def shortest_paths(self, start: Point) -> _ShortestPaths:
        """Shortest collision-free paths from ``start`` to the graph's corners."""
        corners = [start] + [tuple(v) for polygon in self.obstacles for v in polygon if self.contains(tuple(v))]
        nodes = np.array(corners, dtype=float)
        count = len(nodes)
        rows, cols = np.triu_indices(count, k=1)
        free = ~self.blocked(nodes[rows], nodes[cols])
        lengths = np.linalg.norm(nodes[rows] - nodes[cols], axis=1)
        neighbours: list[list[tuple[int, float]]] = [[] for _ in range(count)]
        for i, j, length in zip(rows[free], cols[free], lengths[free]):
            neighbours[i].append((j, length))
            neighbours[j].append((i, length))
        distance = np.full(count, math.inf)
        previous = np.full(count, -1)
        distance[0] = 0.0
        queue = [(0.0, 0)]
        while queue:
            seen, node = heapq.heappop(queue)
            if seen > distance[node]:
                continue
            for other, length in neighbours[node]:
                if seen + length < distance[other]:
                    distance[other] = seen + length
                    previous[other] = node
                    heapq.heappush(queue, (seen + length, other))
        return _ShortestPaths(self, nodes, distance, previous)


@dataclass(frozen=True)
class _ShortestPaths:
    space: FreeSpace
    nodes: np.ndarray
    distance: np.ndarray
    previous: np.ndarray

    def path_to(self, goal: Point) -> tuple[Point, ...] | None:
        """The shortest path from the start to ``goal``, or ``None`` when there is none."""
        ends = np.tile(np.asarray(goal, dtype=float), (len(self.nodes), 1))
        costs = self.distance + np.linalg.norm(self.nodes - ends, axis=1)
        costs[self.space.blocked(self.nodes, ends)] = math.inf
        node = int(np.argmin(costs))
        if not math.isfinite(costs[node]):
            return None
        path = [goal]
        while node >= 0:
            path.append(tuple(float(v) for v in self.nodes[node]))
            node = int(self.previous[node])
        return tuple(reversed(path))


def path_seconds(start_yaw: float, path: Sequence[Point], end_yaw: float, limits: BaseLimits) -> float:
    """Time to drive ``path`` from rest at ``start_yaw`` to rest at ``end_yaw``: each
    segment straight, forward or (when allowed) backward, with turns on the spot."""
    def turn(angle: float) -> float:
        return trapezoid_seconds(wrap_angle(angle), limits.max_angular, limits.max_angular_acceleration)

    directions = (0.0, math.pi) if limits.allow_reverse else (0.0,)
    best = {start_yaw: 0.0}
    for (ax, ay), (bx, by) in zip(path, path[1:]):
        length = math.hypot(bx - ax, by - ay)
        if length < _EPS:
            continue
        drive = trapezoid_seconds(length, limits.max_linear, limits.max_linear_acceleration)
        heading = math.atan2(by - ay, bx - ax)
        best = {heading + d: drive + min(t + turn(heading + d - yaw) for yaw, t in best.items()) for d in directions}
    return min(t + turn(end_yaw - yaw) for yaw, t in best.items())


class _Oracle:
    """Walks the plan through the world's ground truth, leg by leg."""

    def __init__(self, world: SimWorld, limits: OracleLimits) -> None:
        config = world.config
        self.world = world
        self.limits = limits
        self.body_radius = config.base.body_radius
        self.tube_radius = config.tubes.radius
        self.grasp_reach = gripper_pose(config.arm.limits.poses["grasp"], config.arm.mount).x
        self.place_reach = gripper_pose(config.arm.limits.poses["place"], config.arm.mount).x
        # Backing away from a released tube until the open fingers clear it.
        self.back_away = config.gripper.contact_radius + self.tube_radius
        self.stall = config.gripper.stall_opening
        self.open = limits.arm.gripper.open
        self.tubes = {name: (state.x, state.y) for name, state in world.tube_states().items()}
        self.pose: Pose = world.robot_pose()
        self.arm = tuple(world.arm_positions())
        self.legs: list[Leg] = []

    def run(self, steps: Sequence[PlannedAction]) -> OracleBound:
        for step in steps:
            self.fetch(step.colour)
            self.deliver(step.colour, self.world.layout.board(step.tag))
        return OracleBound(legs=tuple(self.legs))

    def space(self, without: str | None = None) -> FreeSpace:
        layout = self.world.layout
        obstacles = [inflate_polygon(board.corners(), self.body_radius) for board in layout.boards]
        obstacles += [inflate_circle(spot, self.body_radius + self.tube_radius)
                      for name, spot in self.tubes.items() if name != without]
        return FreeSpace(layout.half_x, layout.half_y, self.body_radius, obstacles)

    def fetch(self, colour: str) -> None:
        tx, ty = self.tubes[colour]
        goals = []
        for i in range(_GRASP_HEADINGS):
            heading = 2.0 * math.pi * i / _GRASP_HEADINGS
            goals.append((tx - self.grasp_reach * math.cos(heading), ty - self.grasp_reach * math.sin(heading), heading))
        self.drive("approach", f"to the {colour} tube", self.space(), goals)
        self.move_arm("grasp", "pre_grasp")
        self.move_arm("grasp", "grasp")
        self.move_gripper("grasp", self.open, self.stall)
        self.move_arm("grasp", _CARRY_POSE)

    def deliver(self, colour: str, board: Board) -> None:
        space = self.space(without=colour)
        tags = self.world.config.tags
        margin = self.tube_radius
        spots = {}
        for out in np.linspace(tags.place_near + margin, tags.place_far - margin, _PLACE_SPOTS_OUT):
            for along in np.linspace(-tags.place_half_width + margin, tags.place_half_width - margin,
                                     _PLACE_SPOTS_ALONG):
                spot = (float(board.x + board.normal[0] * out + board.along[0] * along),
                        float(board.y + board.normal[1] * out + board.along[1] * along))
                for offset in _PLACE_HEADING_OFFSETS:
                    heading = board.facing + math.pi + offset
                    pose = (spot[0] - self.place_reach * math.cos(heading),
                            spot[1] - self.place_reach * math.sin(heading), heading)
                    backed = (pose[0] - self.back_away * math.cos(heading), pose[1] - self.back_away * math.sin(heading))
                    if space.contains(backed):
                        spots[pose] = spot
        pose = self.drive("carry", f"the {colour} tube to tag {board.tag_id}", space, list(spots))
        self.move_arm("place", "place")
        self.move_gripper("place", self.stall, self.open)
        self.move_arm("place", "lift")
        self.tubes[colour] = spots[pose]
        x, y, yaw = pose
        limits = self.limits.base
        self.legs.append(Leg("place", "back away", trapezoid_seconds(
            self.back_away, limits.max_linear, limits.max_linear_acceleration)))
        self.pose = (x - self.back_away * math.cos(yaw), y - self.back_away * math.sin(yaw), yaw)
        self.move_arm("place", "stow")

    def drive(self, phase: str, what: str, space: FreeSpace, goals: Sequence[Pose]) -> Pose:
        """Drives to the goal pose reached soonest; returns it.

        Raises:
            ValueError: no goal pose can be reached.
        """
        x, y, yaw = self.pose
        paths = space.shortest_paths((x, y))
        best: tuple[float, Pose, tuple[Point, ...]] | None = None
        for goal in goals:
            if not space.contains(goal[:2]):
                continue
            path = paths.path_to(goal[:2])
            if path is None:
                continue
            seconds = path_seconds(yaw, path, goal[2], self.limits.base)
            if best is None or seconds < best[0]:
                best = (seconds, goal, path)
        if best is None:
            raise ValueError(f"the oracle finds no collision-free way {what}")
        seconds, goal, path = best
        self.legs.append(Leg(phase, f"drive {what}", seconds, path))
        self.pose = goal
        return goal

    def move_arm(self, phase: str, pose: str) -> None:
        target = self.limits.arm.pose(pose)
        motion = plan_arm_motion(self.limits.arm, JointKinematicState.at_rest(self.arm), target)
        self.legs.append(Leg(phase, f"arm to {pose}", motion.duration))
        self.arm = target

    def move_gripper(self, phase: str, start: float, target: float) -> None:
        motion = plan_gripper_motion(self.limits.arm, start, target)
        self.legs.append(Leg(phase, "gripper open" if target > start else "gripper closed", motion.duration))


def oracle_bound(world: SimWorld, steps: Sequence[PlannedAction], limits: OracleLimits | None = None) -> OracleBound:
    """The oracle's mission for ``steps`` (``qtable.planner.plan``) in ``world`` as it is now.

    Args:
        world: the world; its robot pose, arm and tube positions are the start.
        steps: the planned actions, in order.
        limits: the base and arm limits; ``None`` for the shipped ones.

    Returns:
        The bound, leg by leg.

    Raises:
        ValueError: a tube or a placement box cannot be reached without collision.
    """
    return _Oracle(world, limits or OracleLimits.load()).run(steps)
