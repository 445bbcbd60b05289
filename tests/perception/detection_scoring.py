"""Scoring detections against the ground truth of generated frames.

A tag counts as found when a detection has its id and a centre within 3 pixels
(or a tenth of the tag's width) of the true centre; any other detection is a false
id. A tube counts as found when a detection of its colour has its centroid inside
the tube's visible box grown by 2 pixels; every other detection, including a
second blob on an already found tube, is a false tube. On the hard tube frames
(hard_tube_frames.py), ``score_hard_tubes`` also names what each false tube lay on.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from frame_factory import Frame, TagTruth, TubeTruth
from hard_tube_frames import HardTubeFrame

# What a blob that matched no tube on a hard tube frame lay on; the first two are not
# false tubes (see score_hard_tubes).
UNDETECTABLE_TUBE, LYING_DECOY = "an undetectable tube", "a decoy, lying"
WRONG_COLOUR, SECOND_BLOB, STANDING_DECOY, BACKGROUND = "a tube of another colour", "a found tube, again", \
    "a decoy, standing", "nothing drawn"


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


def score_tubes(frame: Frame | HardTubeFrame, detections, score: TubeScore, label: str = "") -> list:
    """Adds one frame's tube detections to ``score``; returns those that matched no tube."""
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
    return unmatched


def score_hard_tubes(frame: HardTubeFrame, detections, score: TubeScore, standing: Callable[[object], bool],
                     label: str = "") -> list[str]:
    """Adds one hard tube frame's detections to ``score``; returns what each blob that
    matched no detectable tube lay on.

    Recall counts the detectable tubes (``frame.tubes``). Two kinds of blob are neither
    found nor false: one of an undetectable tube's colour in its box, and one on a decoy
    that does not stand (``standing``, the mission's test): ``detect_tubes`` reports
    lying blobs by design (a fallen tube is one; mission/detections.py), and it is the
    standing test that takes a blob for a tube. A standing blob on a decoy is false.
    """
    def excuse(detection) -> str | None:
        if any(t.colour == detection.colour and not t.detectable and t.contains(detection.cx, detection.cy, 2.0)
               for t in frame.all_tubes):
            return UNDETECTABLE_TUBE
        if not standing(detection) and any(d.contains(detection.cx, detection.cy, 2.0) for d in frame.decoys):
            return LYING_DECOY
        return None

    excused = [kind for kind in map(excuse, detections) if kind is not None]
    kept = [d for d in detections if excuse(d) is None]
    return excused + [_false_kind(frame, d) for d in score_tubes(frame, kept, score, label)]


def _false_kind(frame: HardTubeFrame, detection) -> str:
    on = [t for t in frame.all_tubes if t.contains(detection.cx, detection.cy, 2.0)]
    if any(t.colour != detection.colour for t in on):
        return WRONG_COLOUR
    if on:
        return SECOND_BLOB
    if any(d.contains(detection.cx, detection.cy, 2.0) for d in frame.decoys):
        return STANDING_DECOY
    return BACKGROUND
