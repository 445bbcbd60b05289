"""The base's reported hazards as the behaviours judge them: only a recent report counts.

The Create 3 publishes its hazard vector periodically, so a hazard in an old vector
(the topic went quiet) says nothing about now.
"""
from __future__ import annotations

from bt_executor.robot.types import Hazard, Hazards


def recent_hazard(hazards: Hazards | None, kinds: tuple[str, ...], now: float, max_age: float) -> Hazard | None:
    """The first hazard of one of ``kinds`` in a vector at most ``max_age`` old, or ``None``."""
    if hazards is None or now - hazards.stamp > max_age:
        return None
    return next((hazard for hazard in hazards.detections if hazard.kind in kinds), None)


class BackupLimitWatch:
    """Whether the Create 3 holds a reverse back at its backup limit: the limit reported
    and a commanded reverse not followed for ``blocked_s``. The hazard alone is only a
    warning (some room may be left), and after a slow link's delay a base that may
    reverse has moved by then.

    Args:
        blocked_s: how long the reverse must go unfollowed (``safety.backup_blocked_s``).
    """

    def __init__(self, blocked_s: float) -> None:
        self.blocked_s = blocked_s
        self._since: float | None = None

    def reset(self) -> None:
        """Forgets an earlier hold (a new drive starts)."""
        self._since = None

    def held_back(self, now: float, limit_reported: bool, reverse_unfollowed: bool) -> bool:
        """One observation: whether the reverse has now been held back for ``blocked_s``.

        Args:
            now: the time, s.
            limit_reported: whether a recent hazard vector reports the backup limit.
            reverse_unfollowed: whether a reverse is commanded and the base is not moving back.
        """
        if not (limit_reported and reverse_unfollowed):
            self._since = None
            return False
        if self._since is None:
            self._since = now
        return now - self._since >= self.blocked_s
