"""Whether a sensor's stamps and this computer's clock disagree for good.

The tree judges how old sensor data is from its stamps against the node's clock
(``sensors.*_stale_s`` in mission.yaml). When the robot's clock is not synchronised
with the computer that runs the executor, fresh data looks old, and the safety
guard stops the robot for no visible reason, or old data looks fresh. One late
message is lag; many in a row off by the same seconds are clocks that disagree,
and the executor says so once, with the offset.
"""
from __future__ import annotations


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
            f"in a row); the safety guard judges sensor age by these stamps, so synchronise the robot's "
            f"clock with this computer's (e.g. chrony)")
