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
