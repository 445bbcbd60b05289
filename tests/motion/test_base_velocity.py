"""Specification of base velocity shaping within the Create 3 limits (config/base.yaml)."""
from __future__ import annotations

import math
import re

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from bt_executor.common.paths import config_file
from bt_executor.motion.base_velocity import BaseLimits, BaseVelocityShaper, load_base_limits

LIMITS = BaseLimits(
    max_linear=0.3, max_angular=1.9, max_linear_acceleration=0.5, max_angular_acceleration=3.0, allow_reverse=True
)
DT = 0.05


def steps_to(shaper: BaseVelocityShaper, linear: float, angular: float, dt: float = DT, limit: int = 1000) -> int:
    """Number of shape calls until the shaped command equals the wanted one."""
    for step in range(1, limit + 1):
        if shaper.shape(linear, angular, dt) == (linear, angular):
            return step
    raise AssertionError("never reached")


def test_shipped_limits_are_the_create3_speeds():
    limits = load_base_limits()
    assert (limits.max_linear, limits.max_angular) == (0.306, 1.9)
    assert limits.max_linear_acceleration > 0 and limits.max_angular_acceleration > 0
    assert limits.allow_reverse


def test_speeds_beyond_the_limits_are_clamped_once_reached():
    shaper = BaseVelocityShaper(LIMITS)
    for _ in range(200):
        command = shaper.shape(5.0, -9.0, DT)
    assert command == (0.3, -1.9)
    shaper.reset()
    for _ in range(200):
        command = shaper.shape(-5.0, 9.0, DT)
    assert command == (-0.3, 1.9)


def test_the_commanded_speed_is_reached_in_the_steps_the_acceleration_allows():
    # 0.2 m/s at 0.5 m/s^2 in 0.05 s steps: 0.025 m/s a step, 8 steps; 1.5 rad/s at 3 rad/s^2: 10 steps.
    assert steps_to(BaseVelocityShaper(LIMITS), 0.2, 0.0) == 8
    assert steps_to(BaseVelocityShaper(LIMITS), 0.0, 1.5) == 10
    # Both axes ramp independently: the slower one decides.
    assert steps_to(BaseVelocityShaper(LIMITS), 0.2, 1.5) == 10


def test_a_stop_takes_no_longer_than_the_deceleration_requires():
    shaper = BaseVelocityShaper(LIMITS)
    shaper.reset(0.3, 1.8)
    # 0.3 m/s at 0.025 per step: 12 steps; 1.8 rad/s at 0.15 per step: 12 steps.
    assert steps_to(shaper, 0.0, 0.0) == 12


@settings(max_examples=50, deadline=None)
@given(
    wanted=st.lists(
        st.tuples(st.floats(-1.0, 1.0), st.floats(-4.0, 4.0), st.floats(0.001, 0.2)), min_size=1, max_size=40
    )
)
def test_every_command_respects_the_speed_and_acceleration_limits(wanted):
    shaper = BaseVelocityShaper(LIMITS)
    previous = (0.0, 0.0)
    for linear, angular, dt in wanted:
        command = shaper.shape(linear, angular, dt)
        assert abs(command[0]) <= LIMITS.max_linear
        assert abs(command[1]) <= LIMITS.max_angular
        assert abs(command[0] - previous[0]) <= LIMITS.max_linear_acceleration * dt + 1e-9
        assert abs(command[1] - previous[1]) <= LIMITS.max_angular_acceleration * dt + 1e-9
        assert shaper.last_command == command
        previous = command


def test_an_emergency_stop_is_immediate_and_the_next_start_ramps_from_rest():
    shaper = BaseVelocityShaper(LIMITS)
    shaper.reset(0.3, 1.0)
    assert shaper.shape(0.3, 1.0, DT, emergency=True) == (0.0, 0.0)
    assert shaper.last_command == (0.0, 0.0)
    assert shaper.shape(0.3, 0.0, DT) == (0.025, 0.0)


def test_the_stop_command_is_zero_and_resets_the_ramp():
    shaper = BaseVelocityShaper(LIMITS)
    shaper.reset(0.2, -0.5)
    assert shaper.stop_command() == (0.0, 0.0)
    assert shaper.shape(0.2, 0.0, DT) == (0.025, 0.0)


def test_reset_starts_the_ramp_from_a_given_velocity_clamped_to_the_limits():
    shaper = BaseVelocityShaper(LIMITS)
    shaper.reset(0.1, 0.0)
    assert shaper.shape(0.3, 0.0, DT) == (pytest.approx(0.125), 0.0)
    shaper.reset(2.0, -5.0)
    assert shaper.last_command == (0.3, -1.9)


def test_reverse_is_clamped_to_zero_when_not_allowed():
    forward_only = BaseLimits(**{**LIMITS.__dict__, "allow_reverse": False})
    shaper = BaseVelocityShaper(forward_only)
    for _ in range(50):
        assert shaper.shape(-0.2, 0.5, DT)[0] == 0.0


@pytest.mark.parametrize("dt", [0.0, -0.05, math.nan])
def test_a_non_positive_time_step_is_rejected(dt):
    with pytest.raises(ValueError, match="dt must be a positive number of seconds"):
        BaseVelocityShaper(LIMITS).shape(0.1, 0.0, dt)


def test_a_non_finite_velocity_is_rejected():
    with pytest.raises(ValueError, match="velocities must be finite"):
        BaseVelocityShaper(LIMITS).shape(math.inf, 0.0, DT)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda b: b.pop("max_angular"), r"base\.max_angular: missing"),
        (lambda b: b.__setitem__("max_linear", -0.3),
         r"base\.max_linear: must be in \(0, 0\.306\] m/s \(the Create 3's limit with safety on\), got -0\.3"),
        (lambda b: b.__setitem__("max_angular", 2.5), r"base\.max_angular: must be in \(0, 1\.9\] rad/s"),
        (lambda b: b.__setitem__("max_linear_acceleration", "quick"), r"base\.max_linear_acceleration: expected a finite number"),
        (lambda b: b.__setitem__("allow_reverse", "yes please"), r"base\.allow_reverse: expected true or false"),
        (lambda b: b.__setitem__("max_speed", 1.0), r"unknown key max_speed in base"),
    ],
    ids=["missing key", "negative speed", "above the Create 3's limit", "text for a number", "text for a flag", "misspelt key"],
)
def test_bad_base_files_are_rejected_naming_file_and_key(tmp_path, change, message):
    data = yaml.safe_load(config_file("base.yaml").read_text())
    change(data["base"])
    path = tmp_path / "base.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match=rf"^{re.escape(str(path))}: {message}"):
        load_base_limits(path)
