"""The mission report of a run on the robot, from what the tree itself knew.

``BeliefCapture`` watches the executor's ticks: it records the running chain for the
timeline, the robot's path from the odometry the tree received (``/<ns>/odom``), where
the camera first and last saw each tube and tag, and the camera frame the executor
received, with perception's findings drawn, at each moment that matters (an action
starts, a grasp, a place, a recovery or a safety stop, the end). ``write`` hands it to
``report.html_report`` as the in-process report does; the tubes and tags in it are
belief, in the odometry frame (origin where the robot started), and say so. It reads
no simulator: over DDS the harness redraws the same parts with the simulator's truth.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Optional

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.mission.mission_state import MissionState
from bt_executor.mission.world_sightings import WorldSightings
from bt_executor.qtable.world_model import COLOURS
from bt_executor.report.html_report import KeyFrame, TreePicture, write_report
from bt_executor.report.path_plot import Board, PathScene, TubeTrack
from bt_executor.report.timeline import Span, TimelineRecorder, running_chain
from bt_executor.trees.live_snapshot import camera_picture
from bt_executor.trees.mission_records import MissionRecords
from bt_executor.trees.rendering import graphviz_available, tree_pictures
from bt_executor.trees.timeline_levels import timeline_depths

# Odometry points closer than this (m) to the last one kept add nothing to the picture.
PATH_STEP_M = 0.01
# Frames kept at most (each about 190 kB in memory): a mission of many recoveries keeps
# its first ones and its end, not a frame per tick of a loop gone wrong.
MAX_FRAMES = 40
# Half the side (m) of the square drawn where a tag was seen: its board's size and
# heading are not measured.
_TAG_MARK_M = 0.06
# Room (m) around what was seen, so the outermost marks are not on the picture's edge.
_MARGIN_M = 0.3
CAPTION = ("Belief: the path is the odometry the executor received (the square: where this mission started), "
           "the tags and tubes are where its camera first and last saw them, in the odometry frame "
           "(the Create 3's dead reckoning, whose origin is where its odometry began).")


class BeliefCapture:
    """Collects a mission's report from the tree's blackboard; call ``after_tick`` after each tick.

    Create it once the mission tree is built (it reads the blackboard through clients of its own).
    Its times are seconds since the first tick, as an in-process report's: the node's
    clock on the robot is the epoch's.

    Args:
        name: the blackboard clients' name.
        root: the mission tree.
    """

    KEYS = (keys.CAMERA, keys.DETECTIONS, keys.ODOMETRY, keys.WORLD_SIGHTINGS, keys.MISSION_STATE)

    def __init__(self, *, name: str, root: py_trees.behaviour.Behaviour) -> None:
        self.root = root
        self._now = 0.0
        self._start: Optional[float] = None
        self._timeline = TimelineRecorder(clock=lambda: self._now)
        self._depths = timeline_depths(root)
        self._client = py_trees.blackboard.Client(name=name)
        for key in self.KEYS:
            self._client.register_key(key=key, access=py_trees.common.Access.READ)
        self._records = MissionRecords(name=f"{name} records")
        self.path: list[tuple[float, float]] = []
        self.pose: Optional[tuple[float, float, float]] = None
        self.first_seen: dict[tuple[str, str], tuple[float, float]] = {}
        self._action: Optional[str] = None
        self._state: Optional[MissionState] = None
        self._recoveries_seen = 0
        self._trips_seen = 0
        # Moments before the first camera frame wait for it.
        self._pending: list[str] = []
        self.frames: list[KeyFrame] = []

    def after_tick(self, time_s: float) -> None:
        """Notes the tick at ``time_s`` (the tree's clock): the running chain, the odometry,
        the sightings, and a frame if something that matters happened."""
        if self._start is None:
            self._start = time_s
        self._now = time_s - self._start
        self._timeline.record(self.root)
        odometry = keys.read_or_none(self._client, keys.ODOMETRY)
        if odometry is not None:
            self.pose = (odometry.x, odometry.y, odometry.yaw)
            if not self.path or (odometry.x - self.path[-1][0]) ** 2 + (odometry.y - self.path[-1][1]) ** 2 \
                    >= PATH_STEP_M ** 2:
                self.path.append((odometry.x, odometry.y))
        for landmark, place in self._sightings().items():
            self.first_seen.setdefault(landmark, place)
        self._pending += self._new_moments()
        if self._pending and len(self.frames) < MAX_FRAMES - 1 and self._keep_frame(self._now, "; ".join(self._pending)):
            self._pending = []

    def spans(self) -> list[Span]:
        """Returns the timeline spans at every level found in the tree."""
        return [span for depth in self._depths for span in self._timeline.intervals(depth)]

    def recoveries(self) -> list[dict[str, Any]]:
        """Returns the recoveries and safety stops so far, by time since the first tick."""
        start = self._start or 0.0
        return [{**record, "time": round(record["time"] - start, 3)} for record in self._records.as_report()]

    def scene(self) -> PathScene:
        """What the tree believed, drawn as the path picture: odometry path, tags and tubes as last seen."""
        seen = self._sightings()
        state = self._state
        boards = [Board(tag_id=int(name), corners=_square(x, y, _TAG_MARK_M))
                  for (kind, name), (x, y) in sorted(seen.items()) if kind == "tag"]
        tubes = []
        lying = self._lying()
        for colour in COLOURS:
            start, end = self.first_seen.get(("tube", colour)), seen.get(("tube", colour))
            if start is None and end is None:
                continue
            tubes.append(TubeTrack(name=colour, start=start, end=end, standing=colour not in lying,
                                   held=state is not None and colour in (state.gripped, state.carrying),
                                   placed_tag=0 if state is None else state.position_of(colour)))
        points = list(self.path) + list(seen.values()) + list(self.first_seen.values()) or [(0.0, 0.0)]
        xs, ys = [x for x, _ in points], [y for _, y in points]
        return PathScene(half_x=(max(xs) - min(xs)) / 2 + _MARGIN_M, half_y=(max(ys) - min(ys)) / 2 + _MARGIN_M,
                         centre=((max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2),
                         path=list(self.path), boards=boards, tubes=tubes, robot=self.pose, belief=True,
                         caption=CAPTION)

    def tree_picture(self) -> TreePicture:
        """The overview of the tree that ran (svg only with Graphviz)."""
        graph = tree_pictures(self.root, level="overview", name="tree")["tree"]
        return TreePicture(dot=graph.to_string(),
                           svg=graph.create(prog="dot", format="svg") if graphviz_available() else None)

    def write(self, out_dir: str | Path, summary: dict[str, Any]) -> Path:
        """Writes the report folder, ending with a frame of how the mission ended.

        Args:
            out_dir: the report folder; an earlier report's frames there are replaced,
                files no report wrote are left alone (see ``html_report.write_report``).
            summary: the mission JSON (the executor's report); ``success`` and
                ``failure_reason`` give the end frame's label.

        Returns:
            The path of ``index.html``.
        """
        end = "end: success" if summary.get("success") else f"end: {summary.get('failure_reason')}"
        self._keep_frame(self._now, "; ".join([*self._pending, end]))
        self._pending = []
        return write_report(out_dir, summary, self.scene(), self.spans(), self.recoveries(), self.frames,
                            self.tree_picture())

    def _sightings(self) -> dict[tuple[str, str], tuple[float, float]]:
        sightings: Optional[WorldSightings] = keys.read_or_none(self._client, keys.WORLD_SIGHTINGS)
        if sightings is None:
            return {}
        return {(kind, str(name)): (place.x, place.y) for (kind, name), place in list(sightings.landmarks.items())}

    def _lying(self) -> set[str]:
        sightings: Optional[WorldSightings] = keys.read_or_none(self._client, keys.WORLD_SIGHTINGS)
        return set() if sightings is None else set(sightings.lying)

    def _new_moments(self) -> list[str]:
        labels = []
        chain = running_chain(self.root)
        action = chain[self._depths[0]] if self._depths and len(chain) > self._depths[0] else None
        if action is not None and action != self._action:
            labels.append(f"start {action}")
            self._action = action
        state: Optional[MissionState] = keys.read_or_none(self._client, keys.MISSION_STATE)
        if state is not None and self._state is not None:
            if state.gripped is not None and state.gripped != self._state.gripped:
                labels.append(f"grasped the {state.gripped} tube")
            for colour in COLOURS:
                tag, before = state.position_of(colour), self._state.position_of(colour)
                if tag and tag != before:
                    labels.append(f"the {colour} tube at tag {tag}")
                elif before and not tag:
                    labels.append(f"the {colour} tube gone from tag {before}")
        self._state = state if state is not None else self._state
        recoveries = self._records.recoveries()
        labels += [f"recovery: {record.kind} ({record.step})" for record in recoveries[self._recoveries_seen:]]
        self._recoveries_seen = len(recoveries)
        trips = self._records.safety_trips()
        labels += [f"safety stop: {trip.reason}" for trip in trips[self._trips_seen:]]
        self._trips_seen = len(trips)
        return labels

    def _keep_frame(self, time_s: float, label: str) -> bool:
        image = camera_picture(keys.read_or_none(self._client, keys.CAMERA),
                               keys.read_or_none(self._client, keys.DETECTIONS))
        if image is None:
            return False
        self.frames.append(KeyFrame(time_s=time_s, label=label, image=image))
        return True


def _square(x: float, y: float, half: float) -> tuple[tuple[float, float], ...]:
    return ((x - half, y - half), (x + half, y - half), (x + half, y + half), (x - half, y + half))
