"""How late the tree's control loop closes, and how fast it may drive near a goal then.

A velocity command acts some time after the tree decides it (the tick it waits for, the
link to the base) and its effect shows up later still (the age of the newest odometry).
On a quiet host beside the robot that is a tick or two; over a slow WiFi link or from a
loaded laptop it can be half a second, and a controller tuned for the quiet case drives
past a 4 mm goal before it sees it is there. These limits keep a proportional approach
stable for the latency measured: the gain times the latency stays at most
``max_gain_latency`` (a delayed proportional loop rings above about 1 and is unstable
above pi/2), and the slowest creep is one that cannot overshoot the tolerance in one
latency.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass
class LoopLatency:
    """The loop latency the tree has seen lately, in seconds.

    Each observation is the time since the previous command (the command waits for
    the tick), plus twice the age of the newest odometry: its age says how late
    sensor records arrive, and commands are taken to travel the same link as late.
    The estimate jumps up to a new peak and decays from it over ``memory_s``.

    Args:
        memory_s: a latency seen is assumed for about this long (the time constant of
            its decay), so one quick tick does not lift the limits.
        max_gain_latency: the largest gain (1/s) times latency (s) allowed.
    """

    memory_s: float
    max_gain_latency: float
    value: float = 0.0
    _at: float | None = field(default=None, repr=False)

    def observe(self, now: float, odometry_age: float, command_gap: float) -> float:
        """Takes one tick's observation and returns the estimate."""
        seen = max(0.0, command_gap) + 2.0 * max(0.0, odometry_age)
        if self._at is not None and now > self._at:
            self.value *= math.exp(-(now - self._at) / self.memory_s)
        self._at = now
        self.value = max(self.value, seen)
        return self.value

    def gain(self, gain: float) -> float:
        """``gain`` (1/s), lowered so that it times the latency stays stable."""
        if self.value <= 0.0:
            return gain
        return min(gain, self.max_gain_latency / self.value)

    def creep_speed(self, speed: float, tolerance: float) -> float:
        """The slowest speed (m/s or rad/s) worth commanding near a goal: ``speed``, or
        less when the robot would cover more than ``tolerance`` in one latency."""
        if self.value <= 0.0:
            return speed
        return min(speed, tolerance / self.value)

    def settle_speed(self, remaining: float, tolerance: float, speed: float) -> float:
        """The top speed (m/s or rad/s, unsigned) with ``remaining`` to go to a goal of
        ``tolerance``: ``speed``, capped by the stable gain over the distance left, but
        never below the creep speed."""
        if self.value <= 0.0:
            return speed
        proportional = self.gain(math.inf) * abs(remaining)
        return min(speed, max(proportional, self.creep_speed(speed, tolerance)))
