"""The loop latency: measured from the tick's wait and the odometry's age, it limits the
gains and the creep speed near a goal only when the loop is slow."""
from __future__ import annotations

import math

import pytest

from bt_executor.motion.loop_latency import LoopLatency


def _latency(**observations) -> LoopLatency:
    latency = LoopLatency(memory_s=3.0, max_gain_latency=0.6)
    latency.observe(0.0, **observations)
    return latency


def test_a_tick_of_wait_and_the_odometry_age_both_ways_make_the_latency():
    assert _latency(odometry_age=0.3, command_gap=0.05).value == pytest.approx(0.65)


def test_a_peak_is_kept_and_decays_over_the_memory():
    latency = _latency(odometry_age=0.3, command_gap=0.05)
    assert latency.observe(0.05, odometry_age=0.0, command_gap=0.05) == pytest.approx(0.65 * math.exp(-0.05 / 3.0))
    assert latency.observe(30.0, odometry_age=0.0, command_gap=0.05) == pytest.approx(0.05)


def test_on_a_quick_loop_the_gains_and_speeds_are_left_alone():
    quick = _latency(odometry_age=0.02, command_gap=0.05)
    assert quick.gain(1.6) == 1.6
    assert quick.creep_speed(0.03, tolerance=0.004) == 0.03
    assert quick.settle_speed(0.01, tolerance=0.004, speed=0.03) == 0.03


def test_on_a_slow_loop_gain_times_latency_is_capped():
    slow = _latency(odometry_age=0.3, command_gap=0.05)
    assert slow.gain(1.6) == pytest.approx(0.6 / 0.65)
    assert slow.gain(0.5) == 0.5


def test_on_a_slow_loop_the_creep_cannot_overshoot_the_tolerance_in_one_latency():
    slow = _latency(odometry_age=0.3, command_gap=0.05)
    assert slow.creep_speed(0.03, tolerance=0.004) * slow.value == pytest.approx(0.004)
    # Far off the goal the speed is proportional to what is left; close, it creeps.
    assert slow.settle_speed(0.02, tolerance=0.004, speed=0.25) == pytest.approx(0.6 / 0.65 * 0.02)
    assert slow.settle_speed(0.002, tolerance=0.004, speed=0.25) == pytest.approx(0.004 / 0.65)
    assert slow.settle_speed(2.0, tolerance=0.004, speed=0.25) == 0.25
