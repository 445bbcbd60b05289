"""The arena search: each move goes to the reachable spot farthest from every place
looked from, as far as the lidar shows room, and the search ends once the arena is
covered."""
import math

import pytest

from bt_executor.mission.arena_search import ArenaSearchController, next_search_spot
from bt_executor.mission.base_control import Outcome
from bt_executor.motion.loop_latency import LoopLatency
from bt_executor.robot.pose_history import Pose2D
from observations import observation
from scripted_robot import FakeClock, ScriptedRobot


def _open(distance):
    return lambda bearing: distance


def test_with_nowhere_looked_from_yet_it_takes_the_longest_move(parameters):
    search = parameters.mission.search
    free = {0.0: 0.9}
    spot = next_search_spot(Pose2D(0.0, 0.0, 0.0), lambda bearing: free.get(round(bearing, 6), 3.0), (), search)

    assert spot is not None and spot[1] == pytest.approx(search.arena_move)


def test_it_moves_away_from_the_places_already_looked_from(parameters):
    search = parameters.mission.search
    # Looked from 0.6 m east and 0.6 m north of here: the best spot lies south-west.
    bearing, distance = next_search_spot(Pose2D(0.0, 0.0, 0.0), _open(3.0), [(0.6, 0.0), (0.0, 0.6)], search)

    assert bearing == pytest.approx(-0.75 * math.pi) and distance == pytest.approx(search.arena_move)


def test_the_move_stops_short_of_what_the_lidar_shows_ahead(parameters):
    search = parameters.mission.search
    bearing, distance = next_search_spot(Pose2D(0.0, 0.0, 0.0), _open(1.0), [(0.0, 0.0)], search)

    assert distance == pytest.approx(1.0 - search.vantage_clearance)


def test_once_no_spot_gains_enough_distance_the_arena_counts_as_searched(parameters):
    search = parameters.mission.search
    # A small room: no move reaches arena_min_gain from where it looked.
    short = search.vantage_clearance + 0.5 * search.arena_min_gain

    assert next_search_spot(Pose2D(0.0, 0.0, 0.0), _open(short), [(0.0, 0.0)], search) is None


def test_the_controller_fails_with_the_reason_when_the_arena_is_searched(parameters):
    control = parameters.mission.motion_control
    controller = ArenaSearchController(parameters=parameters, latency=LoopLatency(
        memory_s=control.latency_memory_s, max_gain_latency=control.max_gain_latency))
    robot = ScriptedRobot(FakeClock(), parameters)
    robot.scene.wall_range = 0.6
    controller.reset(0.0, [(0.0, 0.0), (0.1, 0.0)])

    step = controller.step(observation(robot, 0.1, front=parameters.geometry.scan_front_angle, seeing=False))

    assert step.outcome is Outcome.FAILED
    assert step.message == (f"the arena is searched: no reachable spot {parameters.mission.search.arena_min_gain:.2f} m"
                            " from all 2 places looked around from")
