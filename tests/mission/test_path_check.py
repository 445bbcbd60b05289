"""The lidar's view of the path: obstacles in the corridor ahead, the way past them,
and a board's face."""
import math

import numpy as np
import pytest

from bt_executor.mission.path_check import (
    Surface, corridor_obstacle, detour_bearing, pass_side, room_ahead, scan_points, surface_normal,
)
from bt_executor.robot.types import LaserScan

FRONT = -math.pi / 2


def _scan(range_at):
    increment = 2 * math.pi / 360
    angles = -3.1241390705108643 + increment * np.arange(360)
    return LaserScan(0.0, -3.1241390705108643, increment, 0.15, 12.0,
                     np.array([range_at(math.atan2(math.sin(a - FRONT), math.cos(a - FRONT))) for a in angles]))


def _tube_at(x, y, radius=0.0225, beyond=3.0):
    def range_at(bearing):
        along = x * math.cos(bearing) + y * math.sin(bearing)
        across = -x * math.sin(bearing) + y * math.cos(bearing)
        return along - math.sqrt(radius ** 2 - across ** 2) if along > 0 and abs(across) < radius else beyond
    return range_at


def _points(scan, avoidance):
    """The scan's robot-frame points, lone spikes dropped."""
    return scan_points(scan, FRONT, avoidance.spike_gap)


@pytest.fixture
def avoidance(parameters):
    return parameters.mission.avoidance


def test_a_tube_just_right_of_the_path_is_in_the_corridor_and_passed_on_its_left(avoidance):
    obstacle = corridor_obstacle(_points(_scan(_tube_at(0.6, -0.1)), avoidance), 1.0, avoidance)

    assert obstacle.ahead == pytest.approx(0.58, abs=0.02)
    assert obstacle.right < obstacle.left < 0.0
    side = pass_side(obstacle, target_bearing=0.0, clearance=0.25)
    assert side == 1.0
    heading = detour_bearing(obstacle, side, 0.0, 0.25, max_detour=0.5)
    assert 0.0 < heading <= 0.5


def test_nothing_beyond_the_target_or_outside_the_corridor_counts(avoidance):
    assert corridor_obstacle(_points(_scan(_tube_at(0.6, -0.4)), avoidance), 1.0, avoidance) is None
    assert corridor_obstacle(_points(_scan(_tube_at(1.4, 0.0)), avoidance), 1.0, avoidance) is None


def test_the_detour_is_capped_so_the_target_stays_in_view(avoidance):
    obstacle = corridor_obstacle(_points(_scan(_tube_at(0.3, 0.0)), avoidance), 1.0, avoidance)

    assert detour_bearing(obstacle, -1.0, 0.1, 0.25, max_detour=0.5) == pytest.approx(-0.4)


def test_a_wall_s_normal_points_back_at_the_robot():
    # A wall along x = 1, seen from the origin: its normal is -x.
    scan = _scan(lambda bearing: 1.0 / math.cos(bearing) if abs(bearing) < 1.2 else 5.0)
    normal = surface_normal(scan_points(scan, FRONT, 0.05), (1.0, 0.3), radius=0.25, min_points=5)
    assert normal == pytest.approx((-1.0, 0.0), abs=0.02)
    assert surface_normal(scan_points(scan, FRONT, 0.05), (3.0, 3.0), radius=0.25, min_points=5) is None


def test_a_lone_lidar_spike_is_not_an_obstacle(avoidance):
    spike_bearing = 0.02

    def spiky(bearing):
        return 0.4 if abs(bearing - spike_bearing) < 0.008 else 3.0

    scan = _scan(spiky)
    assert sum(r < 1.0 for r in scan.ranges) == 1
    assert corridor_obstacle(_points(scan, avoidance), 1.0, avoidance) is None


def _wall(direction, distance, beyond=5.0):
    """A straight wall whose nearest point is ``distance`` away along ``direction``."""
    def range_at(bearing):
        facing = math.cos(bearing - direction)
        return distance / facing if facing > 0.05 else beyond
    return range_at


def test_the_target_boards_own_wall_seen_obliquely_is_not_in_the_way(avoidance):
    direction, distance = -0.6, 0.6
    scan = _scan(_wall(direction, distance))
    on_wall = Surface(point=(distance * math.cos(direction), distance * math.sin(direction)),
                      normal=(-math.cos(direction), -math.sin(direction)))

    assert corridor_obstacle(_points(scan, avoidance), 1.0, avoidance) is not None
    assert corridor_obstacle(_points(scan, avoidance), 1.0, avoidance, surface=on_wall) is None


def test_a_tube_before_the_targets_wall_is_still_in_the_way(avoidance):
    direction, distance = -0.6, 0.6
    wall, tube = _wall(direction, distance), _tube_at(0.4, 0.05)
    scan = _scan(lambda bearing: min(wall(bearing), tube(bearing)))
    on_wall = Surface(point=(distance * math.cos(direction), distance * math.sin(direction)),
                      normal=(-math.cos(direction), -math.sin(direction)))

    obstacle = corridor_obstacle(_points(scan, avoidance), 1.0, avoidance, surface=on_wall)

    assert obstacle is not None and obstacle.ahead == pytest.approx(0.4 - 0.0225, abs=0.01)


def test_the_room_ahead_is_how_far_the_swept_circle_goes_before_touching_a_point():
    points = np.array([[0.5, 0.0], [0.4, 0.15], [0.3, 0.25], [-0.1, 0.0], [0.05, 0.02]])

    # The point 0.15 m aside touches a 0.19 m circle 0.117 m before the centre is level
    # with it; the one 0.25 m aside is never touched, the one behind is left behind,
    # and the reading 5 cm ahead of the centre is the robot's own.
    room = room_ahead(points, 0.19, own_range=0.12)
    assert (room.ahead, room.lateral, room.forward) == (pytest.approx(0.4 - math.sqrt(0.19 ** 2 - 0.15 ** 2)), 0.15,
                                                        0.4)
    assert room_ahead(points[2:], 0.19, own_range=0.12).ahead == math.inf
    # Beside the front of the body: driving on, the body would clip it.
    assert room_ahead(np.array([[0.06, 0.15]]), 0.19, own_range=0.12).ahead < 0.0


def test_a_wall_met_at_a_slant_leaves_less_room_than_its_range_ahead():
    direction, distance = -0.7, 0.25
    points = scan_points(_scan(_wall(direction, distance)), FRONT, 0.05)

    room = room_ahead(points, 0.19, own_range=0.12)

    # The body reaches the wall when its centre is 0.19 m off it: after
    # (0.25 - 0.19) / cos(0.7) of forward travel, at a point on its right.
    assert room.ahead == pytest.approx((distance - 0.19) / math.cos(direction), abs=0.01) and room.lateral < 0.0
