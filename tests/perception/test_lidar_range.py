"""The range at a robot-frame bearing from a TurtleBot 4 scan: the RPLIDAR is turned
by +pi/2, so the robot's front is at -pi/2 in the scan; invalid readings are ignored
and one stray short echo cannot stop the robot."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bt_executor.perception.lidar_range import range_at_bearing
from bt_executor.robot.types import LaserScan

ANGLE_MIN = -3.124139  # as the RPLIDAR A1 driver reports it
BEAMS = 1080
INCREMENT = (math.pi - ANGLE_MIN) / (BEAMS - 1)
FRONT = -math.pi / 2  # the stock mount's robot front in the scan (robot_geometry.yaml)


def _scan(ranges: np.ndarray, angle_min: float = ANGLE_MIN, increment: float = INCREMENT) -> LaserScan:
    return LaserScan(stamp=0.0, angle_min=angle_min, angle_increment=increment, range_min=0.15,
                     range_max=12.0, ranges=np.asarray(ranges, dtype=np.float32))


def _index(scan_angle: float) -> int:
    return int(round((scan_angle - ANGLE_MIN) / INCREMENT)) % BEAMS


def _open_room() -> np.ndarray:
    return np.full(BEAMS, 5.0)


def test_straight_ahead_reads_the_beam_at_minus_pi_over_2_in_the_scan():
    ranges = _open_room()
    ranges[_index(-math.pi / 2) - 3 : _index(-math.pi / 2) + 4] = 0.4
    assert range_at_bearing(_scan(ranges), 0.0, math.radians(2), front_angle_rad=FRONT) == pytest.approx(0.4)
    assert range_at_bearing(_scan(ranges), math.pi / 2, math.radians(2), front_angle_rad=FRONT) == pytest.approx(5.0)


def test_left_is_scan_angle_zero_and_right_sits_on_the_scan_seam_at_plus_minus_pi():
    ranges = _open_room()
    ranges[_index(0.0) - 2 : _index(0.0) + 3] = 1.0
    ranges[:3] = 2.0  # the right side: first beams after angle_min ...
    ranges[-3:] = 2.0  # ... and last beams before angle_max
    scan = _scan(ranges)
    assert range_at_bearing(scan, math.pi / 2, math.radians(1), front_angle_rad=FRONT) == pytest.approx(1.0)
    assert range_at_bearing(scan, -math.pi / 2, math.radians(1), front_angle_rad=FRONT) == pytest.approx(2.0)


def test_the_mounting_is_a_parameter():
    ranges = _open_room()
    ranges[_index(0.0) - 2 : _index(0.0) + 3] = 0.8
    assert range_at_bearing(_scan(ranges), 0.0, math.radians(1), front_angle_rad=0.0) == pytest.approx(0.8)


def test_inf_nan_zero_and_readings_outside_the_sensor_range_are_ignored():
    ranges = _open_room()
    front = _index(-math.pi / 2)
    ranges[front - 5 : front + 6] = [np.inf, np.nan, 0.0, 0.05, 0.149, 0.7, 0.71, 13.0, -1.0, np.nan, np.inf]
    assert range_at_bearing(_scan(ranges), 0.0, math.radians(3), front_angle_rad=FRONT) == pytest.approx(0.71)


def test_a_window_without_a_valid_reading_is_infinitely_far():
    ranges = _open_room()
    front = _index(-math.pi / 2)
    ranges[front - 20 : front + 21] = np.inf  # 5 degrees is 15 beams either side
    assert range_at_bearing(_scan(ranges), 0.0, math.radians(5), front_angle_rad=FRONT) == math.inf
    assert range_at_bearing(_scan(np.array([])), 0.0, 0.1, front_angle_rad=FRONT) == math.inf


def test_one_stray_short_echo_is_outvoted_but_a_second_beam_confirms_an_obstacle():
    ranges = _open_room()
    front = _index(-math.pi / 2)
    ranges[front + 2] = 0.2
    assert range_at_bearing(_scan(ranges), 0.0, math.radians(5), front_angle_rad=FRONT) == pytest.approx(5.0)
    ranges[front - 1] = 0.25
    assert range_at_bearing(_scan(ranges), 0.0, math.radians(5), front_angle_rad=FRONT) == pytest.approx(0.25)


def test_a_zero_window_reads_the_nearest_beam_only():
    ranges = np.linspace(1.0, 6.0, BEAMS)
    expected = ranges[_index(-math.pi / 2)]
    assert range_at_bearing(_scan(ranges), 0.0, 0.0, front_angle_rad=FRONT) == pytest.approx(expected)


def test_a_clockwise_scan_is_read_by_its_own_angles():
    ranges = _open_room()
    clockwise_min = math.pi
    front = int(round((clockwise_min - (-math.pi / 2)) / INCREMENT))  # -pi/2 reached going clockwise
    ranges[front - 2 : front + 3] = 0.6
    scan = _scan(ranges, angle_min=clockwise_min, increment=-INCREMENT)
    assert range_at_bearing(scan, 0.0, math.radians(1), front_angle_rad=FRONT) == pytest.approx(0.6)


@pytest.mark.parametrize("increment", [0.0, math.nan, math.inf])
def test_a_scan_without_a_usable_increment_is_refused(increment):
    with pytest.raises(ValueError, match="angle_increment"):
        range_at_bearing(_scan(_open_room(), increment=increment), 0.0, 0.1, front_angle_rad=FRONT)


def test_a_negative_window_is_refused():
    with pytest.raises(ValueError, match="window_rad"):
        range_at_bearing(_scan(_open_room()), 0.0, -0.1, front_angle_rad=FRONT)


@settings(max_examples=60, deadline=None)
@given(
    bearing=st.floats(-math.pi, math.pi),
    window=st.floats(0.0, 0.5),
    seed=st.integers(0, 2**32 - 1),
)
def test_the_result_is_the_second_nearest_valid_reading_within_the_window(bearing, window, seed):
    rng = np.random.default_rng(seed)
    ranges = rng.uniform(0.0, 14.0, BEAMS)
    ranges[rng.random(BEAMS) < 0.1] = np.nan
    ranges[rng.random(BEAMS) < 0.1] = np.inf
    scan = _scan(ranges)
    angles = ANGLE_MIN + INCREMENT * np.arange(BEAMS)
    offsets = np.abs((angles - (bearing - math.pi / 2) + math.pi) % (2 * math.pi) - math.pi)
    in_window = (offsets <= window) | (offsets == offsets.min())
    stored = scan.ranges.astype(np.float64)
    valid = np.isfinite(stored) & (stored >= 0.15) & (stored <= 12.0)
    readings = np.sort(stored[in_window & valid])
    expected = math.inf if readings.size == 0 else readings[min(1, readings.size - 1)]
    assert range_at_bearing(scan, bearing, window, front_angle_rad=FRONT) == pytest.approx(expected)
