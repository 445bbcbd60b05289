"""Scoring detections against the ground truth of generated frames.

A tag counts as found when a detection has its id and a centre within 3 pixels
(or a tenth of the tag's width) of the true centre; any other detection is a false
id. A tube counts as found when a detection of its colour has its centroid inside
the tube's visible box grown by 2 pixels; every other detection, including a
second blob on an already found tube, is a false tube.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from frame_factory import Frame, TagTruth, TubeTruth


@dataclass
class TagScore:
    """Tag results over a suite: the found and missed truths, and the false detections."""

    found: list[tuple[TagTruth, float]] = field(default_factory=list)
    missed: list[TagTruth] = field(default_factory=list)
    false_ids: list[str] = field(default_factory=list)

    @property
    def recall(self) -> float:
        total = len(self.found) + len(self.missed)
        return len(self.found) / total if total else 1.0

    def distance_errors(self, max_distance_m: float) -> np.ndarray:
        """Relative distance errors of the found tags up to ``max_distance_m``."""
        return np.array(
            [abs(estimate - truth.distance_m) / truth.distance_m for truth, estimate in self.found
             if truth.distance_m <= max_distance_m]
        )


@dataclass
class TubeScore:
    """Tube results over a suite."""

    found: list[TubeTruth] = field(default_factory=list)
    missed: list[TubeTruth] = field(default_factory=list)
    false_tubes: list[str] = field(default_factory=list)
    detections: int = 0

    @property
    def recall(self) -> float:
        total = len(self.found) + len(self.missed)
        return len(self.found) / total if total else 1.0

    @property
    def false_rate(self) -> float:
        """False tubes as a share of all tube detections."""
        return len(self.false_tubes) / self.detections if self.detections else 0.0


def score_tags(frame: Frame, detections, score: TagScore, label: str = "") -> None:
    """Adds one frame's tag detections to ``score``."""
    unmatched = list(detections)
    for truth in frame.tags:
        tolerance = max(3.0, 0.1 * truth.width_px)
        match = next(
            (d for d in unmatched
             if d.tag_id == truth.tag_id and np.hypot(d.cx - truth.centre[0], d.cy - truth.centre[1]) <= tolerance),
            None,
        )
        if match is None:
            score.missed.append(truth)
        else:
            unmatched.remove(match)
            score.found.append((truth, match.distance_m))
    score.false_ids.extend(f"{label} id {d.tag_id} at ({d.cx:.0f}, {d.cy:.0f})" for d in unmatched)


def score_tubes(frame: Frame, detections, score: TubeScore, label: str = "") -> None:
    """Adds one frame's tube detections to ``score``."""
    unmatched = sorted(detections, key=lambda d: d.area, reverse=True)
    score.detections += len(unmatched)
    for truth in frame.tubes:
        match = next((d for d in unmatched if d.colour == truth.colour and truth.contains(d.cx, d.cy, 2.0)), None)
        if match is None:
            score.missed.append(truth)
        else:
            unmatched.remove(match)
            score.found.append(truth)
    score.false_tubes.extend(
        f"{label} {d.colour} at ({d.cx:.0f}, {d.cy:.0f}) area {d.area:.0f}" for d in unmatched
    )
