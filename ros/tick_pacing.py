"""Tick pacing: what the executor does when its host falls behind the clock.

A timer that fires late does not fire the ticks it missed (rcl skips them and
schedules the next one a period ahead), so a busy host ticks the tree less often,
never in a burst of stale catch-up ticks: each tick acts on the newest sensor
messages, and the safety guard still judges those by their age. What is skipped
is counted from the clock the tree runs on, so that a tick log and a report show
it instead of the robot merely seeming slow.
"""
from __future__ import annotations

from typing import Optional


class TickPacer:
    """Counts the ticks a periodic timer could not deliver on time.

    Args:
        period_s: the configured tick period, in seconds of the tree's clock.
    """

    def __init__(self, *, period_s: float) -> None:
        self.period_s = period_s
        self.skipped = 0
        self._last: Optional[float] = None

    def tick(self, now: float) -> int:
        """Notes a tick at ``now``; returns how many ticks were skipped since the previous one.

        A gap of up to one and a half periods is timer jitter, not a skipped tick.
        """
        missed = 0 if self._last is None else max(0, round((now - self._last) / self.period_s) - 1)
        self._last = now
        self.skipped += missed
        return missed
