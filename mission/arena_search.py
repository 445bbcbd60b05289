"""A systematic search of the arena, for a tube or tag not found from a few vantage
points: move to the reachable spot farthest from every place a look-around has already
turned at, look around there, and go on until no spot adds enough new ground.

Moving each time to the spot farthest from all places looked from (farthest-point
coverage) spreads the look-arounds over the arena without a map: the tree knows the
arena only through its lidar, and the arena may be any shape.
"""
from __future__ import annotations

import math
from typing import Callable, Sequence

from bt_executor.mission.base_control import BaseObservation
from bt_executor.mission.mission_config import SearchConfig
from bt_executor.mission.parameters import Parameters
from bt_executor.mission.vantage_control import VantageController
from bt_executor.motion.loop_latency import LoopLatency
from bt_executor.robot.pose_history import Pose2D, wrap_angle


def next_search_spot(pose: Pose2D, free_along: Callable[[float], float],
                     looked_from: Sequence[tuple[float, float]], search: SearchConfig) -> tuple[float, float] | None:
    """Returns the robot-frame bearing and distance of the next spot to look around
    from, or ``None`` when the arena is covered (no reachable spot is ``arena_min_gain``
    farther than that from every place looked from).

    Args:
        pose: where the robot stands (odometry frame).
        free_along: for a robot-frame bearing, how far the robot's width is free.
        looked_from: odometry-frame points where look-arounds turned.
        search: ``arena_move`` (the longest move), ``vantage_clearance`` (room left
            beyond it), ``vantage_min_move``, ``vantage_candidates``, ``arena_min_gain``.
    """
    best: tuple[tuple[float, float, float], float, float] | None = None
    for index in range(search.vantage_candidates):
        bearing = wrap_angle(2.0 * math.pi * index / search.vantage_candidates)
        distance = min(search.arena_move, free_along(bearing) - search.vantage_clearance)
        if distance < search.vantage_min_move:
            continue
        heading = pose.yaw + bearing
        end = (pose.x + distance * math.cos(heading), pose.y + distance * math.sin(heading))
        away = [math.hypot(end[0] - x, end[1] - y) for x, y in looked_from]
        gain = min(away, default=math.inf)
        # Moves as far from the nearest place looked from (often the one the robot
        # stands at) tie: the one farther from them all on average, then the longer
        # one, sees more that was not in view.
        score = (gain, sum(away) / len(away) if away else 0.0, distance)
        if gain >= search.arena_min_gain and (best is None or score > best[0]):
            best = (score, bearing, distance)
    return None if best is None else (best[1], best[2])


class ArenaSearchController(VantageController):
    """Drives to the next search spot (``next_search_spot``) as a vantage move does:
    turn towards it, then drive, stopping short of anything ahead. Fails when the
    arena is covered, or the move takes too long.

    Args:
        parameters: the mission's parameters.
        latency: the loop latency the leaf measures as it sends commands.
    """

    def __init__(self, *, parameters: Parameters, latency: LoopLatency) -> None:
        super().__init__(parameters=parameters, latency=latency)
        self.reach = self.search.arena_move + self.search.vantage_clearance
        self.looked_from: tuple[tuple[float, float], ...] = ()

    def reset(self, now: float, looked_from: Sequence[tuple[float, float]] = ()) -> None:
        """Starts a new move at ``now``, away from the places looked from so far."""
        super().reset(now)
        self.looked_from = tuple(looked_from)

    def _choose_direction(self, seen: BaseObservation) -> tuple[float, float] | None:
        return next_search_spot(seen.pose, lambda bearing: self._free_along(bearing, seen), self.looked_from,
                                self.search)

    def _no_choice(self) -> str:
        return (f"the arena is searched: no reachable spot {self.search.arena_min_gain:.2f} m from "
                f"all {len(self.looked_from)} places looked around from")
