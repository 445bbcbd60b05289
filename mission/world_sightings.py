"""What the camera has seen of the world: where tags and tubes were, which tubes stood
in front of which tags, which tags were seen without their tube, which tubes lay down where they had stood.

Only the observer in the data gathering branch updates a ``WorldSightings``; the
mission compares it with its belief after each action (``observed_state``).
Positions are kept in the odometry frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from bt_executor.mission.detections import (
    FrameDetections, Target, TubeTarget, is_lying, is_standing, tag_floor_position, tube_foot_position,
)
from bt_executor.mission.mission_config import TubeConfig
from bt_executor.mission.mission_state import MissionState
from bt_executor.perception.colour_blobs import TubeDetection
from bt_executor.qtable.world_model import COLOURS
from bt_executor.robot.geometry import CameraMount
from bt_executor.robot.pose_history import Pose2D

Landmark = tuple[str, int | str]  # ("tag", 3) or ("tube", "pink")


@dataclass(frozen=True)
class Seen:
    """Where something was seen (odometry frame) and when."""

    x: float
    y: float
    stamp: float


class WorldSightings:
    """The camera's memory of the world.

    Args:
        config: the tube and placement-judging parameters.
        camera: where the camera sits on the robot.
    """

    def __init__(self, config: TubeConfig, camera: CameraMount) -> None:
        self.config = config
        self.camera = camera
        self.landmarks: dict[Landmark, Seen] = {}
        self.present: dict[tuple[str, int], float] = {}
        # The judgements of ``present`` made in a frame that showed the tag itself, near
        # (set_down_by_others_view_max), not only its remembered spot: what a tube the
        # mission did not set down needs.
        self.present_in_view: dict[tuple[str, int], float] = {}
        self.absent: dict[tuple[str, int], float] = {}
        self.lying: dict[str, float] = {}
        self.lying_frames: dict[str, int] = {}
        # Frames showing a lying blob of a colour whose tube was never seen standing:
        # the tube knocked over before the start, or a decoy; only a person can tell.
        self.lying_unconfirmed_frames: dict[str, int] = {}
        # Where each tube was last seen lying (the near edge of its blob on the floor),
        # for a person asked to stand it up; the tree's own steps never read it.
        self.lying_at: dict[str, Seen] = {}
        self._present_streak: dict[tuple[str, int], int] = {}
        self._absent_streak: dict[tuple[str, int], int] = {}

    def update(self, detections: FrameDetections) -> None:
        """Adds what one frame shows."""
        config = self.config
        stamp = detections.stamp
        standing: list[tuple[str, tuple[float, float]]] = []
        near: list[TubeDetection] = []
        for tube in detections.tubes:
            if tube.area < config.min_area_px:
                continue
            if not is_standing(tube, config, detections.horizon_row):
                if not is_lying(tube, config, detections.horizon_row):
                    continue
                if self._where_it_stood(tube, detections):
                    self.lying[tube.colour] = stamp
                    self.lying_frames[tube.colour] = self.lying_frames.get(tube.colour, 0) + 1
                    self._remember_lying(tube, detections)
                elif ("tube", tube.colour) not in self.landmarks:
                    frames = self.lying_unconfirmed_frames.get(tube.colour, 0) + 1
                    self.lying_unconfirmed_frames[tube.colour] = frames
                    self._remember_lying(tube, detections)
                continue
            self.lying_frames[tube.colour] = 0
            self.lying_unconfirmed_frames[tube.colour] = 0
            foot = tube_foot_position(tube, detections, self.camera)
            if foot is None:
                near.append(tube)
            else:
                standing.append((tube.colour, foot))
                self._remember(("tube", tube.colour), foot, detections.pose, stamp)
        for tag in detections.tags:
            spot = tag_floor_position(tag, detections, self.camera)
            self._remember(("tag", tag.tag_id), spot, detections.pose, stamp)
            here = self._colours_at(spot, standing) | self._colours_just_below(tag.bearing_rad, spot, near,
                                                                               detections)
            distance = math.hypot(*spot)
            for colour in here:
                self._count(self._present_streak, self._absent_streak, self.present,
                            (colour, tag.tag_id), config.present_frames, stamp)
                if self.present.get((colour, tag.tag_id)) == stamp and distance <= config.set_down_by_others_view_max:
                    self.present_in_view[(colour, tag.tag_id)] = stamp
            in_clear_view = (config.at_tag_view_min <= distance <= config.at_tag_view_max
                             and abs(tag.bearing_rad) <= config.at_tag_view_bearing)
            if in_clear_view:
                for colour in COLOURS:
                    if colour not in here:
                        self._count(self._absent_streak, self._present_streak, self.absent,
                                    (colour, tag.tag_id), config.absent_frames, stamp)
        self._judge_hidden_tags(detections, standing, near)

    def _judge_hidden_tags(self, detections: FrameDetections, standing: list[tuple[str, tuple[float, float]]],
                           near: list[TubeDetection]) -> None:
        """Judges the placement boxes of tags seen lately but not in this frame, at
        their remembered spots: a tube set down in front of a tag may hide the marker's
        lower edge from the camera at any distance (a tube taller than the camera sits
        and a tag whose lower edge is not much higher, as the randomized world draws
        them), so the tag shows only once the tube is gone. Only presence is judged:
        a tag not seen is not seen without its tube. Nor does it show that a tube the
        mission did not set down stands at the tag (``seen_at(..., tag_in_view=True)``):
        in randomized seed 3705 the remembered spot and a far blob's foot put a tube
        nudged to 0.43 m beside tag 1 within ``at_tag_radius`` of it, and the tube was
        never fetched."""
        if detections.pose is None:
            return
        k = detections.camera_matrix
        half_view = math.atan2(float(k[0, 2]), float(k[0, 0]))
        shown = {tag.tag_id for tag in detections.tags}
        for (kind, tag_id), seen in self.landmarks.items():
            if kind != "tag" or tag_id in shown or detections.stamp - seen.stamp > self.config.hidden_tag_memory_s:
                continue
            spot = detections.pose.to_robot((seen.x, seen.y))
            bearing = math.atan2(spot[1], spot[0])
            if spot[0] <= 0.0 or abs(bearing) > half_view:
                continue
            for colour in self._colours_at(spot, standing) | self._colours_just_below(bearing, spot, near, detections):
                self._count(self._present_streak, self._absent_streak, self.present, (colour, tag_id),
                            self.config.present_frames, detections.stamp)

    def last_seen(self, target: Target) -> Seen | None:
        """Where ``target`` (a standing tube, a tag) was last seen, or ``None``."""
        landmark = ("tube", target.colour) if isinstance(target, TubeTarget) else ("tag", target.tag_id)
        return self.landmarks.get(landmark)

    def heading_to(self, target: Target, pose: Pose2D) -> float | None:
        """The world heading from ``pose`` to where ``target`` was last seen, or ``None``."""
        seen = self.last_seen(target)
        return None if seen is None else math.atan2(seen.y - pose.y, seen.x - pose.x)

    def seen_fallen(self, colour: str, frames: int, unconfirmed: bool = False) -> bool:
        """True when ``colour`` was seen lying in at least ``frames`` frames since it was
        last seen standing, where it stood; with ``unconfirmed``, also when a lying blob
        of the colour showed in that many frames and its tube was never seen standing."""
        return (self.lying_frames.get(colour, 0) >= frames
                or unconfirmed and self.lying_unconfirmed_frames.get(colour, 0) >= frames)

    def seen_at(self, colour: str, tag: int, since: float, tag_in_view: bool = False) -> bool:
        """True when ``colour`` was last judged standing at ``tag`` (not gone), at or after
        ``since``; with ``tag_in_view``, only in a frame that showed the tag near."""
        present = (self.present_in_view if tag_in_view else self.present).get((colour, tag))
        return present is not None and present >= since and present > self.absent.get((colour, tag), -math.inf)

    def gone_from(self, colour: str, tag: int, since: float) -> bool:
        """True when ``tag`` was last seen clearly without ``colour``, at or after ``since``."""
        absent = self.absent.get((colour, tag))
        return absent is not None and absent >= since and absent > self.present.get((colour, tag), -math.inf)

    def _colours_at(self, spot: tuple[float, float], standing: list[tuple[str, tuple[float, float]]]) -> set[str]:
        # The foot is the near edge of the tube's base; the placement box holds its centre,
        # a radius farther. Without it a tube set down 0.11 m out from tag 2 (randomized
        # seed 3708) was 0.003 m too far from the tag's spot, never verified, and fetched again.
        board_distance = math.hypot(*spot)
        radius = self.config.diameter / 2.0
        here = set()
        for colour, foot in standing:
            ahead = math.hypot(*foot)
            centre = (foot[0] * (1.0 + radius / ahead), foot[1] * (1.0 + radius / ahead))
            near_spot = math.hypot(centre[0] - spot[0], centre[1] - spot[1]) <= self.config.at_tag_radius
            if near_spot and ahead < board_distance:
                here.add(colour)
        return here

    def _colours_just_below(self, tag_bearing: float, spot: tuple[float, float], near: list[TubeDetection],
                            detections: FrameDetections) -> set[str]:
        # Right after a release the tube stands too near for its foot to be in view; its
        # distance then comes from its width, and a blob under the tag that stands
        # within at_tag_radius short of the tag's spot is taken as standing in front of it.
        board_distance = math.hypot(*spot)
        fx = float(detections.camera_matrix[0, 0])
        here = set()
        for tube in near:
            if abs(tube.bearing_rad - tag_bearing) > self.config.near_tag_bearing or tube.bbox[2] <= 0:
                continue
            ahead = self.camera.forward + fx * self.config.diameter / tube.bbox[2]
            if 0.0 < board_distance - ahead <= self.config.at_tag_radius:
                here.add(tube.colour)
        return here

    def _remember_lying(self, tube: TubeDetection, detections: FrameDetections) -> None:
        near_edge = tube_foot_position(tube, detections, self.camera)
        if near_edge is not None and detections.pose is not None:
            self.lying_at[tube.colour] = Seen(*detections.pose.to_odometry(near_edge), detections.stamp)

    def _where_it_stood(self, tube: TubeDetection, detections: FrameDetections) -> bool:
        """Whether a lying blob lies where its colour's tube was last seen standing:
        without such a sighting, or without the frame's pose or the blob's foot, the
        blob cannot be told from something else of nearly that colour."""
        stood = self.landmarks.get(("tube", tube.colour))
        foot = tube_foot_position(tube, detections, self.camera)
        if stood is None or foot is None or detections.pose is None:
            return False
        x, y = detections.pose.to_odometry(foot)
        return math.hypot(x - stood.x, y - stood.y) <= self.config.fallen_radius

    def _remember(self, landmark: Landmark, robot_frame: tuple[float, float], pose: Pose2D | None,
                  stamp: float) -> None:
        if pose is None:
            return
        self.landmarks[landmark] = Seen(*pose.to_odometry(robot_frame), stamp)

    @staticmethod
    def _count(streaks: dict, opposite: dict, record: dict, key: tuple[str, int], needed: int, stamp: float) -> None:
        streaks[key] = streaks.get(key, 0) + 1
        opposite[key] = 0
        if streaks[key] >= needed:
            record[key] = stamp


@dataclass(frozen=True)
class Observation:
    """The belief corrected by the sightings, and what changed, in words."""

    state: MissionState
    changes: tuple[str, ...]


def observed_state(state: MissionState, sightings: WorldSightings, now: float) -> Observation:
    """Corrects the believed positions with what the camera saw since each belief was formed.

    A tube believed at a tag whose box was then seen without it is back to 0 (moved or
    dropped); a tube believed elsewhere but seen standing at a free tag, the tag in
    view, is put there; a placement seen is marked verified. A tube being carried is
    left alone.

    Args:
        state: the belief.
        sightings: the camera's memory.
        now: the clock time, stamped on the positions that change.

    Returns:
        The corrected state and one sentence per change.
    """
    corrected = state
    changes = []
    for colour in COLOURS:
        if colour == state.carrying:
            continue
        tag = corrected.position_of(colour)
        since = state.changed_since(colour)
        if tag and sightings.gone_from(colour, tag, since):
            corrected = corrected.with_position(colour, 0, now)
            changes.append(f"{colour} is no longer at tag {tag}")
        elif tag and sightings.seen_at(colour, tag, since) and colour not in corrected.verified:
            corrected = _verified(corrected, colour)
        elif not tag:
            for candidate in (1, 2, 3):
                if candidate not in corrected.positions and sightings.seen_at(colour, candidate, since,
                                                                               tag_in_view=True):
                    corrected = _verified(corrected.with_position(colour, candidate, now), colour)
                    changes.append(f"{colour} is already at tag {candidate}")
                    break
    return Observation(corrected, tuple(changes))


def _verified(state: MissionState, colour: str) -> MissionState:
    return replace(state, verified=state.verified | {colour})
