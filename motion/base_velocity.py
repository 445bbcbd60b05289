"""Base velocity commands shaped within the Create 3 limits from ``config/base.yaml``.

Behaviours compute a wanted (linear, angular) velocity each tick; the shaper clamps it
to the speed limits and limits how fast it changes from the previous shaped command,
so the base accelerates and brakes smoothly. A safety stop bypasses the ramp.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from bt_executor.common.config_fields import Bounds, bounded
from bt_executor.common.paths import config_file
from bt_executor.motion.config_fields import ConfigFields

BASE_CONFIG_FILE = "base.yaml"

# The Create 3's speed limits (ROBOT_FACTS.md). A speed limit, or a step's speed, above
# them cannot be honoured, so it is refused rather than clamped out of sight.
LINEAR_SPEED = Bounds(low=0.0, high=0.306, low_open=True, unit="m/s", why="the Create 3's limit with safety on")
ANGULAR_SPEED = Bounds(low=0.0, high=1.9, low_open=True, unit="rad/s", why="the Create 3's limit")

_BASE_KEYS = (
    "max_linear",
    "max_angular",
    "max_linear_acceleration",
    "max_angular_acceleration",
    "allow_reverse",
)


@dataclass(frozen=True)
class BaseLimits:
    """Speed (m/s, rad/s) and acceleration (m/s^2, rad/s^2) limits of the base.

    ``allow_reverse`` false clamps backward linear commands to zero.
    """

    max_linear: float = bounded(LINEAR_SPEED)
    max_angular: float = bounded(ANGULAR_SPEED)
    max_linear_acceleration: float
    max_angular_acceleration: float
    allow_reverse: bool


def load_base_limits(path: Path | str | None = None) -> BaseLimits:
    """Loads and checks the base limits.

    Args:
        path: the YAML file; ``None`` for the shipped ``config/base.yaml``.

    Returns:
        The limits.

    Raises:
        ConfigError (a ValueError): naming the file and key for a missing, unknown,
            non-numeric or non-positive value, or a speed above the Create 3's limits.
    """
    top = ConfigFields.load(config_file(BASE_CONFIG_FILE) if path is None else path)
    top.reject_unknown(("base",))
    base = top.section("base")
    base.reject_unknown(_BASE_KEYS)
    return BaseLimits(
        max_linear=base.bounded("max_linear", LINEAR_SPEED),
        max_angular=base.bounded("max_angular", ANGULAR_SPEED),
        max_linear_acceleration=base.number("max_linear_acceleration", positive=True),
        max_angular_acceleration=base.number("max_angular_acceleration", positive=True),
        allow_reverse=base.boolean("allow_reverse"),
    )


class BaseVelocityShaper:
    """Turns wanted base velocities into commands within the speed and acceleration limits.

    The shaper remembers the last command it returned; each ``shape`` moves from it
    towards the (clamped) wanted velocity by at most acceleration * dt per axis.

    Args:
        limits: the base's limits.
    """

    def __init__(self, limits: BaseLimits) -> None:
        self.limits = limits
        self._linear = 0.0
        self._angular = 0.0

    @property
    def last_command(self) -> tuple[float, float]:
        """The last (linear, angular) command returned, (0, 0) at first."""
        return self._linear, self._angular

    def reset(self, linear: float = 0.0, angular: float = 0.0) -> None:
        """Sets the velocity the next ramp starts from, e.g. the measured odometry velocity."""
        self._linear, self._angular = self._clamped(linear, angular)

    def stop_command(self) -> tuple[float, float]:
        """Returns the zero command and ramps from rest afterwards: for a stop sent unshaped
        (a behaviour's ``terminate``)."""
        self.reset()
        return 0.0, 0.0

    def shape(self, linear: float, angular: float, dt: float, emergency: bool = False) -> tuple[float, float]:
        """Returns the command to send now for a wanted velocity.

        Args:
            linear: wanted forward speed, m/s (negative backwards).
            angular: wanted turn rate, rad/s (counter-clockwise positive).
            dt: seconds since the previous shaped command.
            emergency: stop at once, ignoring the deceleration ramp (a safety stop).

        Returns:
            (linear, angular) within the speed limits and at most acceleration * dt from
            the previous command on each axis; (0, 0) at once when ``emergency``.

        Raises:
            ValueError: ``dt`` is not positive, or a velocity is not a finite number.
        """
        if emergency:
            return self.stop_command()
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"BaseVelocityShaper.shape: dt must be a positive number of seconds, got {dt}")
        wanted_linear, wanted_angular = self._clamped(linear, angular)
        self._linear = _step_towards(self._linear, wanted_linear, self.limits.max_linear_acceleration * dt)
        self._angular = _step_towards(self._angular, wanted_angular, self.limits.max_angular_acceleration * dt)
        return self._linear, self._angular

    def _clamped(self, linear: float, angular: float) -> tuple[float, float]:
        if not (math.isfinite(linear) and math.isfinite(angular)):
            raise ValueError(f"BaseVelocityShaper: velocities must be finite, got linear={linear}, angular={angular}")
        lowest_linear = -self.limits.max_linear if self.limits.allow_reverse else 0.0
        return (
            min(max(float(linear), lowest_linear), self.limits.max_linear),
            min(max(float(angular), -self.limits.max_angular), self.limits.max_angular),
        )


def _step_towards(current: float, wanted: float, max_step: float) -> float:
    # Steps summed in floating point fall short by round-off (8 x 0.025 = 0.19999999999999998);
    # that remainder must not cost a whole extra step.
    if abs(wanted - current) <= max_step + 1e-12:
        return wanted
    return current + math.copysign(max_step, wanted - current)
