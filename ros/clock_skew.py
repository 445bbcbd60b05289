"""Whether a sensor's stamps and this computer's clock disagree, and sensor stamps moved onto this computer's clock.

The tree judges how old sensor data is from its stamps against the node's clock
(``sensors.*_stale_s`` in mission.yaml). The robot's Raspberry Pi has no real-time
clock: unsynchronised, its stamps are seconds off, and fresh data would look old
(the safety guard stops the robot for the whole mission) or old data fresh.
``StampCorrector`` moves each topic's stamps onto the judging clock, so the tree
judges age by the judging clock alone. ``ClockSkewMonitor`` still tells the user:
one late message is lag; many in a row off by the same seconds are clocks that
disagree, and the executor says so once, with the offset.
"""
from __future__ import annotations

from collections import deque

# Seconds per second by which a topic's estimated offset may grow. Growth is either
# the robot's clock stepping back or the messages falling behind; only the first must
# be learned, so it is learned slowly: a topic that starts lagging by 1.5 s still
# looks older than 1 s for about 10 s, and a clock stepped back by 5 s is followed
# within about 100 s.
OFFSET_GROWTH = 0.05
# The offset is a low quantile of the newest offsets, not their minimum: a judging
# clock that lags now and then (a busy host's /clock under use_sim_time) gives a few
# offsets too low, and the minimum would make every later message look that much older.
OFFSET_WINDOW = 50
OFFSET_QUANTILE = 0.1


class StampCorrector:
    """Puts one topic's stamps on the clock that judges them.

    The offset of a message is ``arrival - stamp``: the clocks' difference plus the
    message's latency. The messages that came quickest tell the clocks' difference,
    so the estimate is a low quantile of the newest offsets. Once ``window`` messages
    came, a lower quantile is adopted at once and a higher one followed only at
    ``growth`` seconds per second, so a message that comes late keeps its age: a
    camera whose frames start coming late still looks old.

    Args:
        growth: how fast (seconds per second of arrivals) the offset may grow.
        window: how many of the newest offsets the quantile is taken over.
        quantile: which quantile, in [0, 1) (0: the minimum).
    """

    def __init__(self, growth: float = OFFSET_GROWTH, window: int = OFFSET_WINDOW,
                 quantile: float = OFFSET_QUANTILE) -> None:
        if growth < 0.0:
            raise ValueError(f"offset growth must not be negative, got {growth}")
        if window < 1 or not 0.0 <= quantile < 1.0:
            raise ValueError(f"offset window must hold a message and the quantile be in [0, 1), "
                             f"got {window} and {quantile}")
        self.growth = growth
        self.quantile = quantile
        self.offset_s: float | None = None
        self._offsets: deque[float] = deque(maxlen=window)
        self._last_arrival = 0.0

    def correct(self, stamp: float, arrival: float) -> float:
        """Adds one message.

        Args:
            stamp: the message's stamp, seconds on the sender's clock.
            arrival: the judging clock when it arrived, seconds.

        Returns:
            The stamp on the judging clock: ``stamp`` plus the estimated offset.
        """
        self._offsets.append(arrival - stamp)
        ordered = sorted(self._offsets)
        target = ordered[round(self.quantile * (len(ordered) - 1))]
        # While the window fills, the estimate is the quantile itself: one early low
        # offset must not stay for the slow growth to undo.
        if self.offset_s is None or len(ordered) < self._offsets.maxlen or target <= self.offset_s:
            self.offset_s = target
        else:
            allowed = self.growth * max(0.0, arrival - self._last_arrival)
            self.offset_s = min(target, self.offset_s + allowed)
        self._last_arrival = arrival
        return stamp + self.offset_s


class ClockSkewMonitor:
    """Watches one topic's stamps against the clock that judges them.

    Args:
        threshold_s: how far (either way) a stamp may be from the clock.
        messages: how many messages in a row beyond it make a skew.
    """

    def __init__(self, threshold_s: float, messages: int) -> None:
        if not threshold_s > 0.0:
            raise ValueError(f"clock skew threshold must be positive, got {threshold_s} s")
        if messages < 1:
            raise ValueError(f"clock skew needs at least 1 message, got {messages}")
        self.threshold_s = threshold_s
        self.messages = messages
        self.skew_s: float | None = None
        self._beyond = 0

    def observe(self, stamp: float, now: float) -> float | None:
        """Adds one message.

        Args:
            stamp: the message's stamp, seconds.
            now: the judging clock when it arrived, seconds.

        Returns:
            ``now - stamp`` (positive: the stamps are behind the clock) on the message
            that completes the run, once per monitor; otherwise None.
        """
        if self.skew_s is not None:
            return None
        skew = now - stamp
        self._beyond = self._beyond + 1 if abs(skew) > self.threshold_s else 0
        if self._beyond < self.messages:
            return None
        self.skew_s = skew
        return skew


def describe_skew(topic: str, skew_s: float, messages: int) -> str:
    """Returns the warning for a topic whose stamps are ``skew_s`` behind the clock (ahead when negative)."""
    direction = "behind" if skew_s > 0 else "ahead of"
    return (f"{topic}: stamps are {abs(skew_s):.1f} s {direction} this computer's clock ({messages} messages "
            f"in a row); the safety guard judges sensor age on this computer's clock from the offset it learned, "
            f"but synchronise the robot's clock with this computer's (e.g. chrony)")
